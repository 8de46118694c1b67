// libFuzzer harness for the tour parser: any bytes, saved as a .yaml, must give a Tour or
// exactly one error, never a crash, a hang or a sanitizer report (make fuzz; .ci/run).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_input.h"
#include "tourgen/tour/tour.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tourgen::fuzz::writeInput("yaml", data, size);
  if (path.empty()) return 0;
  tourgen::Diagnostics diag;
  auto tour = tourgen::readTourFile(path, diag);
  if (!tour && diag.errorCount() != 1) std::abort();  // bad input is exactly one error
  if (tour && diag.hasErrors()) std::abort();
  return 0;
}
