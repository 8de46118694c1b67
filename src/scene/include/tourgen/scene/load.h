#pragma once
// Loading a model file into a Scene.
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

enum class UpAxis { Auto, Y, Z };

struct LoadOptions {
  UpAxis up = UpAxis::Auto;       ///< Auto: the format's convention (STL, IFC: Z; the rest: Y)
  double metres_per_unit = 1.0;   ///< scale applied after the up-axis change [Limit: > 0]
  /// false (the default): the file is read in a child process under the memory budget and
  /// the load timeout (tourgen/base/limits.h), so a crash or a bomb in Coin or assimp is an
  /// error naming the file. true: read in this process (tests of the readers, fuzzing).
  bool in_process = false;
  /// true: a load the loader has a warning about is refused, one error at the first
  /// warning's line (--strict). Also on for every load after setStrictLoading(true).
  bool strict = false;
  /// The folder a model's references (Inline, EXTERNPROTO, textures, Inventor File and
  /// Texture2, glTF buffers and images, OBJ material libraries, ...) may resolve in, it and
  /// below it (after `..`, percent escapes, file: URLs and symlinks). Empty: the default of
  /// setAssetRoot(), and when that is empty too, the folder of the model file. A reference
  /// elsewhere is not opened: it is skipped with a warning naming its URL (a glTF whose
  /// buffer is elsewhere cannot load: one error naming it). The model file itself is
  /// always read. A root that is not an existing folder is one error.
  std::string asset_root;
  /// false (the default): a model that holds no triangles (only lines, points, a
  /// Background, PROTO declarations, nothing) is refused, one error "the model has no
  /// triangles" (nothing to walk around or render). true: it loads, empty, with that
  /// message as a warning (so --strict still refuses it): `tourgen inspect` reports
  /// what such a file holds. A file that cannot be read stays an error either way.
  bool allow_empty = false;
};

/// The asset root of every load whose LoadOptions name none (the CLI's --asset-root);
/// empty: the model's own folder.
void setAssetRoot(const std::string& dir);
const std::string& assetRoot();

/// Makes every load strict (the CLI's global --strict), or not.
void setStrictLoading(bool strict);
bool strictLoading();

/// Loads `path` into a world-space Scene (+Y up, metres).
/// VRML97 (.wrl, .wrz, gzip or plain; also VRML 1.0 and Open Inventor .iv) through Coin3D
/// with Inline, PROTO and EXTERNPROTO resolved relative to the including file (and only
/// inside the asset root, LoadOptions::asset_root), what Coin
/// cannot parse but a browser skips (unknown nodes and fields) left out with a warning;
/// X3D (.x3d, .x3dv, gzipped too) through tourgen's front end into the same path; every
/// other extension goes to assimp.
/// On success returns the Scene; warnings (what was skipped, how many, why) are in `diag`.
/// On bad input returns nullopt and `diag` holds exactly one error naming the file
/// (and the line where the format gives one); a reader that crashed, ran out of the
/// memory budget or of time is such an error too. An exception other than std::bad_alloc
/// thrown while reading propagates (as std::runtime_error from the child process; as
/// itself in process, where std::bad_alloc propagates too and the loader releases its
/// hold on Coin's state first).
///
/// Not thread-safe: Coin3D and assimp keep process-wide state that a load changes while
/// it reads (Coin's error handlers, search folders, EXTERNPROTO fetch and texture hooks;
/// assimp's DefaultLogger). Load from one thread at a time, and do not use Coin or
/// assimp's logger elsewhere in the process meanwhile. The Scene returned is plain data:
/// threads may share it read-only.
std::optional<Scene> loadScene(const std::string& path, const LoadOptions& options,
                               Diagnostics& diag);

/// Largest coordinate magnitude a model may have after scaling [m]; beyond it the
/// file is rejected (1e30 or NaN coordinates are bad data, not a factory).
constexpr double kMaxCoordinate_m = 1.0e6;

}  // namespace tourgen
