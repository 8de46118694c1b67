#pragma once
// PNG files of 8-bit RGB frames and 16-bit grey ID images (libpng). Deterministic: the same pixels give the same
// bytes (fixed compression settings, no time stamp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace tourgen {

/// Writes width x height RGB pixels, rows top first, `stride` bytes apart.
/// compression: zlib level 0..9 (frames use a fast 1). False with `why` on failure
/// (the partial file is removed). Writes in place, never through a symbolic link at `path`.
bool writePng(const std::string& path, const uint8_t* rgb, int width, int height, std::size_t stride,
              std::string& why, int compression = 1);

/// As writePng, into `file` (open for writing, empty; left open and not flushed: its owner
/// closes it and checks the close, e.g. safe_write.h's AtomicFile, so that the PNG goes to a
/// file the caller made safely). `name` is for messages. Same bytes as writePng.
bool writePng(std::FILE* file, const std::string& name, const uint8_t* rgb, int width, int height, std::size_t stride,
              std::string& why, int compression = 1);

/// Reads a PNG as 8-bit RGB (grey, palette, 16-bit and alpha are converted), rows top
/// first, tightly packed. False with `why` on failure. Refuses images of more than
/// max_pixels [Limit: 2^28] before allocating them.
bool readPng(const std::string& path, std::vector<uint8_t>& rgb, int& width, int& height, std::string& why,
             unsigned long long max_pixels = 1ull << 28);

/// A PNG's size from its header (the signature and IHDR: 24 bytes), without decoding or
/// allocating pixels; opened as readPng opens (no wait on a FIFO, regular files only).
/// False with `why` when it is not a PNG.
bool readPngSize(const std::string& path, int& width, int& height, std::string& why);

/// 16-bit grey PNGs (ID images: one value per pixel, see render --ids): written with a
/// fixed zlib level 6, read back only if the file is exactly that layout (a grey 16-bit
/// PNG; anything else is refused, never converted). Rows top first, tightly packed. The
/// reader refuses images of more than max_pixels [Limit: 2^28] before allocating them.
bool writePngGrey16(const std::string& path, const uint16_t* values, int width, int height, std::string& why);
/// As writePngGrey16, into `file` (as the writePng above).
bool writePngGrey16(std::FILE* file, const std::string& name, const uint16_t* values, int width, int height,
                    std::string& why);
bool readPngGrey16(const std::string& path, std::vector<uint16_t>& values, int& width, int& height, std::string& why,
                   unsigned long long max_pixels = 1ull << 28);

}  // namespace tourgen
