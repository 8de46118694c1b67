// Every format assimp reads (glTF 2.0, OBJ, COLLADA, FBX, STL, PLY, 3DS, IFC, …).
// We walk the node hierarchy ourselves, so instanced meshes are placed once per node
// (no aiProcess_PreTransformVertices), and report what assimp skipped.
#include <assimp/DefaultIOSystem.h>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <unordered_set>
#include <iterator>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <functional>
#include <unordered_map>
#include <utility>
#include <vector>
#include <assimp/LogStream.hpp>
#include <assimp/postprocess.h>
#include <assimp/importerdesc.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "assimp_animation.h"
#include "loaders.h"
#include "references.h"
#include "scene_builder.h"
#include "tourgen/base/paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

std::string formatName(const std::string& ext, const Assimp::Importer& imp) {
  static const std::map<std::string, std::string> names = {
      {"gltf", "glTF 2.0"}, {"glb", "glTF 2.0 (binary)"}, {"obj", "Wavefront OBJ"},
      {"dae", "COLLADA"},   {"fbx", "FBX"},               {"stl", "STL"},
      {"ply", "PLY"},       {"3ds", "3DS"},               {"ifc", "IFC"}};
  auto it = names.find(ext);
  if (it != names.end()) return it->second;
  int index = static_cast<int>(imp.GetImporterIndex(ext.c_str()));
  const aiImporterDesc* desc = index >= 0 ? imp.GetImporterInfo(static_cast<size_t>(index)) : nullptr;
  return desc ? desc->mName : ext;
}

/// Collects assimp's warnings and errors while one file is read.
class CollectingStream : public Assimp::LogStream {
 public:
  explicit CollectingStream(std::vector<std::string>& out) : out_(out) {}
  void write(const char* message) override {
    std::string m = message;
    while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.pop_back();
    out_.push_back(m);
  }

 private:
  std::vector<std::string>& out_;
};

/// assimp's file system for one load: only the model file and files inside the asset root
/// open (assimp's importers open a glTF's buffers, an OBJ's material library, ... by
/// themselves), and only for reading. What it refused, for the warnings, named relative
/// to the model's folder as a model writes its references.
class RootedIOSystem : public Assimp::DefaultIOSystem {
 public:
  RootedIOSystem(const AssetRoot& root, const std::string& model_path) : root_(root) {
    std::error_code ec;
    model_dir_ = fs::absolute(model_path, ec).parent_path().lexically_normal();
  }
  bool Exists(const char* file) const override { return allowed(file, "rb") && DefaultIOSystem::Exists(file); }
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
    return allowed(file, mode) ? DefaultIOSystem::Open(file, mode) : nullptr;
  }
  /// The files refused, in the order first asked for.
  const std::vector<std::string>& refused() const { return refused_; }
  /// The files inside the root refused because they are no regular file (a FIFO would
  /// block the importer's fopen until the load timeout, a device for ever): name, kind.
  const std::vector<std::pair<std::string, std::string>>& notRegular() const { return not_regular_; }

 private:
  /// `file` as the model names its references: relative to the model's folder when inside it.
  std::string asNamed(const char* file) const {
    std::error_code ec;
    const fs::path abs = fs::absolute(file, ec).lexically_normal();
    const fs::path rel = abs.lexically_relative(model_dir_);
    return ec || rel.empty() ? abs.string() : rel.string();
  }
  bool allowed(const char* file, const char* mode) const {
    const std::string m = mode ? mode : "";
    if (file && m.find_first_of("wa+") == std::string::npos && root_.contains(file)) {
      // stat only, never opened: a FIFO, a device or a socket is refused (a folder, asked
      // about on the way to a file, and a missing file are the importer's to find out).
      const std::string kind = notARegularFile(file);
      if (kind.empty() || kind == "not found" || kind == "a folder") return true;
      const std::string name = asNamed(file);
      if (std::find_if(not_regular_.begin(), not_regular_.end(), [&](const auto& p) { return p.first == name; }) ==
          not_regular_.end())
        not_regular_.push_back({name, kind});
      return false;
    }
    std::error_code ec;
    // A folder is asked about on the way to a file (the OBJ importer's ../victim for
    // ../victim/evil.mtl): refused, and said of the file only.
    if (!file || fs::is_directory(file, ec)) return false;
    const fs::path abs = fs::absolute(file, ec).lexically_normal();
    const fs::path rel = abs.lexically_relative(model_dir_);
    const std::string name = ec || rel.empty() ? abs.string() : rel.string();
    if (std::find(refused_.begin(), refused_.end(), name) == refused_.end()) refused_.push_back(name);
    return false;
  }
  const AssetRoot& root_;
  fs::path model_dir_;
  mutable std::vector<std::string> refused_;
  mutable std::vector<std::pair<std::string, std::string>> not_regular_;
};

/// The number after the first "line" or "Line" (then blanks, an optional ':' and
/// blanks) in assimp's text that fits an int; 0 when there is none. By hand, not with
/// std::regex and std::stoi: assimp quotes the file's own text (a material's name),
/// which may read "line 99999999999" (std::stoi threw) or be of any length.
int lineOf(const std::string& s) {
  for (std::size_t at = s.find("ine"); at != std::string::npos; at = s.find("ine", at + 1)) {
    if (at == 0 || (s[at - 1] != 'l' && s[at - 1] != 'L')) continue;
    std::size_t i = at + 3;
    auto blanks = [&] {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    };
    blanks();
    if (i < s.size() && s[i] == ':') ++i;
    blanks();
    long long v = 0;
    std::size_t digits = 0;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++digits)
      if (v <= INT_MAX) v = 10 * v + (s[i] - '0');  // stops growing once too big
    if (digits > 0 && v <= INT_MAX) return static_cast<int>(v);
  }
  return 0;
}

/// `text` with each run of digits replaced by one '#' (warnings of one kind compare equal).
std::string withoutNumbers(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool digit = text[i] >= '0' && text[i] <= '9';
    if (!digit) out += text[i];
    else if (i == 0 || text[i - 1] < '0' || text[i - 1] > '9') out += '#';
  }
  return out;
}

Vec3f toVec(const aiVector3D& v) { return {v.x, v.y, v.z}; }
Vec3f toVec(const aiColor3D& c) { return {c.r, c.g, c.b}; }

/// `am` as a Material; a texture file outside `root` is left out, its name added to
/// `refused_textures` (as the file wrote it).
Material convertMaterial(const aiMaterial* am, const fs::path& dir, const AssetRoot& root,
                         std::set<std::string>& refused_textures) {
  Material m;
  aiColor4D c;
  if (am->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS) m.diffuse = {c.r, c.g, c.b};
  else if (am->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) m.diffuse = {c.r, c.g, c.b};
  if (am->Get(AI_MATKEY_COLOR_SPECULAR, c) == AI_SUCCESS) m.specular = {c.r, c.g, c.b};
  if (am->Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) m.emissive = {c.r, c.g, c.b};
  float f = 0;
  if (am->Get(AI_MATKEY_SHININESS, f) == AI_SUCCESS) m.shininess = std::clamp(f / 128.0f, 0.0f, 1.0f);
  if (am->Get(AI_MATKEY_OPACITY, f) == AI_SUCCESS) m.transparency = std::clamp(1.0f - f, 0.0f, 1.0f);
  aiString tex;
  if (am->GetTexture(aiTextureType_BASE_COLOR, 0, &tex) == AI_SUCCESS ||
      am->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS) {
    std::string t = tex.C_Str();
    if (!t.empty() && t[0] == '*') {
      m.texture_file = t;  // embedded
    } else if (!t.empty()) {
      const std::string as_written = t;
      std::replace(t.begin(), t.end(), '\\', '/');
      if (t.rfind("file://", 0) == 0) t.erase(0, 7);
      fs::path p(t);
      const std::string file = (p.is_absolute() ? p : dir / p).lexically_normal().string();
      if (root.contains(file)) m.texture_file = file;
      else refused_textures.insert(as_written);
    }
  }
  return m;
}

aiMatrix4x4 globalTransform(const aiNode* node) {
  aiMatrix4x4 m;
  for (const aiNode* n = node; n; n = n->mParent) m = n->mTransformation * m;
  return m;
}

/// VRML axis-angle of the rotation that takes (-Z forward, +Y up) to (forward, up).
void orientationFrom(const Eigen::Vector3f& forward, const Eigen::Vector3f& up_hint, Viewpoint& vp) {
  Eigen::Vector3f f = forward.normalized();
  Eigen::Vector3f r = f.cross(up_hint);
  if (r.norm() < 1e-6f) r = f.cross(Eigen::Vector3f(0, 0, 1));
  r.normalize();
  Eigen::Vector3f u = r.cross(f);
  Eigen::Matrix3f R;
  R.col(0) = r, R.col(1) = u, R.col(2) = -f;
  Eigen::AngleAxisf aa(R);
  vp.axis = {aa.axis().x(), aa.axis().y(), aa.axis().z()};
  vp.angle_rad = aa.angle();
}

constexpr uint32_t kNoMaterial = UINT32_MAX;

struct Walk {
  const aiScene* ai = nullptr;
  SceneBuilder* builder = nullptr;
  std::vector<Material> materials;    // converted, per assimp material
  std::vector<uint32_t> material_of;  // assimp material index -> ours, kNoMaterial until used
  std::vector<bool> textured;          // per assimp material
  std::vector<uint32_t> untextured_of;  // assimp material index -> ours without its texture
  uint64_t skipped_points = 0, skipped_lines = 0;
  /// Textured meshes without texture coordinates: (object, assimp material) -> triangles.
  std::map<std::pair<uint32_t, unsigned>, uint64_t> without_uv;
  std::unordered_map<const aiNode*, uint32_t> object_of;  ///< node that places meshes -> its object
};

/// Faces placed by `node` and its subtree (meshes count once per node that places them).
std::size_t placedTriangles(const aiScene* ai, const aiNode* node) {
  std::size_t n = 0;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) n += ai->mMeshes[node->mMeshes[k]]->mNumFaces;
  for (unsigned c = 0; c < node->mNumChildren; ++c) n += placedTriangles(ai, node->mChildren[c]);
  return n;
}

void walkNode(Walk& w, const aiNode* node, const aiMatrix4x4& parent, int& unnamed) {
  const aiMatrix4x4 m = parent * node->mTransformation;
  if (node->mNumMeshes > 0) {
    aiMatrix3x3 nm(m);
    nm.Inverse().Transpose();
    std::string name = node->mName.C_Str();
    if (name.empty() && w.ai->mMeshes[node->mMeshes[0]]->mName.length > 0)
      name = w.ai->mMeshes[node->mMeshes[0]]->mName.C_Str();
    if (name.empty()) name = "node#" + std::to_string(unnamed++);
    const uint32_t object_id = w.builder->addObject(name);
    w.object_of[node] = object_id;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* mesh = w.ai->mMeshes[node->mMeshes[k]];
      const unsigned mi = mesh->mMaterialIndex;
      const bool known = mi < w.materials.size();
      const bool with_uv = known && w.textured[mi] && mesh->HasTextureCoords(0);
      // A texture needs coordinates (an OBJ face without vt has none): such a mesh takes
      // the material without its texture, and the walk counts its triangles for a warning.
      const bool texture_lost = known && w.textured[mi] && !with_uv;
      uint32_t mat = 0;
      if (!known) {
        mat = w.builder->addMaterial(Material{});
      } else if (!texture_lost) {
        if (w.material_of[mi] == kNoMaterial) w.material_of[mi] = w.builder->addMaterial(w.materials[mi]);
        mat = w.material_of[mi];
      } else {
        if (w.untextured_of[mi] == kNoMaterial) {
          Material bare = w.materials[mi];
          bare.texture_file.clear();
          w.untextured_of[mi] = w.builder->addMaterial(bare);
        }
        mat = w.untextured_of[mi];
      }
      for (unsigned fi = 0; fi < mesh->mNumFaces; ++fi) {
        const aiFace& face = mesh->mFaces[fi];
        if (face.mNumIndices == 1) { ++w.skipped_points; continue; }
        if (face.mNumIndices == 2) { ++w.skipped_lines; continue; }
        if (face.mNumIndices != 3) continue;  // aiProcess_Triangulate leaves none
        float p[9], n[9], uv[6];
        for (int v = 0; v < 3; ++v) {
          const unsigned idx = face.mIndices[v];
          aiVector3D wp = m * mesh->mVertices[idx];
          p[3 * v] = wp.x, p[3 * v + 1] = wp.y, p[3 * v + 2] = wp.z;
          if (mesh->HasNormals()) {
            aiVector3D wn = nm * mesh->mNormals[idx];
            n[3 * v] = wn.x, n[3 * v + 1] = wn.y, n[3 * v + 2] = wn.z;
          }
          if (with_uv) {
            uv[2 * v] = mesh->mTextureCoords[0][idx].x;
            uv[2 * v + 1] = mesh->mTextureCoords[0][idx].y;
          }
        }
        w.builder->addTriangle(p, mesh->HasNormals() ? n : nullptr, with_uv ? uv : nullptr,
                               object_id, mat);
        if (texture_lost) ++w.without_uv[{object_id, mi}];
      }
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) walkNode(w, node->mChildren[c], m, unnamed);
}

/// An IFC (ISO 10303-21) file ends with END-ISO-10303-21; a file cut short loads as a few
/// of its triangles without a word from assimp (48 of 35,906 for one cut in half), so the
/// last bytes are checked first (only comments and blanks may follow the end line).
bool ifcComplete(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 4096);
  std::string last(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(last.data(), tail);
  return last.find("END-ISO-10303-21;") != std::string::npos;
}

/// glTF's node hierarchy, checked before assimp walks it recursively: a chain of 20,000
/// nodes overflowed its stack, and a node listed among its own descendants would recurse
/// forever. Returns an error text, "" when fine or when the JSON is not readable here (then
/// assimp says what is wrong). .gltf is JSON; .glb holds the JSON as its first chunk.
constexpr int kMaxGltfDepth = 1000;

/// The JSON of a .gltf, or of a .glb's first chunk; discarded when it is not readable here
/// (then assimp says what is wrong).
nlohmann::json gltfJson(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  std::string json;
  if (ext == "glb") {
    unsigned char head[20];
    if (!in.read(reinterpret_cast<char*>(head), sizeof head)) return "";
    auto u32 = [&](int at) {
      return static_cast<std::uint32_t>(head[at]) | static_cast<std::uint32_t>(head[at + 1]) << 8 |
             static_cast<std::uint32_t>(head[at + 2]) << 16 | static_cast<std::uint32_t>(head[at + 3]) << 24;
    };
    const std::uint32_t total = u32(8), chunk = u32(12), type = u32(16);
    if (u32(0) != 0x46546C67u || type != 0x4E4F534Au || chunk > total) return nlohmann::json::value_t::discarded;
    json.resize(chunk);
    if (!in.read(json.data(), chunk)) return nlohmann::json::value_t::discarded;
  } else {
    json.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return nlohmann::json::parse(json, nullptr, false);  // no exceptions
}

/// The node hierarchy's problem (see above), "" when fine or not readable here.
std::string gltfHierarchyProblem(const nlohmann::json& doc) {
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("nodes") || !doc["nodes"].is_array()) return "";
  const nlohmann::json& nodes = doc["nodes"];
  const std::size_t n = nodes.size();
  std::vector<std::vector<std::size_t>> children(n);
  // glTF's hierarchy is a set of trees: a node with two parents would be copied by the
  // importer for each (30 levels of two parents each: a billion copies of a 2 kB file).
  constexpr std::size_t kNoParent = static_cast<std::size_t>(-1);
  std::vector<std::size_t> parent(n, kNoParent);
  for (std::size_t i = 0; i < n; ++i) {
    const nlohmann::json& c = nodes[i].is_object() && nodes[i].contains("children") ? nodes[i]["children"] : nlohmann::json();
    if (!c.is_array()) continue;
    for (const nlohmann::json& k : c) {
      if (!k.is_number_unsigned() || k.get<std::size_t>() >= n) return "";  // assimp reports bad indices
      const std::size_t child = k.get<std::size_t>();
      if (parent[child] != kNoParent)
        return "node " + std::to_string(child) + " is a child of node " + std::to_string(parent[child]) +
               (parent[child] == i ? " twice" : " and of node " + std::to_string(i)) +
               "; glTF's node hierarchy must be a set of trees (the importer would copy it for every parent)";
      parent[child] = i;
      children[i].push_back(child);
    }
  }
  // Depth-first from every node, iteratively; 0 unvisited, 1 on the current path, 2 done.
  std::vector<char> state(n, 0);
  std::vector<int> depth(n, 0);
  for (std::size_t root = 0; root < n; ++root) {
    if (state[root]) continue;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{root, 0}};  // node, next child
    state[root] = 1, depth[root] = 1;
    while (!stack.empty()) {
      auto& [v, next] = stack.back();
      if (next == children[v].size()) {
        state[v] = 2;
        stack.pop_back();
        continue;
      }
      const std::size_t w = children[v][next++];
      if (state[w] == 1) return "node " + std::to_string(w) + " is listed among its own descendants (a cycle)";
      if (state[w] == 2) continue;  // shared below another parent: its depth was checked there
      state[w] = 1, depth[w] = depth[v] + 1;
      if (depth[w] > kMaxGltfDepth)
        return "the node hierarchy nests more than " + std::to_string(kMaxGltfDepth) + " levels deep (at node " +
               std::to_string(w) + "); tourgen refuses it before the importer, which would run out of stack";
      stack.push_back({w, 0});
    }
  }
  return "";
}

/// The first of a glTF's buffers whose file (not a data: URI; http: and the like are
/// never fetched) lies outside the asset root ("../../../../etc/passwd" was read as vertex
/// data), as an error text; "" when there is none. Its geometry is in the buffer, so the
/// model cannot load without it. (Images are checked as textures, convertMaterial().)
std::string gltfBufferOutside(const nlohmann::json& doc, const std::string& path, const AssetRoot& root) {
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("buffers") || !doc["buffers"].is_array()) return "";
  const fs::path dir = fs::path(path).parent_path();
  const nlohmann::json& list = doc["buffers"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_object() || !list[i].contains("uri") || !list[i]["uri"].is_string()) continue;
    const std::string uri = list[i]["uri"].get<std::string>();
    const std::string local = localPathOfUrl(uri, dir);
    if (local.empty() || root.contains(local)) continue;
    return root.outside("buffer " + std::to_string(i), uri) + "; the model's geometry is in it, so it cannot load";
  }
  return "";
}

/// IFC (STEP) entity references, checked before assimp follows them: one reference to an
/// entity the file does not define (#9867= IFCEXTRUDEDAREASOLID(#99999999999,…)) or an
/// entity numbered 0 crashed its importer. Scans the DATA section once, skipping strings
/// ('…', '' inside) and comments; returns an error text and its line, "" when fine.
std::string ifcReferenceProblem(const std::string& path, int& line_out) {
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t data = s.find("DATA;");
  if (data == std::string::npos) return "";
  std::unordered_set<unsigned long long> defined;
  struct Ref {
    unsigned long long id;
    int line;
  };
  std::vector<Ref> refs;
  int line = 1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(data), '\n'));
  bool statement_start = true;
  for (std::size_t i = data + 5; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '\n') ++line;
    if (c == '\'') {  // a string; '' is a quote inside it
      for (++i; i < s.size(); ++i) {
        if (s[i] == '\n') ++line;
        if (s[i] == '\'') {
          if (i + 1 < s.size() && s[i + 1] == '\'') ++i;
          else break;
        }
      }
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const std::size_t end = s.find("*/", i + 2);
      const std::size_t stop = end == std::string::npos ? s.size() : end + 1;
      line += static_cast<int>(std::count(s.begin() + static_cast<std::ptrdiff_t>(i), s.begin() + static_cast<std::ptrdiff_t>(stop), '\n'));
      i = stop;
      continue;
    }
    if (c == ';') {
      statement_start = true;
      if (i >= 6 && s.compare(i - 6, 7, "ENDSEC;") == 0) break;  // the end of the DATA section
      continue;
    }
    if (c == '#' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1]))) {
      std::size_t j = i + 1;
      unsigned long long id = 0;
      bool huge = false;
      for (; j < s.size() && std::isdigit(static_cast<unsigned char>(s[j])); ++j) {
        if (id > 1000000000000ull) huge = true;
        else id = id * 10 + static_cast<unsigned long long>(s[j] - '0');
      }
      std::size_t k = j;
      while (k < s.size() && (s[k] == ' ' || s[k] == '\t' || s[k] == '\r' || s[k] == '\n')) ++k;
      const bool definition = statement_start && k < s.size() && s[k] == '=';
      if (id == 0 || huge) {
        line_out = line;
        return std::string(definition ? "an entity is numbered #" : "a reference to #") + s.substr(i + 1, j - i - 1) +
               (huge ? ", beyond any entity number" : ", which STEP does not allow") + "; the file is damaged";
      }
      if (definition) defined.insert(id);
      else refs.push_back({id, line});
      statement_start = false;
      i = j - 1;
      continue;
    }
    if (!std::isspace(static_cast<unsigned char>(c))) statement_start = false;
  }
  for (const Ref& r : refs)
    if (!defined.count(r.id)) {
      line_out = r.line;
      return "a reference to #" + std::to_string(r.id) + ", which the file does not define; the file is damaged";
    }
  return "";
}

/// COLLADA index lists (<p>, <vcount>, <v>, <h>) hold whole numbers; assimp read one "nan"
/// as an index and then allocated for over a minute (9.5 GB). Checked before it sees the
/// file: every token of such an element a whole number below 2^31. Returns an error text
/// and its line, "" when fine.
std::string colladaIndexProblem(const std::string& s, int& line_out) {
  static const char* const kLists[] = {"p", "vcount", "v", "h", "ph"};
  for (std::size_t at = s.find('<'); at != std::string::npos; at = s.find('<', at + 1)) {
    std::size_t name_end = at + 1;
    while (name_end < s.size() && (std::isalnum(static_cast<unsigned char>(s[name_end])) || s[name_end] == '_' ||
                                   s[name_end] == ':' || s[name_end] == '-'))
      ++name_end;
    const std::string name = s.substr(at + 1, name_end - at - 1);
    if (std::none_of(std::begin(kLists), std::end(kLists), [&](const char* k) { return name == k; })) continue;
    const std::size_t open_end = s.find('>', name_end);
    if (open_end == std::string::npos) break;
    if (s[open_end - 1] == '/') continue;  // <p/>: empty
    const std::size_t close = s.find('<', open_end + 1);
    const std::size_t stop = close == std::string::npos ? s.size() : close;
    for (std::size_t i = open_end + 1; i < stop;) {
      while (i < stop && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      const std::size_t token = i;
      while (i < stop && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (token == i) break;
      const std::string t = s.substr(token, i - token);
      const bool digits = std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (digits && (t.size() < 10 || (t.size() == 10 && t <= "2147483647"))) continue;
      line_out = 1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(token), '\n'));
      return "the <" + name + "> index list holds " + quoteUserText(t, 24) +
             (digits ? ", beyond any vertex index" : ", not a whole number") +
             "; COLLADA indices are whole numbers from 0 (the file is damaged)";
    }
    at = stop - 1;  // the next tag: the one that closed this list
  }
  return "";
}

/// COLLADA <instance_node url="#id"> places a library node again; a node that instances
/// another twice, 30 levels deep, is a billion copies for the importer, and a node that
/// instances itself recurses without end. Counts the nodes the scene expands to over the
/// graph (each node once, times its uses) and refuses cycles and more than
/// kMaxColladaNodeCopies. Returns an error text, "" when fine or not readable here.
constexpr double kMaxColladaNodeCopies = 1e6;
std::string colladaInstancingProblem(const std::string& text) {
  pugi::xml_document doc;
  if (!doc.load_buffer(text.data(), text.size())) return "";  // assimp says what is wrong
  std::unordered_map<std::string, pugi::xml_node> by_id;
  for (pugi::xpath_node x : doc.select_nodes("//*[local-name()='node'][@id]"))
    by_id.emplace(x.node().attribute("id").value(), x.node());
  enum : char { kOpen = 1, kDone = 2 };
  std::unordered_map<const void*, std::pair<char, double>> memo;
  std::string problem;
  // copies(n): the nodes n expands to (itself, its child nodes, what it instances).
  std::function<double(pugi::xml_node, int)> copies = [&](pugi::xml_node n, int depth) -> double {
    if (depth > kMaxGltfDepth) {  // the same bound as glTF's: our recursion, and assimp's
      if (problem.empty())
        problem = "nodes nest more than " + std::to_string(kMaxGltfDepth) +
                  " levels deep (with what <instance_node> places); the importer would run out of stack";
      return 0;
    }
    auto& m = memo[n.internal_object()];
    if (m.first == kDone) return m.second;
    if (m.first == kOpen) {
      if (problem.empty())
        problem = std::string("node ") + quoteUserText(n.attribute("id").value(), 40) +
                  " instances itself (through <instance_node>); the importer would recurse without end";
      return 0;
    }
    m.first = kOpen;
    double sum = 1;
    for (pugi::xml_node c : n.children()) {
      const std::string name = c.name();
      const std::string local = name.substr(name.find(':') == std::string::npos ? 0 : name.find(':') + 1);
      if (local == "node") {
        sum += copies(c, depth + 1);
      } else if (local == "instance_node") {
        const std::string url = c.attribute("url").value();
        auto it = url.size() > 1 && url[0] == '#' ? by_id.find(url.substr(1)) : by_id.end();
        if (it != by_id.end()) sum += copies(it->second, depth + 1);
      }
      if (!problem.empty() || sum > kMaxColladaNodeCopies) break;
    }
    auto& done = memo[n.internal_object()];  // the map may have grown: look it up again
    done = {kDone, sum};
    return sum;
  };
  double total = 0;
  for (pugi::xpath_node x : doc.select_nodes("//*[local-name()='visual_scene']/*[local-name()='node']")) {
    total += copies(x.node(), 1);
    if (!problem.empty()) return problem;
    if (total > kMaxColladaNodeCopies)
      return "the scene's <instance_node> references expand to more than " +
             std::to_string(static_cast<long>(kMaxColladaNodeCopies)) +
             " node copies (a node instanced twice on every level); refused as an instancing bomb";
  }
  return "";
}

/// The checks of a file of these formats made before assimp reads it: a glTF's node
/// hierarchy and buffers, an IFC cut short or referring to what it lacks, a COLLADA file's
/// indices and instancing. False with one error in `diag`.
bool checkBeforeImport(const std::string& path, const std::string& ext, const AssetRoot& asset_root,
                       Diagnostics& diag) {
  if (ext == "gltf" || ext == "glb") {
    const nlohmann::json doc = gltfJson(path, ext);
    const std::string problem = gltfHierarchyProblem(doc);
    if (!problem.empty()) {
      diag.error(path, 0, problem);
      return false;
    }
    const std::string outside = gltfBufferOutside(doc, path, asset_root);
    if (!outside.empty()) {
      diag.error(path, 0, outside);
      return false;
    }
  }
  if (ext == "ifc" && !ifcComplete(path)) {
    diag.error(path, 0, "the IFC file is cut short: it does not end with END-ISO-10303-21; (an incomplete copy or "
                        "download?)");
    return false;
  }
  if (ext == "ifc") {
    int line = 0;
    const std::string problem = ifcReferenceProblem(path, line);
    if (!problem.empty()) {
      diag.error(path, line, problem);
      return false;
    }
  }
  if (ext == "dae") {
    int line = 0;
    std::ifstream in(path, std::ios::binary);  // read once for both checks
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string problem = colladaIndexProblem(text, line);
    if (!problem.empty()) {
      diag.error(path, line, problem);
      return false;
    }
    const std::string instancing = colladaInstancingProblem(text);
    if (!instancing.empty()) {
      diag.error(path, 0, instancing);
      return false;
    }
  }
  return true;
}

/// The scene's lights, placed by their nodes.
void addLights(const aiScene* ai, Scene& scene) {
  for (unsigned i = 0; i < ai->mNumLights; ++i) {
    const aiLight* l = ai->mLights[i];
    const aiNode* node = ai->mRootNode->FindNode(l->mName);
    const aiMatrix4x4 m = node ? globalTransform(node) : aiMatrix4x4();
    Light out;
    out.type = l->mType == aiLightSource_DIRECTIONAL ? Light::Type::Directional
               : l->mType == aiLightSource_SPOT      ? Light::Type::Spot
                                                     : Light::Type::Point;
    out.color = toVec(l->mColorDiffuse);
    float peak = std::max({out.color.x, out.color.y, out.color.z});
    if (peak > 1.0f) {  // assimp folds intensity into the colour
      out.intensity = std::min(peak, 1.0f);
      out.color = {out.color.x / peak, out.color.y / peak, out.color.z / peak};
    }
    out.position = toVec(m * l->mPosition);
    aiVector3D d = aiMatrix3x3(m) * l->mDirection;
    if (d.Length() > 0) d.Normalize();
    out.direction = toVec(d);
    out.attenuation = {l->mAttenuationConstant, l->mAttenuationLinear, l->mAttenuationQuadratic};
    out.cutoff_rad = l->mAngleOuterCone;
    scene.lights.push_back(out);
  }
}

/// The scene's cameras as viewpoints, placed by their nodes. `gltf`: the file is glTF.
void addCameras(const aiScene* ai, bool gltf, Scene& scene) {
  // assimp 5.2's glTF importer copies the node translation into mPosition as well and
  // gives the full angle in mHorizontalFOV (the doc says half); glTF cameras look down
  // their node's -Z by definition, so for glTF we take only the node.
  for (unsigned i = 0; i < ai->mNumCameras; ++i) {
    const aiCamera* c = ai->mCameras[i];
    const aiNode* node = ai->mRootNode->FindNode(c->mName);
    const aiMatrix4x4 m = node ? globalTransform(node) : aiMatrix4x4();
    const aiVector3D local_pos = gltf ? aiVector3D(0, 0, 0) : c->mPosition;
    const aiVector3D local_look = gltf ? aiVector3D(0, 0, -1) : c->mLookAt;
    const aiVector3D local_up = gltf ? aiVector3D(0, 1, 0) : c->mUp;
    Viewpoint vp;
    vp.description = c->mName.C_Str();
    vp.position = toVec(m * local_pos);
    aiVector3D f = aiMatrix3x3(m) * local_look, u = aiMatrix3x3(m) * local_up;
    orientationFrom({f.x, f.y, f.z}, {u.x, u.y, u.z}, vp);
    const float half_h = gltf ? c->mHorizontalFOV / 2 : c->mHorizontalFOV;
    // VRML's fieldOfView is the smaller of the two angles.
    vp.field_of_view_rad = c->mAspect > 1.0f ? 2.0f * std::atan(std::tan(half_h) / c->mAspect)
                                             : 2.0f * half_h;
    scene.viewpoints.push_back(vp);
  }
}

/// assimp's own warnings, without its "Warn,  T0: " prefix; repeats of one kind (the same
/// text up to its numbers) are reported once with their count.
void warnAboutAssimpLog(const std::vector<std::string>& log, const std::string& path, Diagnostics& diag) {
  std::vector<std::pair<std::string, int>> kinds;  // first text of a kind, count
  std::map<std::string, std::size_t> kind_index;
  for (const std::string& m : log) {
    std::string text = m;
    std::size_t colon = text.find(": ");
    if ((text.rfind("Warn", 0) == 0 || text.rfind("Error", 0) == 0) && colon != std::string::npos)
      text.erase(0, colon + 2);
    std::string kind = withoutNumbers(text);
    auto [it, fresh] = kind_index.emplace(kind, kinds.size());
    if (fresh) kinds.push_back({text, 0});
    ++kinds[it->second].second;
  }
  for (const auto& [text, count] : kinds)
    diag.warning(path, lineOf(text),
                 "assimp: " + text + (count > 1 ? " (and " + std::to_string(count - 1) + " more like it)" : ""));
}

}  // namespace

bool loadAssimpFile(const std::string& path, const LoadOptions& options, const AssetRoot& asset_root, Scene& scene,
                    NativeUp& native_up, Diagnostics& diag) {
  const std::string ext = lowerExtension(path);
  if (!checkBeforeImport(path, ext, asset_root, diag)) return false;
  Assimp::Importer imp;
  auto* files = new RootedIOSystem(asset_root, path);  // owned by the importer
  imp.SetIOHandler(files);
  if (ext == "dae" && options.up != UpAxis::Auto)
    imp.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);

  std::vector<std::string> log;
  Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL);
  auto* stream = new CollectingStream(log);  // owned by the logger
  Assimp::DefaultLogger::get()->attachStream(stream, Assimp::Logger::Warn | Assimp::Logger::Err);
  const aiScene* ai = imp.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType |
                                             aiProcess_ValidateDataStructure);
  Assimp::DefaultLogger::kill();

  if (!ai || !ai->mRootNode) {
    std::string why = imp.GetErrorString();
    if (why.empty() && !log.empty()) why = log.back();
    if (!files->notRegular().empty()) {
      const auto& [name, kind] = files->notRegular().front();
      diag.error(path, 0, "the file " + quoteUserText(name) + " names " + kind +
                              ", not a regular file: not read; the importer cannot read the model without it");
      return false;
    }
    if (!files->refused().empty()) {  // most likely why: say which file and what to do
      diag.error(path, 0, asset_root.outside("the file", files->refused().front()) + "; the importer cannot read the "
                                                                                       "model without it");
      return false;
    }
    diag.error(path, lineOf(why), "cannot read the model (assimp: " + why + ")");
    return false;
  }
  if (ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE) {
    diag.error(path, 0, "assimp read an incomplete scene (no geometry); check that this is a model file");
    return false;
  }
  scene.format = formatName(ext, imp);
  native_up = ext == "stl" || ext == "3ds" ? NativeUp::Z
              : ext == "ifc"               ? NativeUp::YAlreadyConverted
              : ext == "dae" && options.up == UpAxis::Auto ? NativeUp::YAlreadyConverted
                                                           : NativeUp::Y;

  const fs::path dir = fs::path(path).parent_path();
  SceneBuilder builder(scene);
  Walk w;
  w.ai = ai;
  w.builder = &builder;
  // Materials enter the Scene when a placed mesh uses them (assimp adds unused defaults).
  w.materials = std::vector<Material>(ai->mNumMaterials);
  std::set<std::string> refused_textures;
  for (unsigned i = 0; i < ai->mNumMaterials; ++i) {
    w.materials[i] = convertMaterial(ai->mMaterials[i], dir, asset_root, refused_textures);
    w.textured.push_back(!w.materials[i].texture_file.empty());
  }
  w.material_of.assign(ai->mNumMaterials, kNoMaterial);
  w.untextured_of.assign(ai->mNumMaterials, kNoMaterial);
  builder.reserve(placedTriangles(ai, ai->mRootNode));
  int unnamed = 0;
  walkNode(w, ai->mRootNode, aiMatrix4x4(), unnamed);

  addLights(ai, scene);
  addCameras(ai, ext == "gltf" || ext == "glb", scene);
  if (ai->mNumAnimations > 0 && (ext == "gltf" || ext == "glb"))
    readAssimpAnimation(ai, gltfChannels(gltfJson(path, ext)), w.object_of, path, scene, diag);
  else if (ai->mNumAnimations > 0)
    diag.warning(path, 0, "the model's " + std::to_string(ai->mNumAnimations) + " animation" +
                              (ai->mNumAnimations == 1 ? " is" : "s are") + " not played: tourgen reads animations " +
                              "from glTF, VRML97 and X3D files only (the model stays at rest)");

  for (const std::string& f : files->refused())
    diag.warning(path, 0, asset_root.outside("the file", f) + "; the importer went on without it");
  for (const auto& [name, kind] : files->notRegular())
    diag.warning(path, 0, "the file " + quoteUserText(name) + " names " + kind +
                              ", not a regular file: not read; the importer went on without it");
  for (const std::string& t : refused_textures)
    diag.warning(path, 0, asset_root.outside("texture", t) + "; the model is drawn without it");
  for (const auto& [key, triangles] : w.without_uv)
    diag.warning(path, 0, "object " + quoteUserText(scene.objects[key.first].name) + " has texture " +
                              quoteUserText(w.materials[key.second].texture_file, 240) +
                              " but no texture coordinates; its " + std::to_string(triangles) + " triangle" +
                              (triangles == 1 ? " is" : "s are") + " drawn untextured");
  if (w.skipped_lines > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.skipped_lines) +
                              " line primitives: lines have no surface");
  if (w.skipped_points > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.skipped_points) +
                              " point primitives: points have no surface");
  warnAboutAssimpLog(log, path, diag);
  return true;
}

}  // namespace tourgen
