// JPEG frames through libjpeg-turbo (jpeg_io.h).
#include "tourgen/video/jpeg_io.h"

#include <turbojpeg.h>

namespace tourgen {

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {}

JpegEncoder::~JpegEncoder() {
  if (handle_) tjDestroy(static_cast<tjhandle>(handle_));
}

bool JpegEncoder::encode(const uint8_t* rgb, int width, int height, int quality, std::vector<uint8_t>& out, std::string& why) {
  if (!handle_) return why = "TurboJPEG could not start", false;
  if (width < 1 || height < 1 || width > 8192 || height > 8192 || quality < 1 || quality > 100)
    return why = "frame size or quality out of range", false;
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  if (tjCompress2(static_cast<tjhandle>(handle_), rgb, width, 0, height, TJPF_RGB, &buf, &size, TJSAMP_420, quality,
                  TJFLAG_FASTDCT) != 0) {
    why = tjGetErrorStr2(static_cast<tjhandle>(handle_));
    if (buf) tjFree(buf);
    return false;
  }
  out.assign(buf, buf + size);
  tjFree(buf);
  return true;
}

bool decodeJpeg(const uint8_t* data, std::size_t size, std::vector<uint8_t>& rgb, int& width, int& height, std::string& why) {
  tjhandle h = tjInitDecompress();
  if (!h) return why = "TurboJPEG could not start", false;
  int subsamp = 0, colorspace = 0;
  bool ok = tjDecompressHeader3(h, data, static_cast<unsigned long>(size), &width, &height, &subsamp, &colorspace) == 0 &&
            width > 0 && height > 0 && width <= 8192 && height <= 8192;
  if (ok) {
    rgb.resize(static_cast<std::size_t>(width) * height * 3);
    ok = tjDecompress2(h, data, static_cast<unsigned long>(size), rgb.data(), width, 0, height, TJPF_RGB, 0) == 0;
  }
  if (!ok) why = tjGetErrorStr2(h);
  tjDestroy(h);
  return ok;
}

}  // namespace tourgen
