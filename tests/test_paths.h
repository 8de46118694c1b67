#pragma once
// Where the tests find their data: tests/data in the checkout, and the read-only
// third-party corpus ../shared/models-external beside it (absent in a plain clone).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace tourgen::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(TOURGEN_SOURCE_DIR) + "/" + relative;
}

/// The bytes of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The rows of a CSV text of numbers after its header line (guide.csv, camera.csv, frames.csv).
inline std::vector<std::vector<double>> csvNumbers(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

inline std::string sharedModelsDir() { return std::string(TOURGEN_SHARED_DIR) + "/models-external"; }

inline bool haveSharedModels() { return std::filesystem::is_directory(sharedModelsDir()); }

/// A scratch folder for generated files: always a new one, made by the test (never a folder
/// that was there already), and removed with everything in it when the object goes.
struct ScratchDir {
  explicit ScratchDir(const std::string& name) {
    const std::filesystem::path base = std::filesystem::temp_directory_path();
    for (int n = 0;; ++n) {
      dir = base / ("tourgen_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(n));
      if (std::filesystem::create_directory(dir)) break;
    }
  }
  ~ScratchDir() { std::filesystem::remove_all(dir); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  /// Writes `text` to the file `name` in the folder; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::filesystem::path dir;
};

}  // namespace tourgen::test

/// Skips the current test with a clear message when ../shared/models-external is absent.
#define TOURGEN_REQUIRE_SHARED()                                                          \
  do {                                                                                    \
    if (!::tourgen::test::haveSharedModels())                                             \
      GTEST_SKIP() << "needs " << ::tourgen::test::sharedModelsDir()                      \
                   << " (the third-party model corpus beside the checkout); not present"; \
  } while (0)
