#pragma once
// Output folders (DESIGN.md "Output contract"): tourgen writes only into folders it
// made, and replaces only folders it wrote.
//
// * A run writes into a staging folder ".<name>.partial-<pid>" beside its target, private
//   to the user (0700) until it is finished, and swaps it into place at the end
//   (renameat2 RENAME_EXCHANGE: atomic, so a run killed at any moment leaves the previous
//   result whole); a failed run leaves no folder that looks finished.
// * The previous result is then removed by its manifest only: the files its marker lists
//   and render's files are unlinked, its folders removed with rmdir. A file someone added
//   after the last check survives: the old folder is moved to "<target>.kept-<pid>" with
//   a warning naming it and the files.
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
//   into the same target: a private one whole (only this user's tourgen wrote in it), an
//   earlier result a dead run had swapped out by its manifest, as above.
// * Temporaries (safe_write.h's "<name>.part-<pid>-<n>-<hex>") of tourgen's files count as
//   tourgen's: a killed run's are replaced or removed with the folder.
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

/// For tests only: `hook(target)` runs in OutputFolder::commit after the last check of
/// the target and right before the swap (null: none). Not thread-safe.
void setBeforeSwapHookForTests(void (*hook)(const std::string& target));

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
  /// after the swap by its manifest, never a file tourgen did not write: such files are
  /// kept in "<target>.kept-<pid>" and named in a warning in `diag`. False (one error) on
  /// failure; the target is then as it was.
  bool commit(Diagnostics& diag);
  /// Removes the staging folder unless committed (whole while it is private, else by its
  /// manifest).
  ~OutputFolder();

 private:
  std::string target_, staging_;
  std::vector<std::string> inputs_;
  bool committed_ = false;
};

}  // namespace tourgen
