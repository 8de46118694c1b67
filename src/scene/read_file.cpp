// readFileMaybeGzip(): a model's file read whole, gzip inflated, with the compression-bomb
// and memory-budget checks. See loaders.h.
#include <unistd.h>
#include <zlib.h>

#include <string>

#include "loaders.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/regular_file.h"

namespace tourgen {

bool readFileMaybeGzip(const std::string& path, std::string& bytes, std::string& why) {
  // Opened without waiting, and read only as a regular file: a FIFO or a device put where
  // a model's file was would block the reader until its timeout (/dev/zero: for ever).
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0) {
    why = whyNotOpened(file);
    return false;
  }
  const int fd = file.fd;
  const double packed = static_cast<double>(file.size_bytes);
  gzFile f = gzdopen(fd, "rb");  // reads plain files unchanged; closes fd
  if (!f) {
    why = "cannot read it (zlib)";
    ::close(fd);
    return false;
  }
  const bool compressed = gzdirect(f) == 0;
  bytes.clear();
  char buf[1 << 16];
  for (;;) {
    int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int err = 0;
      why = gzerror(f, &err);
      gzclose(f);
      return false;
    }
    if (n == 0) {
      int err = Z_OK;
      gzerror(f, &err);
      if (compressed && err == Z_BUF_ERROR) {  // the stream ended before its end marker
        why = "the compressed data is cut short (an incomplete copy or download?)";
        gzclose(f);
        return false;
      }
      break;
    }
    bytes.append(buf, static_cast<std::size_t>(n));
    const double unpacked = static_cast<double>(bytes.size());
    if (compressed && unpacked > kMinGzipBombBytes && unpacked > kMaxGzipRatio * packed) {
      why = "it unpacks to more than " + std::to_string(static_cast<int>(kMaxGzipRatio)) + " times its " +
            describeBytes(packed) + " (a real .wrz packs 5 to 20 times): refused as a compression bomb";
      gzclose(f);
      return false;
    }
    std::string budget;
    if (compressed && !fitsMemoryBudget(unpacked * kParseBytesPerTextByte, budget)) {
      why = "unpacked beyond " + describeBytes(unpacked) + ", reading it " + budget;
      gzclose(f);
      return false;
    }
  }
  gzclose(f);
  return true;
}

}  // namespace tourgen
