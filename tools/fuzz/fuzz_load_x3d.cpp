// libFuzzer harness for the X3D front end, in process (so its coverage guides the fuzzer):
// the first byte picks the encoding (even: XML, saved as .x3d; odd: classic, as .x3dv), the
// rest is the file. It must give a Scene or exactly one error, never a crash (make fuzz).
// What the translation hands to Coin is VRML97 text that the VRML97 pre-checks see first.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_input.h"
#include "fuzz_load.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path = tourgen::fuzz::writeInput(data[0] % 2 == 0 ? "x3d" : "x3dv", data + 1, size - 1);
  if (path.empty()) return 0;
  tourgen::fuzz::loadsOrFailsWithOneError(path);
  return 0;
}
