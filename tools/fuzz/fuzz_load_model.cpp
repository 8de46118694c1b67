// libFuzzer harness for the model loader as tourgen runs it: through the child-process
// isolation (scene/isolation.h). The first byte picks the format (the file's extension),
// the rest is the file. Whatever the readers do, loadScene must give a Scene or exactly
// one error naming the file: never a signal, a hang or a sanitizer report in tourgen.
// The readers run in the child, so their coverage does not guide this target (the
// in-process fuzz_load_vrml does that for the VRML front end); it checks the promise.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_input.h"
#include "tourgen/base/limits.h"
#include "tourgen/scene/load.h"

namespace {
const char* const kExtensions[] = {"wrl", "wrz", "iv", "gltf", "glb", "obj", "stl", "dae", "ifc", "ply", "off", "3ds", "fbx"};
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  tourgen::setMemoryBudgetBytes(std::uint64_t(1) << 30);  // a small input needs far less
  tourgen::setLoadTimeoutSeconds(10);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const char* ext = kExtensions[data[0] % (sizeof kExtensions / sizeof *kExtensions)];
  const std::string path = tourgen::fuzz::writeInput(ext, data + 1, size - 1);
  if (path.empty()) return 0;
  tourgen::Diagnostics diag;
  auto scene = tourgen::loadScene(path, {}, diag);
  if (!scene && diag.errorCount() != 1) std::abort();  // bad input is exactly one error
  if (!scene && diag.firstError()->file != path) std::abort();
  return 0;
}
