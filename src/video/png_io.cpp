#include "tourgen/video/png_io.h"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <utility>

#include "tourgen/base/regular_file.h"

namespace tourgen {
namespace {

// What libpng's callbacks report back. The functions that call setjmp below hold only
// trivially destructible locals, so libpng's longjmp never skips a destructor.
struct PngContext {
  std::FILE* file = nullptr;
  int io_errno = 0;        ///< errno of a failed fread/fwrite, 0 if none
  char message[256] = {};  ///< libpng's (or our) error text
};

[[noreturn]] void onError(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", message);
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

void onWrite(png_structp png, png_bytep data, png_size_t size_bytes) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  if (std::fwrite(data, 1, size_bytes, ctx->file) != size_bytes) {
    ctx->io_errno = errno ? errno : EIO;
    png_error(png, std::strerror(ctx->io_errno));
  }
}

void onFlush(png_structp png) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  if (std::fflush(ctx->file) != 0) {
    ctx->io_errno = errno ? errno : EIO;
    png_error(png, std::strerror(ctx->io_errno));
  }
}

void onRead(png_structp png, png_bytep data, png_size_t size_bytes) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  if (std::fread(data, 1, size_bytes, ctx->file) != size_bytes) {
    if (std::feof(ctx->file)) png_error(png, "unexpected end of file (truncated PNG)");
    ctx->io_errno = errno ? errno : EIO;
    png_error(png, std::strerror(ctx->io_errno));
  }
}

// The two pixel layouts tourgen writes: 8-bit RGB frames and 16-bit grey ID images.
enum class Layout { Rgb8, Grey16 };

// The libpng part of writePng; false with ctx.message set on failure. `pixels` rows are
// `stride` bytes apart; Grey16 values are native-endian (PNG stores them big-endian).
bool writeImage(png_structp png, png_infop info, const uint8_t* pixels, int width, int height,
                std::size_t stride, int compression, Layout layout) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, nullptr, onWrite, onFlush);
  png_set_compression_level(png, compression);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               layout == Layout::Rgb8 ? 8 : 16, layout == Layout::Rgb8 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const uint16_t probe = 1;
  if (layout == Layout::Grey16 && *reinterpret_cast<const uint8_t*>(&probe) == 1) png_set_swap(png);
  for (int y = 0; y < height; ++y) png_write_row(png, pixels + static_cast<std::size_t>(y) * stride);
  png_write_end(png, nullptr);
  return true;
}

// The libpng part of readPng after the signature; false with ctx.message set on failure.
// Rgb8: any PNG converted to 8-bit RGB. Grey16: only a 16-bit grey PNG, values as stored
// (native-endian in `rgb`'s bytes), never converted.
bool readImage(png_structp png, png_infop info, std::vector<uint8_t>& rgb, int& width, int& height,
               PngContext& ctx, Layout layout, unsigned long long max_pixels) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, nullptr, onRead);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  if (layout == Layout::Rgb8) {
    png_set_expand(png);
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    png_set_gray_to_rgb(png);
  } else {
    if (png_get_color_type(png, info) != PNG_COLOR_TYPE_GRAY || png_get_bit_depth(png, info) != 16) {
      std::snprintf(ctx.message, sizeof ctx.message, "not a 16-bit grey PNG (an ID image)");
      return false;
    }
    const uint16_t probe = 1;
    if (*reinterpret_cast<const uint8_t*>(&probe) == 1) png_set_swap(png);
  }
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int channels = layout == Layout::Rgb8 ? 3 : 1, depth = layout == Layout::Rgb8 ? 8 : 16;
  const std::size_t row_bytes = static_cast<std::size_t>(w) * channels * depth / 8;
  if (png_get_channels(png, info) != channels || png_get_bit_depth(png, info) != depth ||
      png_get_rowbytes(png, info) != row_bytes) {
    std::snprintf(ctx.message, sizeof ctx.message, "unsupported pixel layout");
    return false;
  }
  if (static_cast<unsigned long long>(w) * h > max_pixels) {
    std::snprintf(ctx.message, sizeof ctx.message, "image too large (%ux%u)", w, h);
    return false;
  }
  try {
    rgb.assign(row_bytes * h, 0);
  } catch (const std::bad_alloc&) {
    std::snprintf(ctx.message, sizeof ctx.message, "out of memory for %ux%u pixels", w, h);
    return false;
  }
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 y = 0; y < h; ++y) png_read_row(png, rgb.data() + y * row_bytes, nullptr);
  png_read_end(png, nullptr);
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return true;
}

void removeIfRegular(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) std::filesystem::remove(path, ec);
}

/// Whether the image can be written; else `why` names what is wrong.
bool validImage(const std::string& path, const uint8_t* pixels, int width, int height, std::size_t stride, int compression,
                Layout layout, std::string& why) {
  const std::size_t pixel_bytes = layout == Layout::Rgb8 ? 3 : 2;
  if (!pixels || width <= 0 || height <= 0 || stride < static_cast<std::size_t>(width) * pixel_bytes ||
      compression < 0 || compression > 9) {
    why = "cannot write " + path + ": invalid image (" + std::to_string(width) + "x" +
          std::to_string(height) + ", stride " + std::to_string(stride) + " bytes, compression " +
          std::to_string(compression) + ")";
    return false;
  }
  return true;
}

/// The PNG into `file` (left open, not flushed); false with ctx.message set.
bool writeToFile(PngContext& ctx, const uint8_t* pixels, int width, int height, std::size_t stride, int compression,
                 Layout layout) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  const bool ok = png && info && writeImage(png, info, pixels, width, height, stride, compression, layout);
  if (!png || !info) std::snprintf(ctx.message, sizeof ctx.message, "out of memory");
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  return ok;
}

bool writeStream(std::FILE* file, const std::string& name, const uint8_t* pixels, int width, int height, std::size_t stride,
                 int compression, Layout layout, std::string& why) {
  if (!validImage(name, pixels, width, height, stride, compression, layout, why)) return false;
  if (!file) {
    why = "cannot write " + name + ": no file";
    return false;
  }
  PngContext ctx;
  ctx.file = file;
  if (!writeToFile(ctx, pixels, width, height, stride, compression, layout)) {
    why = "cannot write " + name + ": " + ctx.message;
    return false;
  }
  return true;
}

bool writeFile(const std::string& path, const uint8_t* pixels, int width, int height, std::size_t stride, int compression,
               Layout layout, std::string& why) {
  if (!validImage(path, pixels, width, height, stride, compression, layout, why)) return false;
  PngContext ctx;
  // Never through a symbolic link planted at the name.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
  ctx.file = fd < 0 ? nullptr : ::fdopen(fd, "wb");
  if (!ctx.file) {
    why = "cannot write " + path + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return false;
  }
  bool ok = writeToFile(ctx, pixels, width, height, stride, compression, layout);
  if (std::fclose(ctx.file) != 0 && ok) {
    ok = false;
    std::snprintf(ctx.message, sizeof ctx.message, "%s", std::strerror(errno));
  }
  if (!ok) {
    why = "cannot write " + path + ": " + ctx.message;
    removeIfRegular(path);
  }
  return ok;
}

/// `path` opened for reading without waiting (a FIFO named like a frame would block open()
/// until a writer came), only when it is a regular file; -1 with `why` otherwise.
int openPng(const std::string& path, std::string& why) {
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0)
    why = "cannot read " + path + ": " +
          (file.kind ? "not a regular file (a FIFO, a device or a folder)" : std::string(std::strerror(file.open_errno)));
  return file.fd;
}

bool readFile(const std::string& path, std::vector<uint8_t>& rgb, int& width, int& height, Layout layout,
              unsigned long long max_pixels, std::string& why) {
  PngContext ctx;
  // Opened without waiting (a FIFO named like a frame would block open() until a writer
  // came), then read only when it is a regular file.
  const int fd = openPng(path, why);
  if (fd < 0) return false;
  ctx.file = ::fdopen(fd, "rb");
  if (!ctx.file) {
    why = "cannot read " + path + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  png_byte signature[8] = {};
  const std::size_t got_bytes = std::fread(signature, 1, sizeof signature, ctx.file);
  if (got_bytes != sizeof signature || png_sig_cmp(signature, 0, sizeof signature) != 0) {
    std::fclose(ctx.file);
    why = "cannot read " + path + ": not a PNG file";
    return false;
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  std::vector<uint8_t> pixels;
  int w = 0, h = 0;
  const bool ok = png && info && readImage(png, info, pixels, w, h, ctx, layout, max_pixels);
  if (!png || !info) std::snprintf(ctx.message, sizeof ctx.message, "out of memory");
  png_destroy_read_struct(png ? &png : nullptr, info ? &info : nullptr, nullptr);
  std::fclose(ctx.file);
  if (!ok) {
    why = "cannot read " + path + ": " + ctx.message;
    return false;
  }
  rgb = std::move(pixels);
  width = w;
  height = h;
  return true;
}

}  // namespace

bool writePng(const std::string& path, const uint8_t* rgb, int width, int height, std::size_t stride,
              std::string& why, int compression) {
  return writeFile(path, rgb, width, height, stride, compression, Layout::Rgb8, why);
}

bool writePng(std::FILE* file, const std::string& name, const uint8_t* rgb, int width, int height, std::size_t stride,
              std::string& why, int compression) {
  return writeStream(file, name, rgb, width, height, stride, compression, Layout::Rgb8, why);
}

bool writePngGrey16(std::FILE* file, const std::string& name, const uint16_t* values, int width, int height,
                    std::string& why) {
  return writeStream(file, name, reinterpret_cast<const uint8_t*>(values), width, height, 2 * static_cast<std::size_t>(width),
                     6, Layout::Grey16, why);
}

bool writePngGrey16(const std::string& path, const uint16_t* values, int width, int height, std::string& why) {
  return writeFile(path, reinterpret_cast<const uint8_t*>(values), width, height, 2 * static_cast<std::size_t>(width), 6,
                   Layout::Grey16, why);
}

bool readPng(const std::string& path, std::vector<uint8_t>& rgb, int& width, int& height, std::string& why,
             unsigned long long max_pixels) {
  return readFile(path, rgb, width, height, Layout::Rgb8, std::min(max_pixels, 1ull << 28), why);
}

bool readPngSize(const std::string& path, int& width, int& height, std::string& why) {
  const int fd = openPng(path, why);  // as readFile: no wait on a FIFO
  if (fd < 0) return false;
  // The signature (8 bytes), then the IHDR chunk: length 13, "IHDR", width, height (big-endian).
  unsigned char head[24] = {};
  std::size_t got = 0;
  while (got < sizeof head) {
    const ssize_t n = ::pread(fd, head + got, sizeof head - got, static_cast<off_t>(got));
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != sizeof head || png_sig_cmp(head, 0, 8) != 0 || std::memcmp(head + 8, "\0\0\0\15IHDR", 8) != 0) {
    why = "cannot read " + path + ": not a PNG file";
    return false;
  }
  const auto be32 = [&](int at) {
    return (std::uint32_t(head[at]) << 24) | (std::uint32_t(head[at + 1]) << 16) | (std::uint32_t(head[at + 2]) << 8) |
           std::uint32_t(head[at + 3]);
  };
  const std::uint32_t w = be32(16), h = be32(20);
  if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) {  // PNG's own limit (2^31 - 1)
    why = "cannot read " + path + ": not a PNG file (its header gives a size of " + std::to_string(w) + " x " +
          std::to_string(h) + ")";
    return false;
  }
  width = static_cast<int>(w), height = static_cast<int>(h);
  return true;
}

bool readPngGrey16(const std::string& path, std::vector<uint16_t>& values, int& width, int& height, std::string& why,
                   unsigned long long max_pixels) {
  std::vector<uint8_t> bytes;
  if (!readFile(path, bytes, width, height, Layout::Grey16, std::min(max_pixels, 1ull << 28), why)) return false;
  values.resize(bytes.size() / 2);
  std::memcpy(values.data(), bytes.data(), 2 * values.size());
  return true;
}

}  // namespace tourgen
