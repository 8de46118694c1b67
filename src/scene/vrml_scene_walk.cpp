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
#include <Inventor/VRMLnodes/SoVRMLMaterial.h>
#include <Inventor/VRMLnodes/SoVRMLTransform.h>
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
#include "vrml_animation.h"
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
  // Animation (null: none): the animated Transform instances open on the path (their
  // AnimNode indices), each with its node and rest world matrix.
  const VrmlAnimation* anim = nullptr;
  struct Open {
    const SoNode* node;
    int index;
  };
  std::vector<Open> open_nodes;
  std::vector<Mat4d> node_rest_world;                // per AnimNode
  std::vector<int> object_node;                      // per object made so far
  const SoNode* shape_material = nullptr;            // the current Shape's Material when it is routed
  std::map<std::pair<const SoNode*, std::string>, uint32_t> own_materials;  // (Material, texture) -> id
  bool anim_nodes_full = false;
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
  // Under an animated Transform: the object of that instance (static and moving triangles
  // never share an object).
  const int moving = w.open_nodes.empty() ? -1 : w.open_nodes.back().index;
  if (moving >= 0) key.append(reinterpret_cast<const char*>(&moving), sizeof moving);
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
  if (moving >= 0) {  // the named node lies above the moving Transform: name the part
    const SoNode* t = w.open_nodes.back().node;
    bool inside = false;  // the Transform is on the public path at or above the named node
    for (int i = 0; i <= (named >= 0 ? named : key_len - 1) && !inside; ++i) inside = path->getNode(i) == t;
    if (!inside) name += "/" + w.scene->animation.nodes[static_cast<std::size_t>(moving)].name;
  }
  uint32_t id = w.builder->addObject(name);
  w.object_of_path.emplace(std::move(key), id);
  if (w.anim) {
    w.object_node.resize(id + 1, -1);
    w.object_node[id] = moving;
  }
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
  w.shape_material = nullptr;
  for (int i = path->getLength() - 1; i >= 0; --i) {
    const SoNode* n = path->getNode(i);
    if (!n->isOfType(SoVRMLShape::getClassTypeId())) continue;
    const SoNode* app = static_cast<const SoVRMLShape*>(n)->appearance.getValue();
    if (app && app->isOfType(SoVRMLAppearance::getClassTypeId())) {
      const SoNode* mat = static_cast<const SoVRMLAppearance*>(app)->material.getValue();
      if (w.anim && mat && w.anim->materials.count(mat)) w.shape_material = mat;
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

/// The Scene material of the current Shape's routed Material node (one per node and
/// texture, shared with no other), with its routes the first time.
uint32_t ownMaterial(WalkContext& w, const Material& m) {
  const auto key = std::make_pair(w.shape_material, w.texture_file);
  if (auto it = w.own_materials.find(key); it != w.own_materials.end()) return it->second;
  const uint32_t id = w.builder->addOwnMaterial(m);
  w.own_materials.emplace(key, id);
  for (const VrmlRoutedField& r : w.anim->materials.at(w.shape_material))
    w.scene->animation.routes.push_back({r.curve, r.field, static_cast<int>(id)});
  return id;
}

Mat4d fromCoin(const SbMatrix& m) {  // Coin's row vectors (p · M) as column vectors: the same 16 numbers
  Mat4d r;
  for (int k = 0; k < 16; ++k) r.m[k] = m[k / 4][k % 4];
  return r;
}

/// An animated Transform's instance: its AnimNode, routes and rest world matrix.
SoCallbackAction::Response onTransformPre(void* ud, SoCallbackAction* action, const SoNode* node) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  if (!w.anim) return SoCallbackAction::CONTINUE;
  const auto found = w.anim->transforms.find(node);
  if (found == w.anim->transforms.end()) return SoCallbackAction::CONTINUE;
  AnimationSet& a = w.scene->animation;
  if (a.nodes.size() >= kMaxAnimNodes || a.routes.size() + found->second.size() > kMaxAnimRoutes) {
    w.anim_nodes_full = true;
    return SoCallbackAction::CONTINUE;
  }
  const auto* t = static_cast<const SoVRMLTransform*>(node);
  AnimNode n;
  n.parent = w.open_nodes.empty() ? -1 : w.open_nodes.back().index;
  const SbMatrix& before = action->getModelMatrix();
  n.above = n.parent < 0 ? fromCoin(before)
                         : multiply(affineInverse(w.node_rest_world[static_cast<std::size_t>(n.parent)]), fromCoin(before));
  SbVec3f axis;
  float angle = 0;
  for (int i = 0; i < 3; ++i) {
    n.translation[i] = t->translation.getValue()[i];
    n.scale[i] = t->scale.getValue()[i];
    n.center[i] = t->center.getValue()[i];
  }
  t->rotation.getValue().getValue(axis, angle);
  n.rotation[0] = axis[0], n.rotation[1] = axis[1], n.rotation[2] = axis[2], n.rotation[3] = angle;
  t->scaleOrientation.getValue().getValue(axis, angle);
  n.scale_orientation[0] = axis[0], n.scale_orientation[1] = axis[1], n.scale_orientation[2] = axis[2];
  n.scale_orientation[3] = angle;
  const auto label = w.anim->labels.find(node);
  n.name = node->getName().getLength() > 0 ? node->getName().getString()
           : label != w.anim->labels.end() ? label->second
                                           : std::string("Transform");
  SbMatrix local;
  local.setTransform(t->translation.getValue(), t->rotation.getValue(), t->scale.getValue(),
                     t->scaleOrientation.getValue(), t->center.getValue());
  local.multRight(before);  // Coin: local first, then the parent frame's matrix
  const int index = static_cast<int>(a.nodes.size());
  for (const VrmlRoutedField& r : found->second) a.routes.push_back({r.curve, r.field, index});
  a.nodes.push_back(std::move(n));
  w.node_rest_world.push_back(fromCoin(local));
  w.open_nodes.push_back({node, index});
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onTransformPost(void* ud, SoCallbackAction*, const SoNode* node) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  if (!w.open_nodes.empty() && w.open_nodes.back().node == node) w.open_nodes.pop_back();
  return SoCallbackAction::CONTINUE;
}

/// scene.animation from the walk: the clocks and curves, object_node; empty when no route
/// reached an instance or a material.
void finishAnimation(WalkContext& w, const std::string& path, Diagnostics& diag) {
  AnimationSet& a = w.scene->animation;
  if (!w.anim || a.routes.empty()) {
    a = AnimationSet();
    return;
  }
  a.clocks = w.anim->set.clocks;
  a.curves = w.anim->set.curves;
  a.keys = w.anim->set.keys;
  a.values = w.anim->set.values;
  if (!a.nodes.empty()) {
    a.object_node.assign(w.scene->objects.size(), -1);
    std::copy(w.object_node.begin(), w.object_node.begin() + static_cast<std::ptrdiff_t>(std::min(w.object_node.size(), a.object_node.size())),
              a.object_node.begin());
  }
  if (w.anim_nodes_full)
    diag.warning(path, 0, "the model animates more Transform instances or routes than tourgen follows (" +
                              std::to_string(kMaxAnimNodes) + " instances, " + std::to_string(kMaxAnimRoutes) +
                              " routes); the others stay at rest");
  // The set's own checks (animation.h): what the extraction let through must evaluate; if a
  // case slipped past it, the model loads still, without its animation, and says why.
  if (const std::vector<std::string> bad = animationProblems(a, w.scene->objects.size(), w.scene->materials.size());
      !bad.empty()) {
    diag.warning(path, 0, "the model's animation is left out (it stays at rest): " + bad.front());
    a = AnimationSet();
  }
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
  w.last_material_id = w.shape_material ? ownMaterial(w, m) : w.builder->addMaterial(m);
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

void walkVrmlGraph(SoNode* root, const std::string& path, Scene& scene, Diagnostics& diag,
                   const VrmlAnimation* anim) {
  SceneBuilder builder(scene);
  WalkContext w;
  w.scene = &scene;
  w.builder = &builder;
  const bool animated = anim && (!anim->transforms.empty() || !anim->materials.empty());
  w.anim = animated ? anim : nullptr;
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
  if (w.anim) {
    ca.addPreCallback(SoVRMLTransform::getClassTypeId(), onTransformPre, &w);
    ca.addPostCallback(SoVRMLTransform::getClassTypeId(), onTransformPost, &w);
  }
  ca.apply(root);
  finishShape(w);
  finishAnimation(w, path, diag);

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
