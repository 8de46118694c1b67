#pragma once
// The fuzz harnesses' input file, in a folder of their own: $TOURGEN_FUZZ_DIR when set
// (tools/fuzz/run.sh makes it with mktemp -d and removes it afterwards), else one made new
// by mkdtemp for the process (left in /tmp). Never a path that was there before.
#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace tourgen::fuzz {

inline const std::string& inputFolder() {
  static const std::string dir = [] {
    if (const char* given = std::getenv("TOURGEN_FUZZ_DIR"); given && *given) return std::string(given);
    char name[] = "/tmp/tourgen_fuzz_XXXXXX";
    if (!mkdtemp(name)) std::abort();
    return std::string(name);
  }();
  return dir;
}

/// Writes the fuzzer's bytes to input.EXT in the folder; its path, or "" when it cannot.
inline std::string writeInput(const char* ext, const uint8_t* data, size_t size) {
  const std::string path = inputFolder() + "/input." + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return "";
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace tourgen::fuzz
