#pragma once
// Where the tests find their data: tests/data in the checkout, and the read-only
// third-party corpus ../shared/models-external beside it (absent in a plain clone).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace tourgen::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(TOURGEN_SOURCE_DIR) + "/" + relative;
}

inline std::string sharedModelsDir() { return std::string(TOURGEN_SHARED_DIR) + "/models-external"; }

inline bool haveSharedModels() { return std::filesystem::is_directory(sharedModelsDir()); }

}  // namespace tourgen::test

/// Skips the current test with a clear message when ../shared/models-external is absent.
#define TOURGEN_REQUIRE_SHARED()                                                          \
  do {                                                                                    \
    if (!::tourgen::test::haveSharedModels())                                             \
      GTEST_SKIP() << "needs " << ::tourgen::test::sharedModelsDir()                      \
                   << " (the third-party model corpus beside the checkout); not present"; \
  } while (0)
