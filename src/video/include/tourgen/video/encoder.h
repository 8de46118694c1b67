#pragma once
// H.264 video in an MP4 file through the FFmpeg libraries: RGB frames in, yuv420p out.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace tourgen {

class VideoEncoder {
 public:
  VideoEncoder();
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;
  /// Starts `path` for width x height RGB frames at `fps` frames per second
  /// [Limit: 0 < fps <= 1000]. The stream's rate and time base are the exact fraction of
  /// videoFrameRate(fps) (12.5 -> 25/2, 29.97 -> 30000/1001), so frame k starts at
  /// k / fps seconds (to 1e-5 relative) however long the video. Odd sizes are padded by one
  /// pixel (yuv420p needs even ones). crf: x264 quality (lower = better, 18..28 sensible).
  /// False with `why` (naming what failed) on failure.
  bool open(const std::string& path, int width, int height, double fps, std::string& why, int crf = 20);
  /// As open, but FFmpeg opens (and, for faststart, reopens) `url` while messages name
  /// `path`: for a file the caller created safely, e.g. safe_write.h's AtomicFile, whose
  /// procPath() reaches that very file whatever happens to its name. The file at `url` is
  /// truncated and written, never removed here. Same bytes as open.
  bool openAt(const std::string& url, const std::string& path, int width, int height, double fps, std::string& why,
              int crf = 20);
  /// One frame: rows top first, 3 bytes per pixel, `stride` bytes apart.
  bool addFrame(const uint8_t* rgb, std::size_t stride, std::string& why);
  /// Flushes the encoder and closes the file. False with `why` on failure (for example
  /// a full disk).
  bool finish(std::string& why);
  int framesWritten() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A frame rate as the fraction a video stream stores. NTSC rates (within 1e-5 relative
/// of k * 1000/1001: 23.976, 29.97, 59.94) are k000/1001; any other rate is the nearest
/// fraction with numerator and denominator at most 1,000,000 (12.5 -> 25/2, 25 -> 25/1).
/// False for rates outside (0, 1000].
bool videoFrameRate(double fps, int& num, int& den);

/// What an MP4 holds, read back with libavformat/libavcodec (tests, `tourgen encode`).
struct VideoInfo {
  std::string codec;         ///< "h264"
  std::string pixel_format;  ///< "yuv420p"
  int width = 0, height = 0;
  double fps = 0;             ///< rate_num / rate_den
  int rate_num = 0, rate_den = 1;  ///< the stream's frame rate as written (25/2, 30000/1001)
  long frames = 0;           ///< decoded frame count
  double duration_s = 0;
};
std::optional<VideoInfo> probeVideo(const std::string& path, std::string& why);

/// FFmpeg's own log limited to warnings and errors (the command line calls it once).
void quietVideoLibraries();

}  // namespace tourgen
