// libFuzzer harness for the VRML97 front end: any bytes, saved as a .wrl, must give a
// Scene or exactly one error, never a crash (make fuzz; not part of make test).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tourgen/scene/load.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/tourgen_fuzz_" + std::to_string(::getpid()) + ".wrl";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  tourgen::Diagnostics diag;
  auto scene = tourgen::loadScene(path, {}, diag);
  if (!scene && diag.errorCount() != 1) std::abort();  // bad input is exactly one error
  return 0;
}
