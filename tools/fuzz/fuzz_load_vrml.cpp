// libFuzzer harness for the VRML97 front end, in process (so Coin's and our coverage guide
// it): any bytes, saved as a .wrl, must give a Scene or exactly one error, never a crash
// (make fuzz). A crash inside Coin that the pre-checks do not catch stops this target;
// tourgen itself reads models in a child process (fuzz_load_model checks that promise).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_input.h"
#include "fuzz_load.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tourgen::fuzz::writeInput("wrl", data, size);
  if (path.empty()) return 0;
  tourgen::fuzz::loadsOrFailsWithOneError(path);
  return 0;
}
