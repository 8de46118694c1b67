#pragma once
// Files written so that nobody else's file is ever overwritten through them, and a reader
// never sees half of one (issue 30, items 9 and 10).
//
// Every file goes to a temporary name of its own beside the final one,
// "<path>.part-<pid>-<counter>-<random hex>", created with
// O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC (so it is a new regular file this process made,
// never a file or a symbolic link someone planted there), and is then renamed over `path`.
// rename(2) replaces whatever entry `path` is, a symbolic link included, and never follows
// it: a link planted at `path` (ln -s ../victim/thesis.txt out/frames.csv) is replaced by
// our file and its target is left untouched. Two processes, or two threads, writing the
// same path never share a temporary name; the last rename wins, whole.
// On any failure the temporary is removed and `path` is as it was.
#include <cstdio>
#include <string>
#include <string_view>

namespace tourgen {

/// A new temporary name beside `path` ("<path>.part-<pid>-<counter>-<16 hex digits>"),
/// different for every call in this process and (with the pid) from every other process.
std::string uniqueTempPath(const std::string& path);

/// Whether the last component of `name` is a temporary name uniqueTempPath made; then
/// `final_name` gets `name` without the ".part-..." suffix. For recognising what a killed
/// run left (output_folder.cpp).
bool isUniqueTempPath(const std::string& name, std::string& final_name);

/// Writes `bytes` to `path`: a unique temporary beside it, opened
/// O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC, written whole, then renamed over `path` (replacing a
/// file or a symbolic link there, never following one). Precondition: `path`'s folder
/// exists. False with `why` ("cannot write PATH: ...") on any failure; then no temporary is
/// left and `path` is unchanged. Thread-safe.
bool writeFileAtomically(const std::string& path, std::string_view bytes, std::string& why);

/// The streaming form of writeFileAtomically, for writers that produce a file piece by
/// piece (stdio, libpng, FFmpeg): open() creates the unique temporary exactly as above;
/// write through file() (or, for a library that insists on opening by name, through
/// procPath(), which names this very open file); commit() closes it and renames it over
/// the path. Destroyed without a successful commit, it removes its temporary.
class AtomicFile {
 public:
  AtomicFile() = default;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { abandon(); }

  /// Creates the temporary for `path` (mode 0666 less the umask). False with `why`.
  bool open(const std::string& path, std::string& why);
  /// The open temporary as a stdio stream ("wb"); null before open or after commit.
  std::FILE* file() const { return file_; }
  /// "/proc/self/fd/N" for the open temporary: opening it (with O_TRUNC, as ofstream and
  /// FFmpeg do) reaches this file even if someone renames or replaces its name meanwhile.
  /// Empty when /proc is not mounted; then use tempPath().
  std::string procPath() const;
  /// The temporary's own name (for messages, and the fallback above).
  const std::string& tempPath() const { return temp_; }
  const std::string& path() const { return path_; }
  /// Flushes and closes the temporary, checks that every write succeeded, and renames it
  /// over path(). False with `why` (the temporary is then removed).
  bool commit(std::string& why);
  /// Closes and removes the temporary (nothing happens to path()).
  void abandon();

 private:
  std::string path_, temp_;
  std::FILE* file_ = nullptr;
};

}  // namespace tourgen
