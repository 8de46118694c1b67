// A glTF file's node animations as the Scene's AnimationSet (assimp_animation.h).
#include "assimp_animation.h"

#include <assimp/scene.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <set>
#include <vector>

namespace tourgen {

GltfChannels gltfChannels(const nlohmann::json& doc) {
  GltfChannels out;
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("animations") || !doc["animations"].is_array())
    return out;
  const nlohmann::json none = nlohmann::json::array();
  const nlohmann::json& nodes = doc.contains("nodes") && doc["nodes"].is_array() ? doc["nodes"] : none;
  const nlohmann::json& animations = doc["animations"];
  for (std::size_t a = 0; a < animations.size(); ++a) {
    const nlohmann::json& an = animations[a];
    if (!an.is_object() || !an.contains("channels") || !an["channels"].is_array() || !an.contains("samplers") ||
        !an["samplers"].is_array())
      continue;
    for (const nlohmann::json& ch : an["channels"]) {
      if (!ch.is_object() || !ch.contains("target") || !ch["target"].is_object() || !ch.contains("sampler")) continue;
      const nlohmann::json& target = ch["target"];
      if (!target.contains("node") || !target["node"].is_number_unsigned() || !target.contains("path") ||
          !target["path"].is_string() || !ch["sampler"].is_number_unsigned())
        continue;
      const std::size_t node = target["node"].get<std::size_t>(), sampler = ch["sampler"].get<std::size_t>();
      const std::string p = target["path"].get<std::string>();
      const char path = p == "translation" ? 'T' : p == "rotation" ? 'R' : p == "scale" ? 'S' : 0;
      if (!path || node >= nodes.size() || sampler >= an["samplers"].size()) continue;
      const nlohmann::json& s = an["samplers"][sampler];
      std::string interpolation = "LINEAR";
      if (s.is_object() && s.contains("interpolation") && s["interpolation"].is_string())
        interpolation = s["interpolation"].get<std::string>();
      std::string name;
      if (nodes[node].is_object() && nodes[node].contains("name") && nodes[node]["name"].is_string())
        name = nodes[node]["name"].get<std::string>();
      if (name.empty()) name = "nodes[" + std::to_string(node) + "]";  // assimp 5.2's name for it
      out[{static_cast<unsigned>(a), name, path}] = interpolation;
    }
  }
  return out;
}

namespace {

/// Bounds on what one model's animation may hold (beyond them: a warning, the rest left out).
constexpr std::size_t kMaxCurves = 100000;
constexpr std::size_t kMaxKeysPerCurve = 1000000;
constexpr std::size_t kMaxValues = 16000000;  ///< floats in all curves' values

Mat4d toMat4d(const aiMatrix4x4& a) {  // assimp: row-major, a[row][col]
  Mat4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.m[c * 4 + r] = a[static_cast<unsigned>(r)][static_cast<unsigned>(c)];
  return m;
}

/// A unit quaternion as axis (x y z) and angle [rad]; the identity as (0 0 1) 0.
void axisAngle(aiQuaternion q, double out[4]) {
  q.Normalize();
  const double s = std::sqrt(std::max(0.0, 1.0 - static_cast<double>(q.w) * q.w));
  const double angle = 2 * std::acos(std::clamp(static_cast<double>(q.w), -1.0, 1.0));
  if (s < 1e-9) {
    out[0] = 0, out[1] = 0, out[2] = 1, out[3] = 0;
    return;
  }
  out[0] = q.x / s, out[1] = q.y / s, out[2] = q.z / s, out[3] = angle;
}

const char* pathName(char path) { return path == 'T' ? "translation" : path == 'R' ? "rotation" : "scale"; }

class Reader {
 public:
  Reader(const aiScene* ai, const GltfChannels& channels, const std::string& path, Diagnostics& diag)
      : ai_(ai), channels_(channels), path_(path), diag_(diag) {}

  void read(Scene& scene, const std::unordered_map<const aiNode*, std::uint32_t>& object_of);

 private:
  /// Whether `n` or a node below it places a mesh (memoised; the depth is bounded before import).
  bool meshBelow(const aiNode* n) {
    if (auto it = mesh_below_.find(n); it != mesh_below_.end()) return it->second;
    bool any = n->mNumMeshes > 0;
    for (unsigned c = 0; c < n->mNumChildren; ++c) any = meshBelow(n->mChildren[c]) || any;
    return mesh_below_[n] = any;
  }
  void warn(const std::string& text) {
    if (said_.insert(text).second) diag_.warning(path_, 0, text);
  }
  int clockOf(unsigned a);
  void channel(unsigned a, const aiNodeAnim* ch, const aiNode* node);
  template <class Key, class Value>
  void curve(unsigned a, const aiNode* node, char path, const Key* keys, unsigned count, Value&& value);
  void makeNodes(const aiNode* n, int parent, const aiMatrix4x4& above);

  const aiScene* ai_;
  const GltfChannels& channels_;
  const std::string& path_;
  Diagnostics& diag_;
  AnimationSet set_;
  std::set<std::string> said_;
  std::unordered_map<const aiNode*, bool> mesh_below_;
  std::unordered_map<unsigned, int> clock_of_;
  /// Per animated node: (curve, field) routes, in the order met.
  std::unordered_map<const aiNode*, std::vector<std::pair<int, AnimField>>> routed_;
  std::unordered_map<const aiNode*, int> node_index_;
};

int Reader::clockOf(unsigned a) {
  if (auto it = clock_of_.find(a); it != clock_of_.end()) return it->second;
  const aiAnimation* an = ai_->mAnimations[a];
  const double tps = an->mTicksPerSecond > 0 ? an->mTicksPerSecond : 25;  // assimp's default rate
  AnimClock c;
  c.cycle_s = an->mDuration / tps;
  c.loop = true;
  c.name = an->mName.length > 0 ? an->mName.C_Str() : "animation " + std::to_string(a);
  int index = -1;
  if (!(c.cycle_s > 0) || !std::isfinite(c.cycle_s)) {
    char lasts[32];
    std::snprintf(lasts, sizeof lasts, "%g", c.cycle_s);
    warn("animation \"" + c.name + "\" lasts " + lasts +
         " s (it must last > 0 s): it is not played (what it moves stays at rest)");
  } else {
    set_.clocks.push_back(c);
    index = static_cast<int>(set_.clocks.size() - 1);
  }
  return clock_of_[a] = index;
}

/// One curve of a channel's keys (times in ticks; `value` writes a key's floats), routed to
/// the node's field: keys doubled for STEP, as a jump at each key.
template <class Key, class Value>
void Reader::curve(unsigned a, const aiNode* node, char path, const Key* keys, unsigned count, Value&& value) {
  const std::string node_name = node->mName.C_Str();
  auto it = channels_.find({a, node_name, path});
  if (!channels_.empty() && it == channels_.end()) return;  // assimp's own key of the rest value
  const int clock = clockOf(a);
  if (clock < 0 || count == 0) return;
  const std::string interpolation = it == channels_.end() ? "LINEAR" : it->second;
  const bool step = interpolation == "STEP";
  if (interpolation == "CUBICSPLINE")
    warn("CUBICSPLINE channels are played as linear between their keys (the tangents are not used)");
  const std::string name = set_.clocks[static_cast<std::size_t>(clock)].name + ": " + node_name + "." + pathName(path);
  const double tps = ai_->mAnimations[a]->mTicksPerSecond > 0 ? ai_->mAnimations[a]->mTicksPerSecond : 25;
  const double cycle = set_.clocks[static_cast<std::size_t>(clock)].cycle_s;
  const std::uint32_t width = path == 'R' ? 4 : 3;
  if (set_.curves.size() >= kMaxCurves || count > kMaxKeysPerCurve ||
      set_.values.size() + 2ull * count * width > kMaxValues)
    return warn(name + ": more keys or curves than tourgen animates (" + std::to_string(kMaxKeysPerCurve) +
                " keys a channel, " + std::to_string(kMaxCurves) + " channels); it stays at rest");
  std::vector<float> k, v;
  float prev[4] = {0, 0, 0, 0}, here[4];
  for (unsigned i = 0; i < count; ++i) {
    const double f = keys[i].mTime / tps / cycle;
    value(keys[i], here);
    bool finite = std::isfinite(f);
    for (std::uint32_t j = 0; j < width; ++j) finite = finite && std::isfinite(here[j]);
    if (!finite || f < -1e-6 || f > 1 + 1e-6 || (!k.empty() && f < k.back()))
      return warn(name + ": key " + std::to_string(i) + " is not a finite time within the animation after the one "
                         "before it; the channel is left out");
    const float key = static_cast<float>(std::clamp(f, 0.0, 1.0));
    if (step && i > 0) k.push_back(key), v.insert(v.end(), prev, prev + width);  // the value before, up to the key
    k.push_back(key), v.insert(v.end(), here, here + width);
    std::copy(here, here + width, prev);
  }
  AnimCurve c;
  c.kind = path == 'R' ? CurveKind::Orientation : CurveKind::Position;
  c.clock = clock;
  c.key_first = static_cast<std::uint32_t>(set_.keys.size());
  c.key_count = static_cast<std::uint32_t>(k.size());
  c.value_first = static_cast<std::uint32_t>(set_.values.size());
  c.width = width;
  c.name = name;
  set_.keys.insert(set_.keys.end(), k.begin(), k.end());
  set_.values.insert(set_.values.end(), v.begin(), v.end());
  set_.curves.push_back(c);
  const AnimField field = path == 'T' ? AnimField::Translation : path == 'R' ? AnimField::Rotation : AnimField::Scale;
  auto& routes = routed_[node];
  for (const auto& [other, f] : routes)
    if (f == field && set_.curves[static_cast<std::size_t>(other)].clock != clock)
      warn("node \"" + node_name + "\": its " + pathName(path) +
           " is set by more than one animation; tourgen plays every animation at once from t = 0, and the last "
           "one's channel wins");
  routes.push_back({static_cast<int>(set_.curves.size() - 1), field});
}

void Reader::channel(unsigned a, const aiNodeAnim* ch, const aiNode* node) {
  curve(a, node, 'T', ch->mPositionKeys, ch->mNumPositionKeys, [](const aiVectorKey& key, float* out) {
    out[0] = key.mValue.x, out[1] = key.mValue.y, out[2] = key.mValue.z;
  });
  curve(a, node, 'R', ch->mRotationKeys, ch->mNumRotationKeys, [](const aiQuatKey& key, float* out) {
    double aa[4];
    axisAngle(key.mValue, aa);
    for (int i = 0; i < 4; ++i) out[i] = static_cast<float>(aa[i]);
  });
  curve(a, node, 'S', ch->mScalingKeys, ch->mNumScalingKeys, [](const aiVectorKey& key, float* out) {
    out[0] = key.mValue.x, out[1] = key.mValue.y, out[2] = key.mValue.z;
  });
}

/// The AnimNodes of the animated nodes at and below `n`, parents first: `parent` the nearest
/// animated ancestor's index (-1: none), `above` the static matrices from its frame (or the
/// world's) to n's parent frame.
void Reader::makeNodes(const aiNode* n, int parent, const aiMatrix4x4& above) {
  int here = parent;
  aiMatrix4x4 next = above * n->mTransformation;
  if (routed_.count(n)) {
    AnimNode node;
    node.parent = parent;
    node.above = toMat4d(above);
    aiVector3D scaling, position;
    aiQuaternion rotation;
    n->mTransformation.Decompose(scaling, rotation, position);
    node.translation[0] = position.x, node.translation[1] = position.y, node.translation[2] = position.z;
    axisAngle(rotation, node.rotation);
    node.scale[0] = scaling.x, node.scale[1] = scaling.y, node.scale[2] = scaling.z;
    node.name = n->mName.C_Str();
    set_.nodes.push_back(node);
    here = static_cast<int>(set_.nodes.size() - 1);
    node_index_[n] = here;
    for (const auto& [curve, field] : routed_[n]) set_.routes.push_back({curve, field, here});
    next = aiMatrix4x4();  // the children's `above` starts at this node's frame
  }
  for (unsigned c = 0; c < n->mNumChildren; ++c) makeNodes(n->mChildren[c], here, next);
}

void Reader::read(Scene& scene, const std::unordered_map<const aiNode*, std::uint32_t>& object_of) {
  for (unsigned a = 0; a < ai_->mNumAnimations; ++a) {
    const aiAnimation* an = ai_->mAnimations[a];
    if (an->mNumMeshChannels > 0 || an->mNumMorphMeshChannels > 0)
      warn("morph target and mesh animations are not supported yet: those meshes stay at rest");
    for (unsigned c = 0; c < an->mNumChannels; ++c) {
      const aiNodeAnim* ch = an->mChannels[c];
      const aiNode* node = ai_->mRootNode->FindNode(ch->mNodeName);
      if (!node) {
        warn("an animation channel names node \"" + std::string(ch->mNodeName.C_Str()) +
             "\", which the scene does not hold; it is left out");
        continue;
      }
      if (meshBelow(node)) channel(a, ch, node);  // else it moves nothing drawn (a skin's joint: said below)
    }
  }
  for (unsigned m = 0; m < ai_->mNumMeshes; ++m)
    if (ai_->mMeshes[m]->HasBones())
      warn("skinned meshes are drawn at rest: skinning is not supported yet (their joints' animations are left out)");
  if (set_.curves.empty()) return;
  makeNodes(ai_->mRootNode, -1, aiMatrix4x4());
  set_.object_node.assign(scene.objects.size(), -1);
  std::function<void(const aiNode*, int)> attach = [&](const aiNode* n, int node) {
    if (auto it = node_index_.find(n); it != node_index_.end()) node = it->second;
    if (auto it = object_of.find(n); it != object_of.end() && it->second < set_.object_node.size())
      set_.object_node[it->second] = node;
    for (unsigned c = 0; c < n->mNumChildren; ++c) attach(n->mChildren[c], node);
  };
  attach(ai_->mRootNode, -1);
  // What slipped past the checks above (a node's matrix that decomposes into no finite
  // fields, a scale of 0): the model stays at rest, said.
  const std::vector<std::string> problems = animationProblems(set_, scene.objects.size(), scene.materials.size());
  if (!problems.empty())
    return warn("the model's animations are not played: " + problems.front() +
                (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more problems)" : ""));
  scene.animation = std::move(set_);
}

}  // namespace

void readAssimpAnimation(const aiScene* ai, const GltfChannels& channels,
                         const std::unordered_map<const aiNode*, std::uint32_t>& object_of, const std::string& path,
                         Scene& scene, Diagnostics& diag) {
  if (!ai || ai->mNumAnimations == 0 || !ai->mRootNode) return;
  Reader(ai, channels, path, diag).read(scene, object_of);
}

}  // namespace tourgen
