// libFuzzer harness for the tour parser: any bytes, saved as a .yaml, must give a Tour or
// exactly one error, never a crash, a hang or a sanitizer report (make fuzz; .ci/run).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tourgen/tour/tour.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/tourgen_fuzz_tour_" + std::to_string(::getpid()) + ".yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  tourgen::Diagnostics diag;
  auto tour = tourgen::readTourFile(path, diag);
  if (!tour && diag.errorCount() != 1) std::abort();  // bad input is exactly one error
  if (tour && diag.hasErrors()) std::abort();
  return 0;
}
