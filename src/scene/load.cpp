// loadScene(): checks the path, then (in a child process, isolation.h, unless asked to
// read in process) picks the front end by extension, brings the result into the world
// frame (+Y up, metres) and rejects coordinates no factory has.
#include "tourgen/scene/load.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "isolation.h"
#include "loaders.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// Rotates (x, y, z) of a Z-up file into Y-up: (x, z, -y).
/// sign = +1: Z-up -> Y-up; sign = -1: the inverse.
void rotateUp(Scene& s, int sign) {
  auto rot = [sign](float* v) {
    float y = v[1], z = v[2];
    if (sign > 0) v[1] = z, v[2] = -y;
    else v[1] = -z, v[2] = y;
  };
  for (std::size_t i = 0; i + 2 < s.positions.size(); i += 3) rot(&s.positions[i]);
  for (std::size_t i = 0; i + 2 < s.normals.size(); i += 3) rot(&s.normals[i]);
  for (Light& l : s.lights) {
    rot(&l.position.x);
    rot(&l.direction.x);
  }
  const Eigen::AngleAxisf up_rotation(sign * -static_cast<float>(M_PI) / 2, Eigen::Vector3f::UnitX());
  for (Viewpoint& vp : s.viewpoints) {
    rot(&vp.position.x);
    Eigen::AngleAxisf own(vp.angle_rad, Eigen::Vector3f(vp.axis.x, vp.axis.y, vp.axis.z).normalized());
    Eigen::AngleAxisf world(Eigen::Quaternionf(up_rotation) * Eigen::Quaternionf(own));
    vp.axis = {world.axis().x(), world.axis().y(), world.axis().z()};
    vp.angle_rad = world.angle();
  }
}

/// The animation follows the triangles into the turned frame: W'(t) = M · W(t), so each root
/// node's `above` (from the world to its parent frame) becomes M · above.
void turnAnimation(Scene& s, const Mat4d& m) {
  for (AnimNode& n : s.animation.nodes)
    if (n.parent < 0) n.above = multiply(m, n.above);
}

/// The matrix of rotateUp(s, sign).
Mat4d upRotation(int sign) {
  Mat4d m;
  m.m[5] = 0, m.m[10] = 0;
  m.m[2 * 4 + 1] = sign > 0 ? 1 : -1;  // y' = ±z
  m.m[1 * 4 + 2] = sign > 0 ? -1 : 1;  // z' = ∓y
  return m;
}

void scale(Scene& s, float k) {
  for (float& v : s.positions) v *= k;
  for (Light& l : s.lights) {
    l.position = {l.position.x * k, l.position.y * k, l.position.z * k};
    l.radius_m *= k;
  }
  for (Viewpoint& vp : s.viewpoints) vp.position = {vp.position.x * k, vp.position.y * k, vp.position.z * k};
}

std::string describeVertex(const float* v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v[0], v[1], v[2]);
  return buf;
}

/// One error for the first vertex that is not finite or lies beyond kMaxCoordinate_m.
bool checkCoordinates(const Scene& s, const std::string& path, Diagnostics& diag) {
  for (std::size_t i = 0; i + 2 < s.positions.size(); i += 3) {
    const float* v = &s.positions[i];
    const bool finite = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
    const bool in_range = finite && std::fabs(v[0]) <= kMaxCoordinate_m &&
                          std::fabs(v[1]) <= kMaxCoordinate_m && std::fabs(v[2]) <= kMaxCoordinate_m;
    if (in_range) continue;
    const std::size_t tri = i / 9;
    const std::string& object = s.objects.at(s.object_ids.at(tri)).name;
    std::ostringstream msg;
    msg << "object \"" << object << "\" has a vertex at " << describeVertex(v) << " m"
        << (finite ? ", beyond ±1e6 m" : ", which is not a number")
        << "; fix the coordinates in the file (or --units if the scale is wrong)";
    diag.error(path, 0, msg.str());
    return false;
  }
  return true;
}

bool isCoinExtension(const std::string& ext) {
  // X3D (.x3d, .x3dz, .x3dv, .x3dvz, and .gz of either) goes the same way: translated to
  // VRML97 text, the classic encoding through the XML one.
  return ext == "wrl" || ext == "wrz" || ext == "iv" || ext == "vrml" || ext == "gz" || ext == "x3d" || ext == "x3dz" ||
         ext == "x3dv" || ext == "x3dvz";
}

/// The checks of the path and options that need no reader; false with one error.
bool checkPathAndOptions(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  std::error_code ec;
  if (path.empty()) {
    diag.error("", 0, "no model file given");
    return false;
  }
  if (!fs::exists(path, ec)) {
    diag.error(path, 0, "no such file");
    return false;
  }
  if (fs::is_directory(path, ec)) {
    diag.error(path, 0, "is a directory, not a model file");
    return false;
  }
  if (!fs::is_regular_file(path, ec)) {
    diag.error(path, 0, "is " + fileKind(path) + ", not a model file");
    return false;
  }
  if (!(options.metres_per_unit > 0) || !std::isfinite(options.metres_per_unit)) {
    diag.error(path, 0, "units must be a positive number of metres per model unit");
    return false;
  }
  const std::string& root = options.asset_root.empty() ? assetRoot() : options.asset_root;
  if (!root.empty() && !fs::is_directory(root, ec)) {
    const std::string kind = fileKind(root);
    diag.error("", 0, "the asset root " + quoteUserText(root) +
                          (kind == "nothing" ? std::string(" does not exist")
                                             : " is " + (kind.empty() ? std::string("a file") : kind) + ", not a folder") +
                          " (--asset-root DIR names the folder a model's files may come from)");
    return false;
  }
  if (fs::file_size(path, ec) == 0) {
    diag.error(path, 0, "the file is empty");
    return false;
  }
  return true;
}

/// What reads files of this extension, for the isolation's messages.
std::string readerName(const std::string& ext) {
  if (ext == "x3d" || ext == "x3dz" || ext == "x3dv" || ext == "x3dvz") return "the X3D reader (tourgen's X3D front end, Coin3D)";
  if (isCoinExtension(ext)) return "the VRML reader (Coin3D)";
  if (ext == "ifc") return "the IFC importer (assimp)";
  if (ext == "gltf" || ext == "glb") return "the glTF importer (assimp)";
  if (ext == "dae") return "the COLLADA importer (assimp)";
  std::string up = ext;
  for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return "the " + (up.empty() ? std::string("model") : up) + " importer (assimp)";
}

/// The load itself, in this process, after checkPathAndOptions().
std::optional<Scene> loadChecked(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  const std::string ext = lowerExtension(path);
  Scene scene;
  scene.source_path = path;
  NativeUp native = NativeUp::Y;
  if (ext == "x3db") {
    diag.error(path, 0, "X3D's binary encoding (.x3db) is not read; convert the file to .x3d or .x3dv (e.g. with "
                        "tovrmlx3d)");
    return std::nullopt;
  }
  const bool coin = isCoinExtension(ext);
  const AssetRoot asset_root(path, options.asset_root.empty() ? assetRoot() : options.asset_root);
  const bool ok = coin ? loadVrmlFile(path, asset_root, scene, diag)
                       : loadAssimpFile(path, options, asset_root, scene, native, diag);
  if (!ok) return std::nullopt;

  // Up axis: the file's convention unless the user says otherwise.
  int rotate = 0;
  if (options.up == UpAxis::Z && native != NativeUp::YAlreadyConverted) rotate = +1;
  if (options.up == UpAxis::Y && native == NativeUp::YAlreadyConverted && ext == "ifc") rotate = -1;
  if (options.up == UpAxis::Auto && native == NativeUp::Z) rotate = +1;
  if (rotate != 0) rotateUp(scene, rotate);
  if (rotate != 0) turnAnimation(scene, upRotation(rotate));
  if (options.metres_per_unit != 1.0) scale(scene, static_cast<float>(options.metres_per_unit));
  if (options.metres_per_unit != 1.0) {
    Mat4d k;
    k.m[0] = k.m[5] = k.m[10] = options.metres_per_unit;
    turnAnimation(scene, k);
  }

  if (scene.triangleCount() == 0) {
    // The warnings so far usually say why (a missing Inline, only lines); name the first.
    const auto warnings = diag.warnings();
    std::string why = warnings.empty() ? std::string("nothing with a surface to walk around or render")
                                       : "first warning: " + formatDiagnostic(warnings.front());
    if (!options.allow_empty) {
      diag.error(path, 0, "the model has no triangles (" + why + ")");
      return std::nullopt;
    }
    // The warnings before this one are listed with it (inspect): not repeated here.
    diag.warning(path, 0, "the model has no triangles (nothing with a surface to walk around or render); plan, "
                          "render and run refuse it");
    return scene;
  }
  if (!checkCoordinates(scene, path, diag)) return std::nullopt;
  return scene;
}

}  // namespace

namespace {
bool g_strict = false;
std::string g_asset_root;
std::optional<Scene> loadUnchecked(const std::string& path, const LoadOptions& options, Diagnostics& diag);

/// --strict: the first warning this load added (after item `items_before` of `diag`)
/// becomes its one error, at its line; the load's other warnings are counted in it.
std::optional<Scene> refusedIfWarned(std::optional<Scene> scene, std::size_t items_before, Diagnostics& diag) {
  if (!scene) return scene;
  std::vector<Diagnostic> added(diag.items().begin() + static_cast<std::ptrdiff_t>(items_before), diag.items().end());
  if (added.empty()) return scene;
  Diagnostics refused;
  for (std::size_t i = 0; i < items_before; ++i) {
    const Diagnostic& d = diag.items()[i];
    if (d.severity == Severity::Warning) refused.warning(d.file, d.line, d.message);
    else refused.error(d.file, d.line, d.message);
  }
  const std::size_t more = added.size() - 1;
  refused.error(added[0].file, added[0].line,
                added[0].message + " (--strict refuses a model with warnings" +
                    (more ? "; " + std::to_string(more) + " more after this one" : std::string()) + ")");
  diag = std::move(refused);
  return std::nullopt;
}
}  // namespace

void setStrictLoading(bool strict) { g_strict = strict; }
void setAssetRoot(const std::string& dir) { g_asset_root = dir; }
const std::string& assetRoot() { return g_asset_root; }
bool strictLoading() { return g_strict; }

std::optional<Scene> loadScene(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  const std::size_t items_before = diag.items().size();
  const bool strict = options.strict || g_strict;
  std::optional<Scene> scene = loadUnchecked(path, options, diag);
  // Not `strict ? f(std::move(scene)) : scene`: that copies the Scene (an lvalue branch).
  if (strict) return refusedIfWarned(std::move(scene), items_before, diag);
  return scene;
}

namespace {
/// The load itself: checks, then a child process (or this one) reads the file.
std::optional<Scene> loadUnchecked(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  if (!checkPathAndOptions(path, options, diag)) return std::nullopt;
  if (options.in_process) return loadChecked(path, options, diag);
  if (isCoinExtension(lowerExtension(path))) initCoin();
  ChildLimits limits;
  limits.max_seconds = loadTimeoutSeconds();
  limits.max_bytes = memoryBudgetBytes();
  std::optional<Scene> scene = readInChildProcess(
      path, readerName(lowerExtension(path)), limits,
      [&](Diagnostics& child_diag) { return loadChecked(path, options, child_diag); }, diag);
  if (scene) scene->source_path = path;
  return scene;
}
}  // namespace

}  // namespace tourgen
