#pragma once
// The in-process model harnesses' check (fuzz_load_vrml, fuzz_load_x3d).
#include <cstdlib>
#include <string>

#include "tourgen/scene/load.h"

namespace tourgen::fuzz {

/// Loads the model at `path` in this process; aborts (the fuzzer's finding) unless it gives
/// a Scene or exactly one error.
inline void loadsOrFailsWithOneError(const std::string& path) {
  tourgen::Diagnostics diag;
  tourgen::LoadOptions here;
  here.in_process = true;
  auto scene = tourgen::loadScene(path, here, diag);
  if (!scene && diag.errorCount() != 1) std::abort();  // bad input is exactly one error
}

}  // namespace tourgen::fuzz
