// The Scene from the graph Coin read: SoCallbackAction's callbacks take every triangle,
// light and viewpoint in world coordinates. See vrml_scene_walk.h.
#include "vrml_scene_walk.h"

#include <Inventor/SbMatrix.h>
#include <Inventor/SbRotation.h>
#include <Inventor/SoPath.h>
#include <Inventor/SoPrimitiveVertex.h>
#include <Inventor/VRMLnodes/SoVRMLAppearance.h>
#include <Inventor/VRMLnodes/SoVRMLBackground.h>
#include <Inventor/VRMLnodes/SoVRMLBox.h>
#include <Inventor/VRMLnodes/SoVRMLCone.h>
#include <Inventor/VRMLnodes/SoVRMLCylinder.h>
#include <Inventor/VRMLnodes/SoVRMLDirectionalLight.h>
#include <Inventor/VRMLnodes/SoVRMLElevationGrid.h>
#include <Inventor/VRMLnodes/SoVRMLExtrusion.h>
#include <Inventor/VRMLnodes/SoVRMLImageTexture.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedFaceSet.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLineSet.h>
#include <Inventor/VRMLnodes/SoVRMLNavigationInfo.h>
#include <Inventor/VRMLnodes/SoVRMLPointLight.h>
#include <Inventor/VRMLnodes/SoVRMLPointSet.h>
#include <Inventor/VRMLnodes/SoVRMLShape.h>
#include <Inventor/VRMLnodes/SoVRMLSphere.h>
#include <Inventor/VRMLnodes/SoVRMLSpotLight.h>
#include <Inventor/VRMLnodes/SoVRMLViewpoint.h>
#include <Inventor/actions/SoCallbackAction.h>
#include <Inventor/actions/SoGetPrimitiveCountAction.h>
#include <Inventor/nodes/SoShape.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <unordered_map>

#include "coin_messages.h"
#include "scene_builder.h"
#include "vrml_bounds.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

struct WalkContext {
  Scene* scene = nullptr;
  SceneBuilder* builder = nullptr;
  // Current shape
  uint32_t object_id = 0;
  std::string texture_file;
  int last_material_index = -1;
  uint32_t last_material_id = 0;
  uint64_t shape_triangles = 0;
  const SoNode* shape = nullptr;
  SbMatrix normal_matrix;
  bool textured = false;
  bool one_sided = false;  // only the front need be drawn (Scene::one_sided)
  // Objects keyed by the path to their named node (USE'd instances are separate objects).
  // Coin's paths stop at an Inline, so an inlined part is named by the node placing it.
  std::unordered_map<std::string, uint32_t> object_of_path;
  // Skips, for the warnings
  std::map<std::string, uint64_t> skipped_shapes;   // type -> shapes without triangles
  uint64_t line_segments = 0, points = 0;
  std::set<std::string> line_types, point_types;
  // Face sets given face normals by flattenOverSharedNormals(): still one-sided when solid.
  std::set<const SoNode*> flattened;
};

void finishShape(WalkContext& w) {
  if (w.shape && w.shape_triangles == 0) {
    const SoNode* s = w.shape;
    // Lines and points are counted by their own callbacks.
    if (!s->isOfType(SoVRMLIndexedLineSet::getClassTypeId()) &&
        !s->isOfType(SoVRMLPointSet::getClassTypeId()))
      ++w.skipped_shapes[s->getTypeId().getName().getString()];
  }
  w.shape = nullptr;
  w.shape_triangles = 0;
}

std::string nodeTypeName(const SoNode* n) {
  std::string t = n->getTypeId().getName().getString();
  if (t.rfind("VRML", 0) == 0) t.erase(0, 4);
  return t;
}

uint32_t objectForPath(WalkContext& w, const SoPath* path) {
  // The nearest named node on the *public* path names the object (SoPath, not
  // SoFullPath: the hidden parts — a Shape's geometry, an Inline's loaded file, a
  // PROTO's body — are left out, so an inlined or PROTO part is named by the node
  // that places it in this file: "Press_1", not the "Frame" inside the PROTO).
  int named = -1;
  for (int i = path->getLength() - 1; i >= 0 && named < 0; --i) {
    const SoNode* n = path->getNode(i);
    if (n->getName().getLength() > 0) named = i;
  }
  // Unnamed: the top-level node holding the shape (a child of the root) is the object.
  int key_len = named >= 0 ? named + 1 : std::min(2, path->getLength());
  std::string key(reinterpret_cast<const char*>(&key_len), sizeof key_len);
  for (int i = 0; i < key_len; ++i) {
    const SoNode* n = path->getNode(i);
    key.append(reinterpret_cast<const char*>(&n), sizeof n);
  }
  auto it = w.object_of_path.find(key);
  if (it != w.object_of_path.end()) return it->second;
  std::string name;
  if (named >= 0) {
    name = path->getNode(named)->getName().getString();
  } else {
    const SoNode* top = path->getNode(key_len - 1);
    int index = key_len >= 2 ? path->getIndex(key_len - 1) : 0;
    name = nodeTypeName(top) + "#" + std::to_string(index);
  }
  uint32_t id = w.builder->addObject(name);
  w.object_of_path.emplace(std::move(key), id);
  return id;
}

/// True when VRML97 lets a browser draw only the shape's front: the closed primitives
/// (a Cylinder or Cone only with all its parts), and `solid TRUE` faces whose normals
/// Coin generates, so that they face the front the `ccw` field names. Faces with normals
/// of their own stay two-sided: an exporter's normals may point either way.
bool isOneSided(const SoNode* node, const std::set<const SoNode*>& flattened) {
  if (node->isOfType(SoVRMLBox::getClassTypeId()) || node->isOfType(SoVRMLSphere::getClassTypeId())) return true;
  if (node->isOfType(SoVRMLCylinder::getClassTypeId())) {
    const auto* c = static_cast<const SoVRMLCylinder*>(node);
    return c->side.getValue() && c->top.getValue() && c->bottom.getValue();
  }
  if (node->isOfType(SoVRMLCone::getClassTypeId())) {
    const auto* c = static_cast<const SoVRMLCone*>(node);
    return c->side.getValue() && c->bottom.getValue();
  }
  if (node->isOfType(SoVRMLIndexedFaceSet::getClassTypeId())) {
    const auto* f = static_cast<const SoVRMLIndexedFaceSet*>(node);
    return f->solid.getValue() && (f->normal.getValue() == nullptr || flattened.count(node));
  }
  if (node->isOfType(SoVRMLElevationGrid::getClassTypeId())) {
    const auto* g = static_cast<const SoVRMLElevationGrid*>(node);
    return g->solid.getValue() && g->normal.getValue() == nullptr;
  }
  if (node->isOfType(SoVRMLExtrusion::getClassTypeId())) return static_cast<const SoVRMLExtrusion*>(node)->solid.getValue();
  return false;
}

SoCallbackAction::Response onShape(void* ud, SoCallbackAction* action, const SoNode* node) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  finishShape(w);
  w.shape = node;
  const SoPath* path = action->getCurPath();
  w.object_id = objectForPath(w, path);
  w.last_material_index = -1;
  w.normal_matrix = action->getModelMatrix().inverse().transpose();
  w.one_sided = isOneSided(node, w.flattened);
  // VRML texture: the ImageTexture of the Shape's Appearance (the tail's parent is the Shape).
  w.texture_file.clear();
  w.textured = false;
  for (int i = path->getLength() - 1; i >= 0; --i) {
    const SoNode* n = path->getNode(i);
    if (!n->isOfType(SoVRMLShape::getClassTypeId())) continue;
    const SoNode* app = static_cast<const SoVRMLShape*>(n)->appearance.getValue();
    if (app && app->isOfType(SoVRMLAppearance::getClassTypeId())) {
      const SoNode* tex = static_cast<const SoVRMLAppearance*>(app)->texture.getValue();
      if (tex && tex->isOfType(SoVRMLImageTexture::getClassTypeId())) {
        const auto* it = static_cast<const SoVRMLImageTexture*>(tex);
        // resolveTextureUrls() made a found image's URL absolute; others stay untextured.
        if (it->url.getNum() > 0 && fs::path(it->url[0].getString()).is_absolute()) {
          w.textured = true;
          w.texture_file = it->url[0].getString();
        }
      }
    }
    break;
  }
  return SoCallbackAction::CONTINUE;
}

uint32_t materialFor(WalkContext& w, SoCallbackAction* action, int index) {
  if (index == w.last_material_index) return w.last_material_id;
  SbColor ambient, diffuse, specular, emission;
  float shininess = 0.2f, transparency = 0.0f;
  action->getMaterial(ambient, diffuse, specular, emission, shininess, transparency, index);
  Material m;
  m.diffuse = {diffuse[0], diffuse[1], diffuse[2]};
  m.specular = {specular[0], specular[1], specular[2]};
  m.emissive = {emission[0], emission[1], emission[2]};
  float dsum = diffuse[0] + diffuse[1] + diffuse[2];
  m.ambient_intensity = dsum > 1e-6f
                            ? std::fmin(1.0f, (ambient[0] + ambient[1] + ambient[2]) / dsum)
                            : 0.2f;
  m.shininess = shininess;
  m.transparency = transparency;
  m.texture_file = w.texture_file;
  w.last_material_index = index;
  w.last_material_id = w.builder->addMaterial(m);
  return w.last_material_id;
}

void onTriangle(void* ud, SoCallbackAction* action, const SoPrimitiveVertex* v1,
                const SoPrimitiveVertex* v2, const SoPrimitiveVertex* v3) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  const SbMatrix& mm = action->getModelMatrix();
  const SoPrimitiveVertex* v[3] = {v1, v2, v3};
  float p[9], n[9], uv[6];
  for (int i = 0; i < 3; ++i) {
    SbVec3f wp, wn;
    mm.multVecMatrix(v[i]->getPoint(), wp);
    w.normal_matrix.multDirMatrix(v[i]->getNormal(), wn);
    p[3 * i] = wp[0], p[3 * i + 1] = wp[1], p[3 * i + 2] = wp[2];
    n[3 * i] = wn[0], n[3 * i + 1] = wn[1], n[3 * i + 2] = wn[2];
    const SbVec4f& tc = v[i]->getTextureCoords();
    uv[2 * i] = tc[0], uv[2 * i + 1] = tc[1];
  }
  uint32_t mat = materialFor(w, action, v1->getMaterialIndex());
  w.builder->addTriangle(p, n, w.textured ? uv : nullptr, w.object_id, mat, w.one_sided);
  ++w.shape_triangles;
}

void onLine(void* ud, SoCallbackAction* action, const SoPrimitiveVertex*, const SoPrimitiveVertex*) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  ++w.line_segments;
  w.line_types.insert(nodeTypeName(action->getCurPathTail()));
}

void onPoint(void* ud, SoCallbackAction* action, const SoPrimitiveVertex*) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  ++w.points;
  w.point_types.insert(nodeTypeName(action->getCurPathTail()));
}

Vec3f toVec(const SbVec3f& v) { return {v[0], v[1], v[2]}; }

Vec3f worldPoint(SoCallbackAction* action, const SbVec3f& p) {
  SbVec3f out;
  action->getModelMatrix().multVecMatrix(p, out);
  return toVec(out);
}

Vec3f worldDir(SoCallbackAction* action, const SbVec3f& d) {
  SbVec3f out;
  action->getModelMatrix().multDirMatrix(d, out);
  out.normalize();
  return toVec(out);
}

SoCallbackAction::Response onDirectionalLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLDirectionalLight*>(node);
  Light out;
  out.type = Light::Type::Directional;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.direction = worldDir(action, l->direction.getValue());
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onPointLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLPointLight*>(node);
  Light out;
  out.type = Light::Type::Point;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.position = worldPoint(action, l->location.getValue());
  out.attenuation = toVec(l->attenuation.getValue());
  out.radius_m = l->radius.getValue();
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onSpotLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLSpotLight*>(node);
  Light out;
  out.type = Light::Type::Spot;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.position = worldPoint(action, l->location.getValue());
  out.direction = worldDir(action, l->direction.getValue());
  out.attenuation = toVec(l->attenuation.getValue());
  out.radius_m = l->radius.getValue();
  out.cutoff_rad = l->cutOffAngle.getValue();
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onViewpoint(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* vp = static_cast<const SoVRMLViewpoint*>(node);
  Viewpoint out;
  out.description = vp->description.getValue().getString();
  out.position = worldPoint(action, vp->position.getValue());
  SbVec3f t, s;
  SbRotation r, so;
  action->getModelMatrix().getTransform(t, r, s, so);
  SbRotation world = vp->orientation.getValue() * r;  // Coin: a * b applies a first
  SbVec3f axis;
  float angle = 0;
  world.getValue(axis, angle);
  out.axis = toVec(axis);
  out.angle_rad = angle;
  out.field_of_view_rad = vp->fieldOfView.getValue();
  w->scene->viewpoints.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onBackground(void* ud, SoCallbackAction*, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* bg = static_cast<const SoVRMLBackground*>(node);
  if (!w->scene->has_background && bg->skyColor.getNum() > 0) {
    w->scene->has_background = true;
    w->scene->background_color = toVec(bg->skyColor[0]);
  }
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onNavigationInfo(void* ud, SoCallbackAction*, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  if (w->scene->headlight < 0) w->scene->headlight = static_cast<const SoVRMLNavigationInfo*>(node)->headlight.getValue() ? 1 : 0;
  return SoCallbackAction::CONTINUE;
}

std::string joinSet(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : ", ") + x;
  return out;
}

}  // namespace

void walkVrmlGraph(SoNode* root, const std::string& path, Scene& scene, Diagnostics& diag) {
  SceneBuilder builder(scene);
  WalkContext w;
  w.scene = &scene;
  w.builder = &builder;
  long widest = 0;
  if (const int flat = flattenOverSharedNormals(root, w.flattened, widest))
    diag.warning(path, 0, std::to_string(flat) + " IndexedFaceSet" + (flat == 1 ? " has" : "s have") +
                              " vertices shared by up to " + std::to_string(widest) +
                              " faces; they get face normals from tourgen (Coin's smooth normals take time "
                              "quadratic in such fans) and are drawn faceted");

  MessageScope scope;
  {  // Reserve the flat arrays once: Coin's count is exact for face sets and close for
     // primitives, and saves the vectors' doubling (about 1.6x the memory at 1M triangles).
    SoGetPrimitiveCountAction count;
    count.apply(root);
    const int estimate = std::max(0, count.getTriangleCount());
    builder.reserve(static_cast<std::size_t>(estimate) * 21 / 20 + 16);
  }
  SoCallbackAction ca;
  ca.addPreCallback(SoShape::getClassTypeId(), onShape, &w);
  ca.addTriangleCallback(SoShape::getClassTypeId(), onTriangle, &w);
  ca.addLineSegmentCallback(SoShape::getClassTypeId(), onLine, &w);
  ca.addPointCallback(SoShape::getClassTypeId(), onPoint, &w);
  ca.addPreCallback(SoVRMLDirectionalLight::getClassTypeId(), onDirectionalLight, &w);
  ca.addPreCallback(SoVRMLPointLight::getClassTypeId(), onPointLight, &w);
  ca.addPreCallback(SoVRMLSpotLight::getClassTypeId(), onSpotLight, &w);
  ca.addPreCallback(SoVRMLViewpoint::getClassTypeId(), onViewpoint, &w);
  ca.addPreCallback(SoVRMLBackground::getClassTypeId(), onBackground, &w);
  ca.addPreCallback(SoVRMLNavigationInfo::getClassTypeId(), onNavigationInfo, &w);
  ca.apply(root);
  finishShape(w);

  for (const CoinMessage& m : scope.messages) diag.warning(path, m.line, m.text);
  for (const auto& [type, count] : w.skipped_shapes) {
    std::string t = type.rfind("VRML", 0) == 0 ? type.substr(4) : type;
    diag.warning(path, 0, "skipped " + std::to_string(count) + " " + t + " shape" +
                              (count == 1 ? "" : "s") +
                              " that produced no triangles (empty geometry" +
                              (t == "Text" ? " or no font engine" : "") + ")");
  }
  if (w.line_segments > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.line_segments) + " line segment" +
                              (w.line_segments == 1 ? "" : "s") + " (" + joinSet(w.line_types) +
                              "): lines have no surface");
  if (w.points > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.points) + " point" +
                              (w.points == 1 ? "" : "s") + " (" + joinSet(w.point_types) +
                              "): points have no surface");
}

}  // namespace tourgen
