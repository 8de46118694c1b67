#pragma once
// Output folders (DESIGN.md "Output contract"): tourgen writes only into folders it
// made, and replaces only folders it wrote.
//
// * A run writes into a staging folder ".<name>.partial-<pid>" beside its target and
//   swaps it into place at the end (renameat2 RENAME_EXCHANGE: atomic, so a run killed
//   at any moment leaves the previous result whole); a failed run leaves no folder that
//   looks finished.
// * Every folder tourgen writes holds a marker file, kMarkerName, with the tourgen
//   version, the command line and the files written. An existing target is replaced
//   only when it is empty, or holds the marker and nothing but the files tourgen wrote
//   there (those listed in the marker, and the frames and parts `render` and `encode`
//   add in place); anything else is refused with one message naming the folder or the
//   file, and nothing is touched.
// * Refused outright: a target that is a file or a symbolic link, names no folder of its
//   own (".", "..", "/"), holds the current folder, or holds one of the run's inputs
//   (the tour, the model).
// * A folder inside one with its own marker (tourgen serve's renders) is checked by its
//   own marker.
// * Staging folders of processes that are no longer running are removed by the next run
//   into the same target.
// Not thread-safe across objects writing the same target; one process, one target.
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"

namespace tourgen {

/// The marker file in every folder tourgen writes.
inline constexpr const char* kMarkerName = ".tourgen-output";

/// The command line recorded in markers (main sets it once; empty until then).
void setCommandLine(int argc, const char* const* argv);
const std::string& commandLine();

/// Whether tourgen may write into or replace `target`: it is absent, an empty folder, or
/// a folder with the marker that holds only tourgen's files; and it is none of the
/// refused kinds above. `inputs` are files the run reads (the target must not hold
/// them). False with one error in `diag` (file = the target as given).
bool checkOutputTarget(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag);

/// For commands that add files to a folder in place (render's frames, encode's video):
/// checks `target` as above, creates it when absent and writes the marker when missing.
/// False with one error.
bool openOutputInPlace(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag);

/// Lists `rel` (a path relative to `dir`) in dir's marker as a file tourgen wrote there
/// (tourgen serve's saved tours). False when `dir` has no marker or it cannot be written.
bool addToMarker(const std::string& dir, const std::string& rel);

/// Whether `dir` holds the marker (a folder tourgen wrote).
bool hasMarker(const std::string& dir);

class OutputFolder {
 public:
  /// Checks `target` (checkOutputTarget), removes stale staging folders of dead runs
  /// into it, and creates the staging folder with the marker. False (one error in
  /// `diag`) when the target is refused or the staging folder cannot be made.
  bool begin(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag);
  /// Where to write: the staging folder.
  const std::string& path() const { return staging_; }
  std::string file(const std::string& name) const { return staging_ + "/" + name; }
  /// Lists the staged files in the marker, checks the target again, and swaps the
  /// staging folder into place atomically; the previous result (if any) is removed
  /// after the swap. False (one error) on failure; the target is then as it was.
  bool commit(Diagnostics& diag);
  /// Removes the staging folder unless committed.
  ~OutputFolder();

 private:
  std::string target_, staging_;
  std::vector<std::string> inputs_;
  bool committed_ = false;
};

}  // namespace tourgen
