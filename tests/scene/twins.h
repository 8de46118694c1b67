#pragma once
// The twin tests' shared pieces (test_corpus.cpp, test_construct_twins.cpp): a file and the
// twin Castle's tovrmlx3d writes of it in the other encoding, each loaded by loadScene and
// compared by triangles and bounds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen::test {

/// One side of a twin pair as loadScene reads it.
struct TwinSide {
  bool loaded = false;  ///< loaded, or refused only because it holds no surface
  std::size_t triangles = 0;
  Bounds3f bounds;
  std::string error;  ///< the refusal when not loaded
};

/// `file` loaded with `asset_root` as the folder its references may resolve in.
inline TwinSide readTwinSide(const std::filesystem::path& file, const std::filesystem::path& asset_root) {
  LoadOptions options;
  options.asset_root = asset_root.string();
  Diagnostics d;
  auto s = loadScene(file.string(), options, d);
  TwinSide t;
  if (s) {
    t.loaded = true;
    t.triangles = s->triangleCount();
    t.bounds = s->bounds();
    return t;
  }
  t.error = d.firstError() ? formatDiagnostic(*d.firstError()) : std::string("refused without a message");
  // A valid file without a surface holds no geometry whether the loader refuses it or not.
  t.loaded = t.error.find("the model has no triangles") != std::string::npos;
  return t;
}

/// Both loaded with the same triangle count and bounds within 1e-4 of the first's largest
/// size (the tolerance of the stored twins' test, expectTwins).
inline bool sameGeometry(const TwinSide& a, const TwinSide& b) {
  if (!a.loaded || !b.loaded || a.triangles != b.triangles) return false;
  if (a.triangles == 0) return true;
  const Vec3f size = a.bounds.size();
  const double tol = 1e-4 * std::max({size.x, size.y, size.z});
  const float pa[6] = {a.bounds.min.x, a.bounds.min.y, a.bounds.min.z, a.bounds.max.x, a.bounds.max.y, a.bounds.max.z};
  const float pb[6] = {b.bounds.min.x, b.bounds.min.y, b.bounds.min.z, b.bounds.max.x, b.bounds.max.y, b.bounds.max.z};
  for (int i = 0; i < 6; ++i)
    if (!(std::fabs(static_cast<double>(pa[i]) - pb[i]) <= tol)) return false;
  return true;
}

/// Runs `tovrmlx3d ORIGINAL OPTIONS > TWIN 2> TWIN.err` within `seconds`; its exit status.
/// Callers convert one file at a time: two tovrmlx3d processes that open the same file (an
/// EXTERNPROTO's, an Inline's) can make one of them fail to open it ("Try again": a lock the
/// other holds), and tovrmlx3d then says so as a warning and writes a twin without it. A
/// conversion that says "Try again" anyway is run again, up to three times.
inline int writeTwin(const std::filesystem::path& original, const std::string& options,
                     const std::filesystem::path& twin, int seconds) {
  const std::string command = "timeout " + std::to_string(seconds) + " tovrmlx3d '" + original.string() + "' " +
                              options + " > '" + twin.string() + "' 2> '" + twin.string() + ".err'";
  int status = -1;
  for (int attempt = 0; attempt < 3; ++attempt) {
    status = std::system(command.c_str());
    if (status == 0 && slurp(twin.string() + ".err").find("Try again") == std::string::npos) break;
  }
  return status;
}

}  // namespace tourgen::test
