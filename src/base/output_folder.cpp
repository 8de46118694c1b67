// Output folders that never swallow a user's files (see output_folder.h).
#include "tourgen/base/output_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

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

/// The files listed in a marker ("file: REL" lines); false when there is no marker.
bool readMarker(const fs::path& dir, std::set<std::string>& files) {
  std::ifstream in(dir / kMarkerName);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, 6, "file: ") == 0) files.insert(line.substr(6));
  return true;
}

bool writeMarker(const fs::path& dir, const std::vector<std::string>& files) {
  std::ofstream out(dir / kMarkerName, std::ios::trunc);
  out << "tourgen-output 1\n"
      << "version: " << TOURGEN_VERSION << "\n"
      << "command: " << commandLine() << "\n"
      << "# tourgen replaces this folder only while it holds nothing but the files below\n";
  for (const std::string& f : files) out << "file: " << f << "\n";
  out.flush();
  return static_cast<bool>(out);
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
    if (rel == kMarkerName || listed.count(rel) || isRenderFile(rel)) continue;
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

/// Removes ".<name>.partial-<pid>[.old]" folders beside `target` whose process is gone
/// and that tourgen wrote (marker) or that are empty. A staging folder's marker is written
/// first, when it is created, so a run killed half-way leaves one; its files are not listed
/// yet, so the marker, the name pattern and the dead PID are what make it tourgen's.
void removeStaleStaging(const fs::path& target) {
  std::error_code ec;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".partial-";
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t stop = name.size();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".old") == 0) stop -= 4;
    if (!isDigits(name, prefix.size(), stop) || stop - prefix.size() > 9) continue;
    if (pidAlive(std::stol(name.substr(prefix.size(), stop - prefix.size())))) continue;
    std::error_code e2;
    if (it->is_symlink(e2) || !it->is_directory(e2)) continue;
    if (hasMarker(it->path().string()) || isEmptyFolder(it->path())) fs::remove_all(it->path(), e2);
  }
}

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
  std::ofstream out(fs::path(dir) / kMarkerName, std::ios::app);
  out << "file: " << rel << "\n";
  out.flush();
  return static_cast<bool>(out);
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
  if (!hasMarker(target) && !writeMarker(normalTarget(target), {})) {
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
  removeStaleStaging(t);
  const fs::path staging = parent / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()));
  // A folder of this name left by an earlier process with our PID is removed only when it
  // is tourgen's (marker) or empty; anything else there is left alone and refused.
  if (hasMarker(staging.string()) || isEmptyFolder(staging)) fs::remove_all(staging, ec);
  ec.clear();
  if (!fs::create_directory(staging, ec) || ec) {
    diag.error(target, 0, "cannot create the staging folder " + staging.string() + " (" +
                              (ec ? ec.message() : std::string("something not tourgen's is there")) +
                              "); choose another output folder");
    return false;
  }
  if (!writeMarker(staging, {})) {
    fs::remove_all(staging, ec);  // created just now, by us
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
  // Swap: the staging name then holds the previous result, removed after.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS) {
      diag.error(target_, 0, std::string("cannot replace the existing output folder (") + std::strerror(errno) + ")");
      return false;
    }
    // No atomic exchange on this file system: move the old one aside, then ours in.
    const std::string old = staging_ + ".old";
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
    fs::remove_all(old, ec);
    committed_ = true;
    staging_.clear();
    return true;
  }
  committed_ = true;
  fs::remove_all(staging_, ec);  // the previous result, checked above to be tourgen's own
  return true;
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

}  // namespace tourgen
