#include "scene_builder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tourgen {

void Bounds3f::extend(const Vec3f& p) {
  min.x = std::fmin(min.x, p.x), min.y = std::fmin(min.y, p.y), min.z = std::fmin(min.z, p.z);
  max.x = std::fmax(max.x, p.x), max.y = std::fmax(max.y, p.y), max.z = std::fmax(max.z, p.z);
}

Bounds3f Scene::bounds() const {
  Bounds3f b;
  for (std::size_t i = 0; i + 2 < positions.size(); i += 3)
    b.extend({positions[i], positions[i + 1], positions[i + 2]});
  return b;
}

void SceneBuilder::reserve(std::size_t triangles) {
  scene_.positions.reserve(9 * triangles);
  scene_.normals.reserve(9 * triangles);
  scene_.object_ids.reserve(triangles);
  scene_.material_ids.reserve(triangles);
  scene_.one_sided.reserve(triangles);
}

uint32_t SceneBuilder::addObject(const std::string& name) {
  scene_.objects.push_back({name});
  return static_cast<uint32_t>(scene_.objects.size() - 1);
}

uint32_t SceneBuilder::addMaterial(const Material& m) {
  // Key: the raw bytes of the numeric fields plus the texture path.
  std::string key(reinterpret_cast<const char*>(&m.diffuse), sizeof(Vec3f) * 3 + sizeof(float) * 3);
  key += m.texture_file;
  auto it = material_index_.find(key);
  if (it != material_index_.end()) return it->second;
  scene_.materials.push_back(m);
  uint32_t id = static_cast<uint32_t>(scene_.materials.size() - 1);
  material_index_.emplace(std::move(key), id);
  return id;
}

uint32_t SceneBuilder::addOwnMaterial(const Material& m) {
  scene_.materials.push_back(m);
  return static_cast<uint32_t>(scene_.materials.size() - 1);
}

void SceneBuilder::addTriangle(const float* p, const float* n, const float* uv,
                               uint32_t object_id, uint32_t material_id, bool one_sided) {
  float q[9], m[9], w[6];
  if (one_sided && n) {
    // Counter-clockwise seen from where the normals point: swap vertices 1 and 2 if not.
    const float e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]};
    const float e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
    const float g[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    float d = 0;
    for (int a = 0; a < 3; ++a) d += g[a] * (n[a] + n[3 + a] + n[6 + a]);
    if (d < 0) {
      static const int kSwapped[3] = {0, 2, 1};
      for (int v = 0; v < 3; ++v) {
        std::copy(p + 3 * kSwapped[v], p + 3 * kSwapped[v] + 3, q + 3 * v);
        std::copy(n + 3 * kSwapped[v], n + 3 * kSwapped[v] + 3, m + 3 * v);
        if (uv) std::copy(uv + 2 * kSwapped[v], uv + 2 * kSwapped[v] + 2, w + 2 * v);
      }
      p = q, n = m, uv = uv ? w : nullptr;
    }
  }
  scene_.positions.insert(scene_.positions.end(), p, p + 9);

  // Face normal, for missing or zero vertex normals (and degenerate triangles: +Y).
  const float e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]};
  const float e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
  float fn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                 e1[0] * e2[1] - e1[1] * e2[0]};
  float len = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
  if (len > 0 && std::isfinite(len)) {
    fn[0] /= len, fn[1] /= len, fn[2] /= len;
  } else {
    fn[0] = 0, fn[1] = 1, fn[2] = 0;
  }
  for (int v = 0; v < 3; ++v) {
    const float* vn = n ? n + 3 * v : nullptr;
    float vl = vn ? std::sqrt(vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]) : 0.0f;
    if (vn && vl > 1e-12f && std::isfinite(vl))
      scene_.normals.insert(scene_.normals.end(), {vn[0] / vl, vn[1] / vl, vn[2] / vl});
    else
      scene_.normals.insert(scene_.normals.end(), fn, fn + 3);
  }

  if (uv) {
    if (!scene_.has_uvs) {  // first textured triangle: earlier ones get (0, 0)
      scene_.uvs.assign(scene_.object_ids.size() * 6, 0.0f);
      scene_.has_uvs = true;
    }
    scene_.uvs.insert(scene_.uvs.end(), uv, uv + 6);
  } else if (scene_.has_uvs) {
    scene_.uvs.insert(scene_.uvs.end(), 6, 0.0f);
  }
  scene_.object_ids.push_back(object_id);
  scene_.material_ids.push_back(material_id);
  scene_.one_sided.push_back(one_sided ? 1 : 0);
}

}  // namespace tourgen
