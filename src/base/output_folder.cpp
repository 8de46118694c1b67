// Output folders that never swallow a user's files (see output_folder.h).
#include "tourgen/base/output_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "tourgen/base/safe_write.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

std::string& commandLineStorage() {
  static std::string s;
  return s;
}

/// The target as a path with a name of its own: "out/" -> "out"; "." and "/" keep an
/// empty or dot name (refused by the caller).
fs::path normalTarget(const std::string& target) {
  fs::path t = fs::path(target).lexically_normal();
  if (t.filename().empty() && t.has_parent_path() && t.parent_path() != t) t = t.parent_path();
  return t;
}

/// Absolute, with symbolic links of the existing part resolved.
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p, ec).lexically_normal() : a;
}

/// Whether `outer` is `inner` or one of its ancestors (both resolved).
bool holds(const fs::path& outer, const fs::path& inner) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty() && std::next(o) == outer.end()) break;  // a trailing separator
    if (i == inner.end() || *o != *i) return false;
  }
  return true;
}

bool isDigits(const std::string& s, std::size_t from, std::size_t to) {
  if (to <= from || to > s.size()) return false;
  for (std::size_t k = from; k < to; ++k)
    if (s[k] < '0' || s[k] > '9') return false;
  return true;
}

/// Files `render` and `encode` add to a folder in place (not listed in the marker): frames,
/// their ID and edge images and objects.json (render --ids), parts, frames.csv, tour.mp4.
bool isRenderFile(const std::string& rel) {
  // What a killed render left: the unique temporary of one of these (safe_write.h).
  std::string final_name;
  if (isUniqueTempPath(rel, final_name)) return isRenderFile(final_name);
  if (rel == "frames.csv" || rel == "tour.mp4" || rel == "tour.mp4.part" || rel == "frames/objects.json" ||
      rel == "frames/objects.json.part")
    return true;
  const std::string f = "frames/frame_", p = "frames/part_";
  if (rel.compare(0, f.size(), f) == 0) {
    const std::size_t d = f.size();
    if (!isDigits(rel, d, d + 6)) return false;
    const std::string tail = rel.substr(d + 6);
    for (const char* ext : {".png", ".ids.png", ".edges.ids.png"})
      if (tail == ext || tail == std::string(ext) + ".part") return true;
    return false;
  }
  if (rel.compare(0, p.size(), p) == 0) {
    const std::size_t d = p.size();
    if (!isDigits(rel, d, d + 6) || rel.size() < d + 14 || rel[d + 6] != '_' || !isDigits(rel, d + 7, d + 13)) return false;
    const std::string ext = rel.substr(d + 13);
    return ext == ".csv" || ext == ".json" || ext == ".done";
  }
  return false;
}

/// The line a staging folder's marker holds until commit lists its files.
constexpr const char* kStagingLine = "staging: unfinished; every file here was written by tourgen process ";

/// The files listed in a marker ("file: REL" lines); false when there is no marker.
/// `staging` (when given) tells whether it is an unfinished staging folder's marker.
bool readMarker(const fs::path& dir, std::set<std::string>& files, bool* staging = nullptr) {
  std::ifstream in(dir / kMarkerName);
  if (!in) return false;
  std::string line;
  const std::size_t staging_len = std::strlen(kStagingLine);
  if (staging) *staging = false;
  while (std::getline(in, line)) {
    if (line.compare(0, 6, "file: ") == 0) files.insert(line.substr(6));
    if (staging && line.compare(0, staging_len, kStagingLine) == 0) *staging = true;
  }
  return true;
}

/// Writes dir's marker through a unique temporary (a link planted at its name is replaced,
/// never followed). `staging`: the marker of a staging folder before commit.
bool writeMarker(const fs::path& dir, const std::vector<std::string>& files, bool staging = false) {
  std::string text = "tourgen-output 1\n";
  text += std::string("version: ") + TOURGEN_VERSION + "\n";
  text += "command: " + commandLine() + "\n";
  if (staging) text += kStagingLine + std::to_string(::getpid()) + "\n";
  text += "# tourgen replaces this folder only while it holds nothing but the files below\n";
  for (const std::string& f : files) text += "file: " + f + "\n";
  std::string why;
  return writeFileAtomically((dir / kMarkerName).string(), text, why);
}

/// A file tourgen wrote into a marked folder: the marker, a file it lists, a render file,
/// or the unique temporary of one of those (a killed run's).
bool isOwnFile(const std::string& rel, const std::set<std::string>& listed) {
  if (rel == kMarkerName || listed.count(rel) || isRenderFile(rel)) return true;
  std::string final_name;
  return isUniqueTempPath(rel, final_name) && (final_name == kMarkerName || listed.count(final_name));
}

/// Empty, or marked and holding only tourgen's files. `why` says what is wrong.
bool ownedFolder(const fs::path& dir, std::string& why) {
  std::error_code ec;
  std::set<std::string> listed;
  bool marked = readMarker(dir, listed);
  fs::recursive_directory_iterator it(dir, ec), end;
  if (ec) {
    why = "cannot be read (" + ec.message() + ")";
    return false;
  }
  for (; it != end; it.increment(ec)) {
    if (ec) {
      why = "cannot be read (" + ec.message() + ")";
      return false;
    }
    const fs::directory_entry& e = *it;
    const std::string rel = fs::path(e.path()).lexically_relative(dir).generic_string();
    // Shards of one render start side by side into a new folder: another one's marker may
    // appear between reading it and listing the folder.
    if (!marked && rel == kMarkerName && (marked = readMarker(dir, listed))) continue;
    if (!marked) {
      why = "exists and was not written by tourgen (it holds " + quoteUserText(rel) + " and no " + kMarkerName +
            "); tourgen replaces only its own folders: choose a new output folder, or empty this one yourself";
      return false;
    }
    if (e.is_symlink(ec)) {
      why = "holds " + quoteUserText(rel) + ", a symbolic link tourgen did not write; move it out, or choose another output folder";
      return false;
    }
    if (e.is_directory(ec)) {
      // A folder tourgen wrote inside one it wrote (tourgen serve's renders): its own marker
      // says what it holds.
      if (fs::is_regular_file(e.path() / kMarkerName, ec)) {
        std::string inner_why;
        if (!ownedFolder(e.path(), inner_why)) return why = quoteUserText(rel) + " " + inner_why, false;
        it.disable_recursion_pending();
      }
      continue;
    }
    if (isOwnFile(rel, listed)) continue;
    why = "holds " + quoteUserText(rel) + ", which tourgen did not write; move it out, or choose another output folder";
    return false;
  }
  return true;
}

bool pidAlive(long pid) {
  if (pid <= 0 || pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

bool isEmptyFolder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::is_empty(p, ec) && !ec;
}

/// Unlinks what tourgen wrote under `dir` (isOwnFile against dir's marker; a folder with a
/// marker of its own by that marker, the marker last) and adds every folder met to `dirs`.
/// Symbolic links and anything tourgen did not list are left alone.
void unlinkOwnFiles(const fs::path& dir, std::vector<fs::path>& dirs) {
  std::set<std::string> listed;
  readMarker(dir, listed);
  dirs.push_back(dir);
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::directory_entry& e = *it;
    std::error_code e2;
    const fs::file_status st = e.symlink_status(e2);
    if (e2) continue;
    if (fs::is_directory(st)) {
      if (fs::is_regular_file(fs::symlink_status(e.path() / kMarkerName, e2))) {
        unlinkOwnFiles(e.path(), dirs);  // by its own marker
        it.disable_recursion_pending();
      } else {
        dirs.push_back(e.path());
      }
      continue;
    }
    const std::string rel = fs::path(e.path()).lexically_relative(dir).generic_string();
    if (fs::is_regular_file(st) && rel != kMarkerName && isOwnFile(rel, listed)) ::unlink(e.path().c_str());
  }
  const fs::path marker = dir / kMarkerName;
  std::error_code e3;
  if (fs::is_regular_file(fs::symlink_status(marker, e3))) ::unlink(marker.c_str());
}

/// Everything but folders under `dir`, relative to it (what a removal left).
std::vector<std::string> remainingFiles(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (fs::is_directory(it->symlink_status(e2))) continue;
    files.push_back(fs::path(it->path()).lexically_relative(dir).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Removes the output folder `dir` by its manifest: the files its marker lists and the
/// render files (isOwnFile), then its folders with rmdir, which fails on a folder that
/// still holds anything. What tourgen did not write survives; returns it (relative to
/// `dir`), empty when `dir` is gone.
std::vector<std::string> removeByManifest(const fs::path& dir) {
  std::vector<fs::path> dirs;
  unlinkOwnFiles(dir, dirs);
  // Deepest first, so that a folder is empty when its turn comes.
  std::stable_sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) {
    return std::distance(a.begin(), a.end()) > std::distance(b.begin(), b.end());
  });
  for (const fs::path& d : dirs) ::rmdir(d.c_str());
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return {};
  std::vector<std::string> left = remainingFiles(dir);
  if (left.empty()) left.push_back("(an empty folder)");  // appeared while we removed
  return left;
}

/// Whether `dir` is an unfinished staging folder of this user's: made by begin() (its
/// marker says so), owned by this user and never opened to anyone else (mode 0700), so that
/// everything in it was written by tourgen processes of this user.
bool isPrivateStaging(const fs::path& dir) {
  struct stat st{};
  if (::lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != ::geteuid() || (st.st_mode & 077) != 0)
    return false;
  std::set<std::string> listed;
  bool staging = false;
  return readMarker(dir, listed, &staging) && staging;
}

/// Removes a staging folder of a run that is over (failed, or its process gone): a private
/// one (isPrivateStaging) whole, any other (an earlier result swapped out, whose process
/// died before removing it) by its manifest. Returns what stayed, as removeByManifest.
std::vector<std::string> removeStaging(const fs::path& dir) {
  if (isPrivateStaging(dir)) {
    std::error_code ec;
    fs::remove_all(dir, ec);  // never follows a link; nobody else could write in it
    if (!ec) return {};
  }
  return removeByManifest(dir);
}

/// Moves `dir`, which still holds files tourgen did not write, to "<target>.kept-<pid>"
/// (or -2, -3, ... when taken) beside the target, and warns naming it and the files;
/// where a move fails the files stay at dir's name, and the warning says so.
void keepAside(const fs::path& dir, const fs::path& target, const std::vector<std::string>& files, Diagnostics& diag) {
  std::string where = dir.string();
  const std::string base = target.string() + ".kept-" + std::to_string(::getpid());
  for (int k = 1; k <= 100; ++k) {
    const std::string name = k == 1 ? base : base + "-" + std::to_string(k);
    if (::renameat2(AT_FDCWD, dir.c_str(), AT_FDCWD, name.c_str(), RENAME_NOREPLACE) == 0) {
      where = name;
      break;
    }
    if (errno != EEXIST && errno != ENOTEMPTY) break;
  }
  std::string names;
  const std::size_t shown = std::min<std::size_t>(files.size(), 5);
  for (std::size_t k = 0; k < shown; ++k) names += (k ? ", " : "") + quoteUserText(files[k]);
  if (files.size() > shown) names += " and " + std::to_string(files.size() - shown) + " more";
  diag.warning(target.string(), 0,
               "the previous output held " + std::to_string(files.size()) + (files.size() == 1 ? " file" : " files") +
                   " tourgen did not write (" + names + "), added after it was checked; tourgen kept " +
                   (files.size() == 1 ? "it" : "them") + " in " + where + " instead of deleting " +
                   (files.size() == 1 ? "it" : "them"));
}

/// Removes ".<name>.partial-<pid>[.old]" folders beside `target` whose process is gone:
/// empty ones, and marked ones by removeStaging (a killed run's private staging folder
/// whole, an earlier result it had swapped out by its manifest; what stays of that is kept
/// aside with a warning). Anything else of that name is left alone.
void removeStaleStaging(const fs::path& target, Diagnostics& diag) {
  std::error_code ec;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".partial-";
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t stop = name.size();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".old") == 0) stop -= 4;
    if (!isDigits(name, prefix.size(), stop) || stop - prefix.size() > 9) continue;
    if (pidAlive(std::stol(name.substr(prefix.size(), stop - prefix.size())))) continue;
    std::error_code e2;
    if (it->is_symlink(e2) || !it->is_directory(e2)) continue;
    stale.push_back(it->path());
  }
  for (const fs::path& p : stale) {
    if (isEmptyFolder(p)) {
      ::rmdir(p.c_str());
    } else if (hasMarker(p.string())) {
      const std::vector<std::string> left = removeStaging(p);
      if (!left.empty()) keepAside(p, target, left, diag);
    }
  }
}

/// The mode a folder made with mkdir(0777) gets: 0777 less the umask (read from
/// /proc/self/status; umask(2) itself cannot be read without changing it for every thread).
mode_t publicFolderMode() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, 6, "Umask:") == 0) return static_cast<mode_t>(0777 & ~std::stoul(line.substr(6), nullptr, 8));
  return 0755;
}

void (*before_swap_hook)(const std::string& target) = nullptr;

std::vector<std::string> listFiles(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (it->is_directory(e2)) continue;
    const std::string rel = fs::path(it->path()).lexically_relative(dir).generic_string();
    if (rel != kMarkerName) files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

void setCommandLine(int argc, const char* const* argv) {
  std::string& s = commandLineStorage();
  s.clear();
  for (int k = 0; k < argc; ++k) {
    if (k) s += ' ';
    for (const char* c = argv[k]; *c; ++c) s += (*c == '\n' || *c == '\r') ? ' ' : *c;
  }
}

const std::string& commandLine() { return commandLineStorage(); }

bool addToMarker(const std::string& dir, const std::string& rel) {
  std::set<std::string> listed;
  if (!readMarker(dir, listed)) return false;
  if (listed.count(rel)) return true;
  // Appended (one write(2), so concurrent sessions never lose a line), never through a
  // symbolic link planted at the marker's name.
  const fs::path marker = fs::path(dir) / kMarkerName;
  const int fd = ::open(marker.c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return false;
  const std::string line = "file: " + rel + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  return ::close(fd) == 0 && ok;
}

bool hasMarker(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(dir) / kMarkerName, ec);
}

bool checkOutputTarget(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag) {
  const fs::path t = normalTarget(target);
  const std::string name = t.filename().string();
  if (target.empty() || name.empty() || name == "." || name == "..") {
    diag.error(target, 0, "names no folder of its own (\".\", \"..\" and \"/\" are refused): give the output a folder of its own, "
                          "such as output/NAME");
    return false;
  }
  const fs::path abs = resolved(t);
  std::error_code ec;
  const fs::path cwd = resolved(fs::current_path(ec));
  if (!ec && holds(abs, cwd)) {
    diag.error(target, 0, "holds the current folder, which tourgen would replace: choose an output folder of its own");
    return false;
  }
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    if (holds(abs, resolved(in))) {
      diag.error(target, 0, "holds " + quoteUserText(in) + ", an input of this run, which replacing the folder would delete: "
                            "choose another output folder");
      return false;
    }
  }
  const fs::file_status st = fs::symlink_status(t, ec);
  if (ec || !fs::exists(st)) return true;
  if (fs::is_symlink(st)) {
    diag.error(target, 0, "is a symbolic link; tourgen does not replace it: name the folder itself, or another one");
    return false;
  }
  if (!fs::is_directory(st)) {
    diag.error(target, 0, "is a file, not a folder; tourgen does not replace it: choose another output folder");
    return false;
  }
  std::string why;
  if (!ownedFolder(t, why)) {
    diag.error(target, 0, why);
    return false;
  }
  return true;
}

bool openOutputInPlace(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag) {
  if (!checkOutputTarget(target, inputs, diag)) return false;
  std::error_code ec;
  fs::create_directories(normalTarget(target), ec);
  if (ec) {
    diag.error(target, 0, "cannot create the output folder (" + ec.message() + "); choose another output folder");
    return false;
  }
  if (!hasMarker(target) && !writeMarker(normalTarget(target), {})) {  // through a unique temporary
    diag.error(target, 0, "cannot write into the output folder; is the disk full or the folder read-only?");
    return false;
  }
  return true;
}

bool OutputFolder::begin(const std::string& target, const std::vector<std::string>& inputs, Diagnostics& diag) {
  if (!checkOutputTarget(target, inputs, diag)) return false;
  const fs::path t = normalTarget(target);
  target_ = t.string();
  inputs_ = inputs;
  std::error_code ec;
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) {
    diag.error(target, 0, "cannot create the output's parent folder " + parent.string() + " (" + ec.message() + ")");
    return false;
  }
  removeStaleStaging(t, diag);
  const fs::path staging = parent / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()));
  // A folder of this name left by an earlier process with our PID is removed only when it
  // is empty or tourgen's, and then only what tourgen wrote there; anything else stays and
  // the name is refused.
  if (isEmptyFolder(staging)) {
    ::rmdir(staging.c_str());
  } else if (hasMarker(staging.string())) {
    const std::vector<std::string> left = removeStaging(staging);
    if (!left.empty()) keepAside(staging, t, left, diag);
  }
  // Private (0700) until commit: nobody else can put a file into it, so everything in it
  // is this run's.
  if (::mkdir(staging.c_str(), 0700) != 0) {
    diag.error(target, 0, "cannot create the staging folder " + staging.string() + " (" +
                              (errno == EEXIST ? std::string("something not tourgen's is there") : std::strerror(errno)) +
                              "); choose another output folder");
    return false;
  }
  if (!writeMarker(staging, {}, true)) {
    ::rmdir(staging.c_str());  // made just now and empty (a failed marker write leaves no temporary)
    diag.error(target, 0, "cannot write into the staging folder " + staging.string() + "; is the disk full?");
    return false;
  }
  staging_ = staging.string();
  return true;
}

bool OutputFolder::commit(Diagnostics& diag) {
  if (staging_.empty()) return false;
  if (!writeMarker(staging_, listFiles(staging_))) {
    diag.error(target_, 0, "cannot write the output folder's marker; is the disk full?");
    return false;
  }
  // The target may have changed since begin: check it again just before the swap.
  if (!checkOutputTarget(target_, inputs_, diag)) return false;
  // The finished folder gets the mode any folder of this user's gets.
  ::chmod(staging_.c_str(), publicFolderMode());
  if (before_swap_hook) before_swap_hook(target_);
  std::error_code ec;
  const bool existed = fs::exists(fs::symlink_status(target_, ec));
  if (!existed) {
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0 &&
        (errno != EINVAL || ::rename(staging_.c_str(), target_.c_str()) != 0)) {
      diag.error(target_, 0, std::string("cannot move the finished output into place (") + std::strerror(errno) + ")");
      return false;
    }
    committed_ = true;
    return true;
  }
  // Swap: the staging name then holds the previous result, removed after by its manifest.
  std::string old = staging_;
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS) {
      diag.error(target_, 0, std::string("cannot replace the existing output folder (") + std::strerror(errno) + ")");
      return false;
    }
    // No atomic exchange on this file system: move the old one aside, then ours in.
    old = staging_ + ".old";
    fs::rename(target_, old, ec);
    if (ec) {
      diag.error(target_, 0, "cannot replace the existing output folder (" + ec.message() + ")");
      return false;
    }
    fs::rename(staging_, target_, ec);
    if (ec) {
      diag.error(target_, 0, "cannot move the finished output into place (" + ec.message() + ")");
      std::error_code ignore;
      fs::rename(old, target_, ignore);
      return false;
    }
  }
  committed_ = true;
  staging_.clear();
  // The previous result was checked to be tourgen's, but a file may have been added to it
  // since: only what tourgen wrote is removed, the rest is kept aside with a warning.
  const std::vector<std::string> left = removeByManifest(old);
  if (!left.empty()) keepAside(old, target_, left, diag);
  return true;
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !staging_.empty()) {
    Diagnostics ignore;  // a failed run's folder: nothing of anyone else's can be in it
    const std::vector<std::string> left = removeStaging(staging_);
    if (!left.empty()) keepAside(staging_, target_, left, ignore);
  }
}

void setBeforeSwapHookForTests(void (*hook)(const std::string& target)) { before_swap_hook = hook; }

}  // namespace tourgen
