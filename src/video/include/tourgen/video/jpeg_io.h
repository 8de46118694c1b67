#pragma once
// JPEG encoding of RGB frames (libjpeg-turbo's TurboJPEG API) for tourgen serve's preview
// stream. One encoder per thread (it keeps its TurboJPEG handle and output buffer).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tourgen {

class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;
  /// rgb: width x height x 3 bytes, rows top first [Limit: 1..8192 each]; quality 1..100;
  /// 4:2:0 chroma. `out` gets the JPEG file's bytes. False with `why`.
  bool encode(const uint8_t* rgb, int width, int height, int quality, std::vector<uint8_t>& out, std::string& why);

 private:
  void* handle_ = nullptr;  // tjhandle
};

/// Decodes a JPEG to RGB (for tests): false with `why`.
bool decodeJpeg(const uint8_t* data, std::size_t size, std::vector<uint8_t>& rgb, int& width, int& height, std::string& why);

}  // namespace tourgen
