#pragma once
// Scenes built in the tests, with known answers: boxes, quads, a floor.
#include <cmath>
#include <string>

#include "tourgen/scene/scene.h"

namespace tourgen::test {

inline uint32_t addObject(Scene& s, const std::string& name) {
  s.objects.push_back({name});
  if (s.materials.empty()) s.materials.push_back(Material{});
  return static_cast<uint32_t>(s.objects.size() - 1);
}

inline void addTriangle(Scene& s, uint32_t object, Vec3f a, Vec3f b, Vec3f c) {
  for (const Vec3f& p : {a, b, c}) s.positions.insert(s.positions.end(), {p.x, p.y, p.z});
  for (int k = 0; k < 3; ++k) s.normals.insert(s.normals.end(), {0.0f, 1.0f, 0.0f});
  s.object_ids.push_back(object);
  s.material_ids.push_back(0);
}

/// Quad a-b-c-d (counter-clockwise seen from its front) as two triangles.
inline void addQuad(Scene& s, uint32_t object, Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
  addTriangle(s, object, a, b, c);
  addTriangle(s, object, a, c, d);
}

/// Closed axis-aligned box, outward-facing.
inline uint32_t addBox(Scene& s, const std::string& name, Vec3f lo, Vec3f hi) {
  const uint32_t o = addObject(s, name);
  const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  addQuad(s, o, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0});  // top (+y)
  addQuad(s, o, {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1});  // bottom
  addQuad(s, o, {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1});  // +z
  addQuad(s, o, {x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0});  // -z
  addQuad(s, o, {x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1});  // +x
  addQuad(s, o, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0});  // -x
  return o;
}

/// A floor quad at height y over [x0, x1] x [z0, z1], facing up.
inline void addFloor(Scene& s, float x0, float z0, float x1, float z1, float y = 0) {
  const uint32_t o = addObject(s, "Floor");
  addQuad(s, o, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0});
}

/// Turns the whole scene by `deg` about the vertical (+Y) axis through (cx, cz).
inline void rotateAboutY(Scene& s, double deg, double cx, double cz) {
  const double a = deg * M_PI / 180.0, c = std::cos(a), sn = std::sin(a);
  for (std::size_t k = 0; k + 2 < s.positions.size(); k += 3) {
    const double x = s.positions[k] - cx, z = s.positions[k + 2] - cz;
    s.positions[k] = static_cast<float>(cx + c * x + sn * z);
    s.positions[k + 2] = static_cast<float>(cz - sn * x + c * z);
  }
}

}  // namespace tourgen::test
