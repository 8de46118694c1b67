#pragma once
// Scene: what a model file holds, flattened to world space.
// World frame (DESIGN.md): +Y up, metres. Every loader (VRML97 through Coin3D,
// the other formats through assimp) fills the same flat arrays.
#include <cstdint>
#include <string>
#include <vector>

#include "tourgen/scene/scene_array.h"

namespace tourgen {

struct Vec3f {
  float x = 0, y = 0, z = 0;
};

struct Bounds3f {
  Vec3f min{1e30f, 1e30f, 1e30f};
  Vec3f max{-1e30f, -1e30f, -1e30f};
  bool empty() const { return min.x > max.x; }
  void extend(const Vec3f& p);
  Vec3f size() const { return {max.x - min.x, max.y - min.y, max.z - min.z}; }
};

/// VRML97/X3D material model; colours linear in [0, 1].
struct Material {
  Vec3f diffuse{0.8f, 0.8f, 0.8f};
  Vec3f specular{0, 0, 0};
  Vec3f emissive{0, 0, 0};
  float ambient_intensity = 0.2f;
  float shininess = 0.2f;     ///< VRML [0, 1]; GL exponent = 128 · shininess
  float transparency = 0.0f;  ///< 0 opaque … 1 invisible
  std::string texture_file;   ///< absolute path of the image, empty when untextured;
                              ///< "*N" for the N-th texture embedded in a glTF/FBX file
};

/// A named part of the model (VRML DEF name, assimp node name).
struct SceneObject {
  std::string name;
};

struct Light {
  enum class Type { Directional, Point, Spot };
  Type type = Type::Directional;
  Vec3f color{1, 1, 1};
  float intensity = 1.0f;
  float ambient_intensity = 0.0f;
  Vec3f position{0, 0, 0};    ///< world [m] (point, spot)
  Vec3f direction{0, 0, -1};  ///< world, unit (directional, spot)
  Vec3f attenuation{1, 0, 0}; ///< constant, linear, quadratic
  float radius_m = 100.0f;    ///< point/spot range
  float cutoff_rad = 0.785398f;
  bool on = true;
};

struct Viewpoint {
  std::string description;
  Vec3f position{0, 0, 10};   ///< world [m]
  Vec3f axis{0, 0, 1};        ///< orientation as VRML axis-angle (from looking down -Z, +Y up)
  float angle_rad = 0;
  float field_of_view_rad = 0.785398f;
};

}  // namespace tourgen

// Below Material: animation.h needs it, and Scene needs AnimationSet whole.
#include "tourgen/scene/animation.h"

namespace tourgen {

/// Triangles are stored flat: triangle t has vertices positions[9t .. 9t+8]
/// (x0 y0 z0 x1 y1 z1 x2 y2 z2) and normals at the same offsets.
struct Scene {
  std::string source_path;  ///< the file as the user named it
  std::string format;       ///< "VRML97", "glTF 2.0", "COLLADA", …

  SceneArray<float> positions;         ///< world [m], 9 per triangle
  SceneArray<float> normals;           ///< unit, 9 per triangle
  SceneArray<float> uvs;               ///< 6 per triangle when has_uvs, else empty
  SceneArray<uint32_t> object_ids;     ///< one per triangle, index into objects
  SceneArray<uint32_t> material_ids;   ///< one per triangle, index into materials
  /// One per triangle, or empty (all two-sided): 1 when the model says only the front
  /// of the triangle need be drawn (VRML97 Box, Sphere, whole Cylinders and Cones, and
  /// `solid TRUE` faces whose normals the browser generates). Such a triangle's vertices
  /// run counter-clockwise seen from its front, the side its normals face. Renderers
  /// may skip its back.
  SceneArray<uint8_t> one_sided;
  bool has_uvs = false;

  std::vector<SceneObject> objects;
  std::vector<Material> materials;
  std::vector<Light> lights;
  std::vector<Viewpoint> viewpoints;
  bool has_background = false;
  Vec3f background_color{0, 0, 0};
  /// The model's first NavigationInfo's headlight: 1 on, 0 off, -1 when it gives none.
  int headlight = -1;
  /// Geometry nodes of a type the reader does not know, left out with a warning: the
  /// model lacks their triangles (VRML and X3D; 0 for the other formats).
  int skipped_geometry_nodes = 0;
  /// The model's own animation (TimeSensors, interpolators, ROUTEs); the triangles above are
  /// its rest pose. Empty when nothing moves. Its object_node is empty or one per object.
  AnimationSet animation;

  std::size_t triangleCount() const { return object_ids.size(); }
  /// World bounding box of all triangle vertices.
  Bounds3f bounds() const;
};

}  // namespace tourgen
