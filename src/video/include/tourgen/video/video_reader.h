#pragma once
// The frames of a video file (an MP4 from VideoEncoder, or any file FFmpeg demuxes) as packed
// RGB, one at a time, decoded in a child process so that a hostile file cannot take tourgen
// down: the child runs under a memory bound and no core dumps, and the parent kills it when
// it goes silent. Used by `tourgen diff` on MP4 files.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tourgen {

class ChildProcess;  // tourgen/base/child_process.h

/// The video stream a VideoFrameReader decodes.
struct VideoStreamInfo {
  /// The size of every decoded frame [pixels, 1..8192]: the stream's coded picture as the
  /// decoder outputs it. For VideoEncoder's MP4s of an odd size that is the padded even size
  /// (161 x 97 -> 162 x 98, the extra column and row repeat the last ones), the same size
  /// probeVideo reports.
  int width = 0, height = 0;
  /// The stream's frame rate as stored (25/1, 30000/1001); 0/1 and fps 0 when the file
  /// gives none.
  int rate_num = 0, rate_den = 1;
  double fps = 0;     ///< rate_num / rate_den [frames/s]
  std::string codec;  ///< FFmpeg's codec name: "h264"
};

/// Limits for the decoding child process.
struct VideoReaderLimits {
  /// How far the child's address space may grow beyond its size at fork [bytes] (RLIMIT_AS;
  /// free heap inherited from the parent is reused first and not counted). Not applied in
  /// AddressSanitizer builds (ASan reserves terabytes of shadow memory). 0: no bound.
  unsigned long long max_memory_growth_bytes = 2ull << 30;
  /// The child is killed when it sends nothing for this long [s] (while opening, or while
  /// decoding any one frame) [Limit: > 0].
  double max_silence_s = 60;
};

/// Streams the frames of one video, in presentation order. Frame k (k = 0, 1, ...) is the
/// k-th frame the decoder outputs, counted from 0; timestamps are not used (no frame is
/// dropped or repeated to fill gaps). At most one frame is held at a time (the pipe to the
/// child holds up to 1 MiB more). The child is forked without exec and runs FFmpeg:
/// glibc's malloc is fork-safe, but do not fork while another thread holds other locks the
/// decoder needs (stdio, locale).
///
///   VideoFrameReader reader;
///   if (!reader.open("tour.mp4", why)) ...;
///   std::vector<uint8_t> rgb;
///   while (reader.next(rgb, why) == VideoFrameReader::Next::Frame) ...;
class VideoFrameReader {
 public:
  enum class Next { Frame, End, Error };

  VideoFrameReader();
  ~VideoFrameReader();  ///< kills and reaps the child, if any; leaves no zombie
  VideoFrameReader(const VideoFrameReader&) = delete;
  VideoFrameReader& operator=(const VideoFrameReader&) = delete;

  /// Forks the decoding child for `path` and reads the stream's header (the first frame is
  /// decoded before open returns, to learn its size). Closes any video opened before.
  /// False with `why` naming `path` and the cause: a missing or empty file, a file FFmpeg
  /// cannot read ("not a video file FFmpeg can read (Invalid data found when processing
  /// input)"), a still image, no video stream, no decoder, a size outside 1..8192, a first
  /// frame that does not decode, the child crashing ("crashed (signal 11, ...)") or going
  /// silent. Never throws for bad data.
  bool open(const std::string& path, std::string& why, const VideoReaderLimits& limits = {});

  /// Valid after a successful open.
  const VideoStreamInfo& info() const { return info_; }

  /// Frame: `rgb` holds the next frame, width * height * 3 bytes, rows top first, no
  /// padding. End: the last frame was read (the decoder flushed); the child is reaped.
  /// Error: `why` names the path, the frame number and the cause (a decode error, a frame
  /// of a different size or marked corrupt, frames the decoder dropped with an error, the
  /// child crashing or going silent, a file cut short where the stream's index (an MP4's
  /// sample table) lists data past its end); the frames before a cut or a demuxer error
  /// come first. The child is reaped. After End or Error, next returns the same
  /// again (Error: with the same `why`); before a successful open, Error.
  Next next(std::vector<uint8_t>& rgb, std::string& why);

  /// Frames returned by next so far.
  long framesRead() const { return frames_read_; }

  /// For tests: the decoding child's process id, or -1 when there is none (not open, or
  /// reaped after End or Error).
  int childPid() const;

 private:
  /// Kills (SIGKILL) and reaps the child, closes the pipe.
  void stopChild();
  /// Stops the child and words why it stopped sending (`doing`: "while opening",
  /// "on frame 12"); sets state_ to Error.
  std::string childFailure(const std::string& doing, bool timed_out);
  /// Reads exactly `n` bytes within the silence limit; false on EOF, error or timeout
  /// (`timed_out` says which).
  bool readFull(void* data, std::size_t n, bool& timed_out);
  /// Reads a uint32 length and that many bytes into `text`. False on failure: `text` is
  /// then empty (EOF, error, timeout) or the message for a length over the limit.
  bool readText(std::string& text, bool& timed_out);

  std::string path_;
  VideoStreamInfo info_;
  VideoReaderLimits limits_;
  std::unique_ptr<ChildProcess> child_;  // the decoding child and the pipe from it
  long frames_read_ = 0;
  Next state_ = Next::Error;  // Frame while frames may follow
  std::string error_ = "no video is open";
};

}  // namespace tourgen
