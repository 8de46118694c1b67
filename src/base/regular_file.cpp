// Opening a regular file without waiting (see regular_file.h).
#include "tourgen/base/regular_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace tourgen {

const char* notRegularKind(mode_t mode) {
  if (S_ISREG(mode)) return nullptr;
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

std::string whyNotOpened(const RegularFile& file) {
  return file.kind ? std::string("it is ") + file.kind + ", not a regular file" : std::strerror(file.open_errno);
}

RegularFile openRegularFile(const std::string& path, int extra_flags) {
  RegularFile f;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | extra_flags);
  if (fd < 0) {
    f.open_errno = errno;
    return f;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    f.open_errno = errno;
    ::close(fd);
    return f;
  }
  f.kind = notRegularKind(st.st_mode);
  if (f.kind) {
    ::close(fd);
    return f;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  f.fd = fd;
  f.size_bytes = static_cast<long long>(st.st_size);
  return f;
}

}  // namespace tourgen
