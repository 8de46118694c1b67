#pragma once
// Opening a file that must be a regular file without ever waiting: open() of a FIFO that
// has no writer (or of some devices) blocks, so a FIFO put where a model, a texture, a frame
// or a part's report was would hang the reader. One way for every reader of such files.
#include <string>
#include <sys/types.h>

namespace tourgen {

/// What openRegularFile found.
struct RegularFile {
  int fd = -1;                  ///< >= 0 when `path` is a regular file, opened; the caller closes it
  int open_errno = 0;           ///< open()'s errno when it failed (ENOENT: no such file), else 0
  const char* kind = nullptr;   ///< when it is no regular file: "a FIFO", "a folder", "a device", "a socket"
                                ///< or "a special file"; else null
  long long size_bytes = 0;     ///< its size when opened
};

/// Opens `path` read-only with O_NONBLOCK | O_CLOEXEC | O_NOCTTY (and `extra_flags`, e.g.
/// O_NOFOLLOW), keeps it only when fstat says it is a regular file, then clears O_NONBLOCK
/// (a regular file reads alike either way). Never blocks; never leaves a descriptor open
/// unless it returns one.
RegularFile openRegularFile(const std::string& path, int extra_flags = 0);

/// Why a failed openRegularFile did not open: "it is a FIFO, not a regular file" (and so for
/// every kind), else open()'s strerror.
std::string whyNotOpened(const RegularFile& file);

/// "a FIFO", "a folder", "a device", "a socket" or "a special file" for a mode that is not a
/// regular file's; null for a regular file's.
const char* notRegularKind(mode_t mode);

}  // namespace tourgen
