#pragma once
// Internal: fills a Scene's flat arrays for the loaders (dedups materials).
#include <cstdint>
#include <string>
#include <unordered_map>

#include "tourgen/scene/scene.h"

namespace tourgen {

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene& scene) : scene_(scene) {}

  /// Reserves room for about `triangles` triangles (a hint; more may follow).
  void reserve(std::size_t triangles);
  uint32_t addObject(const std::string& name);
  /// Returns the index of an equal material, adding it when new.
  uint32_t addMaterial(const Material& m);
  /// Adds `m` as a material of its own, which no equal material shares (an animated one).
  uint32_t addOwnMaterial(const Material& m);
  /// p: 9 floats, world [m]. n: 9 floats or nullptr (then the face normal is used,
  /// also for zero-length vertex normals). uv: 6 floats or nullptr. one_sided: only
  /// the side the vertex normals face need be drawn; the triangle is stored with its
  /// vertices counter-clockwise seen from there (Scene::one_sided).
  void addTriangle(const float* p, const float* n, const float* uv, uint32_t object_id,
                   uint32_t material_id, bool one_sided = false);

 private:
  Scene& scene_;
  std::unordered_map<std::string, uint32_t> material_index_;
};

}  // namespace tourgen
