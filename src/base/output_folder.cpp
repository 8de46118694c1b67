#include "tourgen/base/output_folder.h"

#include <unistd.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace tourgen {

bool OutputFolder::begin(const std::string& target, Diagnostics& diag) {
  std::error_code ec;
  fs::path t = fs::path(target).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  target_ = t.string();
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) {
    diag.error(target_, 0, "cannot create the output's parent folder " + parent.string() + " (" + ec.message() + ")");
    return false;
  }
  staging_ = (parent / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()))).string();
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) {
    diag.error(target_, 0, "cannot write the output folder (" + ec.message() + "); choose another with --out");
    staging_.clear();
    return false;
  }
  return true;
}

bool OutputFolder::commit(Diagnostics& diag) {
  std::error_code ec;
  const std::string old = staging_ + ".old";
  if (fs::exists(target_, ec)) {
    fs::rename(target_, old, ec);
    if (ec) {
      diag.error(target_, 0, "cannot replace the existing output folder (" + ec.message() + ")");
      return false;
    }
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    diag.error(target_, 0, "cannot move the finished output into place (" + ec.message() + ")");
    std::error_code ignore;
    fs::rename(old, target_, ignore);  // put the previous result back
    return false;
  }
  fs::remove_all(old, ec);
  committed_ = true;
  return true;
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

}  // namespace tourgen
