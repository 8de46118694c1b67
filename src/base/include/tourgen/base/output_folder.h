#pragma once
// A run writes into a staging folder beside its target and renames it into place at
// the end (DESIGN.md "Output contract"), so a failed run never leaves a half-written
// folder that looks finished.
#include <string>

#include "tourgen/base/diagnostics.h"

namespace tourgen {

class OutputFolder {
 public:
  /// Creates the staging folder "<parent>/.<name>.partial-<pid>". False (one error in
  /// `diag`) when it cannot be made.
  bool begin(const std::string& target, Diagnostics& diag);
  /// Where to write: the staging folder.
  const std::string& path() const { return staging_; }
  std::string file(const std::string& name) const { return staging_ + "/" + name; }
  /// Replaces `target` (if any) with the staging folder. False (one error) on failure.
  bool commit(Diagnostics& diag);
  /// Removes the staging folder unless committed.
  ~OutputFolder();

 private:
  std::string target_, staging_;
  bool committed_ = false;
};

}  // namespace tourgen
