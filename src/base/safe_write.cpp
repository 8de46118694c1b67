// Files written through a unique temporary, then renamed (see safe_write.h).
#include "tourgen/base/safe_write.h"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>

namespace tourgen {
namespace {

constexpr const char* kTempTag = ".part-";

std::uint64_t randomBits() {
  std::uint64_t r = 0;
  if (::getrandom(&r, sizeof r, GRND_NONBLOCK) == static_cast<ssize_t>(sizeof r)) return r;
  // No entropy yet (early boot): the clock still differs between calls and processes.
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) * 0x9E3779B97F4A7C15ull;
}

bool allOf(const std::string& s, std::size_t from, std::size_t to, bool hex) {
  if (to <= from) return false;
  for (std::size_t k = from; k < to; ++k) {
    const char c = s[k];
    if (!((c >= '0' && c <= '9') || (hex && c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::string errnoText(int e) { return std::strerror(e); }

}  // namespace

std::string uniqueTempPath(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  char tail[96];
  std::snprintf(tail, sizeof tail, "%s%ld-%lu-%016llx", kTempTag, static_cast<long>(::getpid()), counter.fetch_add(1),
                static_cast<unsigned long long>(randomBits()));
  return path + tail;
}

bool isUniqueTempPath(const std::string& name, std::string& final_name) {
  const std::size_t slash = name.rfind('/');
  const std::size_t base = slash == std::string::npos ? 0 : slash + 1;
  const std::size_t tag = name.rfind(kTempTag);
  if (tag == std::string::npos || tag <= base) return false;
  const std::size_t pid_at = tag + std::strlen(kTempTag);
  const std::size_t dash1 = name.find('-', pid_at);
  if (dash1 == std::string::npos) return false;
  const std::size_t dash2 = name.find('-', dash1 + 1);
  if (dash2 == std::string::npos) return false;
  if (!allOf(name, pid_at, dash1, false) || !allOf(name, dash1 + 1, dash2, false) || name.size() - (dash2 + 1) != 16 ||
      !allOf(name, dash2 + 1, name.size(), true))
    return false;
  final_name = name.substr(0, tag);
  return true;
}

bool AtomicFile::open(const std::string& path, std::string& why) {
  abandon();
  int fd = -1;
  for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {
    temp_ = uniqueTempPath(path);
    fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    why = "cannot write " + path + ": " + errnoText(errno);
    temp_.clear();
    return false;
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int e = errno;
    ::close(fd);
    ::unlink(temp_.c_str());
    temp_.clear();
    why = "cannot write " + path + ": " + errnoText(e);
    return false;
  }
  path_ = path;
  return true;
}

std::string AtomicFile::procPath() const {
  if (!file_ || ::access("/proc/self/fd", X_OK) != 0) return "";
  return "/proc/self/fd/" + std::to_string(::fileno(file_));
}

bool AtomicFile::commit(std::string& why) {
  if (!file_) {
    why = "cannot write " + (path_.empty() ? std::string("a file") : path_) + ": it is not open";
    return false;
  }
  errno = 0;
  const bool flushed = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  int e = errno;
  const bool closed = std::fclose(file_) == 0;
  if (!closed && flushed) e = errno;
  file_ = nullptr;
  if (!flushed || !closed) {
    why = "cannot write " + path_ + ": " + (e ? errnoText(e) : std::string("a write failed"));
    abandon();
    return false;
  }
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    why = "cannot rename " + temp_ + " to " + path_ + ": " + errnoText(errno);
    abandon();
    return false;
  }
  temp_.clear();
  return true;
}

void AtomicFile::abandon() {
  if (file_) std::fclose(file_), file_ = nullptr;
  if (!temp_.empty()) ::unlink(temp_.c_str()), temp_.clear();
}

bool writeFileAtomically(const std::string& path, std::string_view bytes, std::string& why) {
  AtomicFile f;
  if (!f.open(path, why)) return false;
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f.file()) != bytes.size()) {
    why = "cannot write " + path + ": " + errnoText(errno);
    return false;  // f removes its temporary
  }
  return f.commit(why);
}

}  // namespace tourgen
