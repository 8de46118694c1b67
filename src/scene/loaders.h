#pragma once
// Internal: the format front ends behind loadScene(). Each fills `scene` in the
// file's own frame and units (Y-up conversion and scaling happen afterwards in
// load.cpp) and reports bad input as one error in `diag`, returning false.
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/load.h"
#include "tourgen/scene/scene.h"
#include "references.h"

class SoNode;

namespace tourgen {

/// Test-only: when set, the VRML reader calls it with each file's path and Coin root
/// (referenced) right after Coin parsed the file, while the reader holds Coin's search
/// folder and EXTERNPROTO hook for it. Tests throw from it to check that the reader
/// releases everything on every exit. Null in tourgen.
extern void (*g_vrml_parsed_hook)(const std::string& path, SoNode* root);

/// The file's up axis as the front end found it after its own conversions.
enum class NativeUp { Y, Z, YAlreadyConverted };

/// Initialises Coin and installs the VRML reader's handlers; once per process (later calls
/// do nothing). loadScene calls it before it forks the reader, so each child starts ready.
void initCoin();

/// Each opens only files inside `asset_root` (references.h) besides `path` itself.
bool loadVrmlFile(const std::string& path, const AssetRoot& asset_root, Scene& scene, Diagnostics& diag);
bool loadAssimpFile(const std::string& path, const LoadOptions& options, const AssetRoot& asset_root, Scene& scene,
                    NativeUp& native_up, Diagnostics& diag);

/// Reads a whole file, inflating it when it is gzip-compressed. False with `why` if
/// unreadable, or when a compressed file unpacks to more than kMaxGzipRatio times its size
/// beyond kMinGzipBombBytes (a bomb), or to more than the memory budget allows parsing
/// (kParseBytesPerTextByte per byte of text).
constexpr double kMaxGzipRatio = 200;
constexpr double kMinGzipBombBytes = 64e6;
constexpr double kParseBytesPerTextByte = 8;
bool readFileMaybeGzip(const std::string& path, std::string& bytes, std::string& why);

}  // namespace tourgen
