// VideoFrameReader: a forked child demuxes and decodes with libavformat/libavcodec, converts
// each frame to packed RGB24 with libswscale and writes it to a pipe; the parent reads the
// pipe under a silence limit. See video_reader.h.
//
// The pipe carries tagged messages, in this order:
//   'H' int32 width, height, rate_num, rate_den; uint32 n; n bytes of codec name  (once)
//   'F' width * height * 3 bytes of RGB                                           (per frame)
//   'E'                                                                           (the end)
//   'X' uint32 n; n bytes of text                                  (an error, at any point)
// The child exits after 'E' or 'X'; anything else (EOF, a signal) is reported from its status.
#include "tourgen/video/video_reader.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

#include "ffmpeg_owners.h"
#include "tourgen/base/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

namespace tourgen {
namespace {

constexpr int kMaxSidePixels = 8192;
constexpr std::uint32_t kMaxTextBytes = 64 * 1024;  // an error message or codec name from the child
constexpr int kPipeBytes = 1 << 20;                 // asked for; the kernel may give less
// The child's exit statuses other than 0 (0: it said everything with 'E' or 'X').
constexpr int kExitWriteFailed = 6, kExitOutOfMemory = 7, kExitThrew = 8;

using ffmpeg::CodecContextFree;
using ffmpeg::FrameFree;
using ffmpeg::InputClose;
using ffmpeg::PacketFree;
using ffmpeg::SwsFree;
std::string avError(int code) { return ffmpeg::errorText(code); }

std::string sizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

// ---- Child ---------------------------------------------------------------------------

/// The last error FFmpeg logged in the child since clearLog() (its log is otherwise
/// silent), and the errors logged in all with the last one.
char g_last_log[512];
char g_any_last_log[512];
long g_errors_logged = 0;

void captureLog(void* avcl, int level, const char* fmt, va_list vl) {
  if (level > AV_LOG_ERROR || !fmt) return;
  char line[sizeof g_last_log];
  std::vsnprintf(line, sizeof line, fmt, vl);
  std::size_t n = std::strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r' || line[n - 1] == ' ')) line[--n] = '\0';
  if (n == 0) return;
  const AVClass* cls = avcl ? *static_cast<const AVClass* const*>(avcl) : nullptr;
  const char* item = cls && cls->item_name ? cls->item_name(avcl) : nullptr;
  // A long line is cut at the buffer (the return value is what tells; an encoding error clears it).
  const int written = item && *item ? std::snprintf(g_last_log, sizeof g_last_log, "%s: %s", item, line)
                                    : std::snprintf(g_last_log, sizeof g_last_log, "%s", line);
  if (written < 0) g_last_log[0] = '\0';
  std::memcpy(g_any_last_log, g_last_log, sizeof g_last_log);
  ++g_errors_logged;
}

void clearLog() { g_last_log[0] = '\0'; }
/// " (FFmpeg: <last error logged>)", or "" when FFmpeg logged none since clearLog().
std::string logSuffix() { return g_last_log[0] ? std::string(" (FFmpeg: ") + g_last_log + ")" : std::string(); }

/// The child's address space at the start and the growth it may have [bytes]; 0: no bound.
unsigned long long g_start_bytes = 0, g_bound_bytes = 0;

/// The peak address space [bytes] (VmPeak in /proc/self/status), 0 if unknown.
unsigned long long peakAddressSpaceBytes() {
  unsigned long long kib = 0;
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmPeak: %llu kB", &kib) == 1) break;
    std::fclose(f);
  }
  return kib * 1024;
}

/// The stream's frame size [pixels], 0 until known.
unsigned long long g_frame_pixels = 0;

/// FFmpeg reports a failed allocation as any error ("no frame!", not always ENOMEM): when
/// the child came near its memory bound, or the bound is small for the frames (under 32
/// bytes a pixel: RGB, the decoder's reference frames and tables), the message says so.
std::string memoryNote() {
  if (g_bound_bytes == 0) return {};
  const unsigned long long peak = peakAddressSpaceBytes();
  const bool near = peak > g_start_bytes && peak - g_start_bytes >= g_bound_bytes / 2;
  if (!near && g_bound_bytes >= 32 * g_frame_pixels) return {};
  char text[200];
  std::snprintf(text, sizeof text,
                "; out of memory? The reader may grow by %.1f MiB (it had grown by %.1f MiB)",
                static_cast<double>(g_bound_bytes) / (1 << 20),
                static_cast<double>(peak > g_start_bytes ? peak - g_start_bytes : 0) / (1 << 20));
  return text;
}

/// Writes all `n` bytes or exits: the parent closed the pipe (SIGPIPE ends the child first)
/// or the pipe broke.
void writeAll(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) _exit(kExitWriteFailed);
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}


/// The child's work: demux, decode, convert, send. Returns when it has sent 'E' or 'X'.
class ChildDecoder {
 public:
  explicit ChildDecoder(int fd) : fd_(fd) {}

  void run(const std::string& path) {
    if (!openInput(path)) return;
    PacketPtr packet(av_packet_alloc());
    frame_.reset(av_frame_alloc());
    if (!packet || !frame_) return sendError("out of memory");
    for (;;) {
      clearLog();
      const int rc = av_read_frame(input_.get(), packet.get());
      if (rc == AVERROR_EOF) break;
      if (rc < 0) {
        const std::string log = logSuffix();
        if (!decode(nullptr)) return;  // the frames before the damage first
        return sendError("the file is damaged or cut short (after " + std::to_string(frames_sent_) +
                         " decoded frames): " + avError(rc) + log);
      }
      const bool ours = packet->stream_index == stream_index_;
      if (ours && packet->pos >= cut_at_byte_) {  // this packet is not all there
        av_packet_unref(packet.get());
        if (!decode(nullptr)) return;
        return sendError(cutShortText());
      }
      if (ours && !(packet->flags & AV_PKT_FLAG_DISCARD)) ++packets_decoded_;  // discarded: no frame out
      const bool ok = !ours || decode(packet.get());
      av_packet_unref(packet.get());
      if (!ok) return;
    }
    if (!decode(nullptr)) return;  // flush: the frames the decoder still holds
    if (cut_at_byte_ != INT64_MAX) return sendError(cutShortText());
    // Frames the decoder dropped with an error (concealment failed). Without an error fewer
    // frames than packets can be right (packed B-frames), so that passes.
    if (frames_sent_ < packets_decoded_ && g_errors_logged > 0)
      return sendError(std::to_string(packets_decoded_ - frames_sent_) + " of the " +
                       std::to_string(packets_decoded_) + " frames in the file do not decode (FFmpeg: " +
                       g_any_last_log + ")");
    if (!header_sent_) {           // no frame at all: the stream's own size, if any
      const AVCodecParameters* par = input_->streams[stream_index_]->codecpar;
      if (!sendHeader(par->width, par->height)) return;
    }
    const char end = 'E';
    writeAll(fd_, &end, 1);
  }

 private:
  using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;

  bool openInput(const std::string& path) {
    AVDictionary* options = nullptr;
    av_dict_set(&options, "protocol_whitelist", "file", 0);  // no network, no nested protocols
    AVFormatContext* raw = nullptr;
    clearLog();
    // "file:" so that a name with a colon ("a:b.mp4") is a file, not a protocol.
    int rc = avformat_open_input(&raw, ("file:" + path).c_str(), nullptr, &options);
    av_dict_free(&options);
    if (rc < 0) {
      if (rc == AVERROR(ENOENT) || rc == AVERROR(EACCES) || rc == AVERROR(EISDIR)) sendError(avError(rc));
      else sendError("not a video file FFmpeg can read (" + avError(rc) + ")" + logSuffix());
      return false;
    }
    input_.reset(raw);
    clearLog();
    rc = avformat_find_stream_info(input_.get(), nullptr);
    if (rc < 0) {
      sendError("not a video file FFmpeg can read (" + avError(rc) + ")" + logSuffix());
      return false;
    }
    const AVCodec* decoder = nullptr;
    const int index = av_find_best_stream(input_.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
    const std::string format = input_->iformat->name;
    if (index == AVERROR_STREAM_NOT_FOUND) {
      sendError("no video stream (FFmpeg reads the file as " + format + ")");
      return false;
    }
    if (index < 0 && index != AVERROR_DECODER_NOT_FOUND) {
      sendError("not a video file FFmpeg can read (" + avError(index) + ")");
      return false;
    }
    if (index < 0) {  // AVERROR_DECODER_NOT_FOUND
      std::string codec = "video";
      for (unsigned i = 0; i < input_->nb_streams; ++i)
        if (input_->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) {
          codec = avcodec_get_name(input_->streams[i]->codecpar->codec_id);
          break;
        }
      sendError("no decoder in this FFmpeg build for its " + codec + " stream");
      return false;
    }
    const AVCodecParameters* par = input_->streams[index]->codecpar;
    const std::string codec = avcodec_get_name(par->codec_id);
    // A still picture is no video: image files (image2, png_pipe, ...) and cover art.
    const bool image_format = format == "image2" ||
                              (format.size() > 5 && format.compare(format.size() - 5, 5, "_pipe") == 0);
    if (image_format || (input_->streams[index]->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
      sendError("a still image (" + codec + "), not a video");
      return false;
    }
    if (par->width > kMaxSidePixels || par->height > kMaxSidePixels || par->width < 0 || par->height < 0) {
      sendError(sizeError(par->width, par->height));
      return false;
    }
    g_frame_pixels = static_cast<unsigned long long>(par->width) * static_cast<unsigned long long>(par->height);
    for (unsigned i = 0; i < input_->nb_streams; ++i)
      if (static_cast<int>(i) != index) input_->streams[i]->discard = AVDISCARD_ALL;
    findCut(input_->streams[index]);
    stream_index_ = index;
    codec_name_ = codec;
    const AVStream* stream = input_->streams[index];
    const AVRational rate = stream->avg_frame_rate.num > 0 ? stream->avg_frame_rate : stream->r_frame_rate;
    if (rate.num > 0 && rate.den > 0) rate_num_ = rate.num, rate_den_ = rate.den;

    codec_.reset(avcodec_alloc_context3(decoder));
    if (!codec_) {
      sendError("out of memory");
      return false;
    }
    codec_->thread_count = 1;  // the parent compares on the other core
    clearLog();
    rc = avcodec_parameters_to_context(codec_.get(), par);
    if (rc >= 0) rc = avcodec_open2(codec_.get(), decoder, nullptr);
    if (rc < 0) {
      sendError("the " + codec + " decoder refuses the stream: " + avError(rc) + logSuffix());
      return false;
    }
    return true;
  }

  /// A file cut short, as far as the stream's index (MP4's sample table) can tell: the first
  /// frame data that runs past the end of the file.
  void findCut(AVStream* stream) {
    file_bytes_ = input_->pb ? avio_size(input_->pb) : -1;
    if (file_bytes_ <= 0) return;
    const int entries = avformat_index_get_entries_count(stream);
    for (int i = 0; i < entries; ++i) {
      const AVIndexEntry* e = avformat_index_get_entry(stream, i);
      if (!e || e->pos < 0 || e->pos + e->size <= file_bytes_) continue;
      cut_at_byte_ = std::min(cut_at_byte_, e->pos);
      index_end_byte_ = std::max(index_end_byte_, e->pos + e->size);
    }
  }

  std::string cutShortText() const {
    return "the file is cut short after " + std::to_string(frames_sent_) + " decoded frames: it has " +
           std::to_string(file_bytes_) + " bytes, its index lists frame data up to byte " +
           std::to_string(index_end_byte_);
  }

  static std::string sizeError(int width, int height) {
    return "frames of " + sizeText(width, height) + " pixels, outside the limit of 1.." +
           std::to_string(kMaxSidePixels) + " pixels a side";
  }

  /// Sends `p` (nullptr: flush) and sends every frame that comes out; false after 'X'.
  bool decode(const AVPacket* p) {
    clearLog();
    int rc = avcodec_send_packet(codec_.get(), p);
    while (rc >= 0) {
      rc = avcodec_receive_frame(codec_.get(), frame_.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return true;
      if (rc < 0) break;
      const bool ok = sendFrame(*frame_);
      av_frame_unref(frame_.get());
      if (!ok) return false;
      clearLog();
    }
    sendError("frame " + std::to_string(frames_sent_) + " does not decode: " + avError(rc) + logSuffix());
    return false;
  }

  bool sendHeader(int width, int height) {
    if (width < 1 || height < 1 || width > kMaxSidePixels || height > kMaxSidePixels) {
      sendError(sizeError(width, height));
      return false;
    }
    width_ = width, height_ = height;
    const char tag = 'H';
    const std::int32_t fields[4] = {width, height, rate_num_, rate_den_};
    const auto n = static_cast<std::uint32_t>(codec_name_.size());
    writeAll(fd_, &tag, 1);
    writeAll(fd_, fields, sizeof fields);
    writeAll(fd_, &n, sizeof n);
    writeAll(fd_, codec_name_.data(), n);
    header_sent_ = true;
    return true;
  }

  bool sendFrame(const AVFrame& f) {
    const std::string which = "frame " + std::to_string(frames_sent_);
    if (!header_sent_ && !sendHeader(f.width, f.height)) return false;
    if (f.width != width_ || f.height != height_) {
      sendError(which + " is " + sizeText(f.width, f.height) + " pixels, the frames before it " +
                sizeText(width_, height_));
      return false;
    }
    if (f.flags & AV_FRAME_FLAG_CORRUPT) {
      sendError(which + " is damaged (the decoder marks it corrupt)" + logSuffix());
      return false;
    }
    const auto format = static_cast<AVPixelFormat>(f.format);
    if (!sws_ || format != sws_format_ || f.colorspace != sws_colorspace_ || f.color_range != sws_range_) {
      // SWS_ACCURATE_RND: without it swscale takes its SIMD yuv420p -> RGB24 shortcut, twice
      // as fast but wrong in the last columns when the width is no multiple of 8 (162 wide:
      // 24.8 dB against the source instead of 35.8).
      sws_.reset(sws_getContext(width_, height_, format, width_, height_, AV_PIX_FMT_RGB24,
                                SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr));
      if (!sws_) {
        sendError(which + ": no conversion from pixel format " + std::to_string(f.format) + " to RGB");
        return false;
      }
      // The frame's own matrix (unspecified: BT.601, swscale's default) and range, to
      // full-range RGB.
      const bool full_range = f.color_range == AVCOL_RANGE_JPEG || format == AV_PIX_FMT_YUVJ420P ||
                              format == AV_PIX_FMT_YUVJ422P || format == AV_PIX_FMT_YUVJ444P;
      sws_setColorspaceDetails(sws_.get(), sws_getCoefficients(f.colorspace), full_range ? 1 : 0,
                               sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
      sws_format_ = format, sws_colorspace_ = f.colorspace, sws_range_ = f.color_range;
    }
    rgb_.resize(static_cast<std::size_t>(width_) * height_ * 3);
    uint8_t* dst[4] = {rgb_.data(), nullptr, nullptr, nullptr};
    const int dst_stride[4] = {width_ * 3, 0, 0, 0};
    sws_scale(sws_.get(), f.data, f.linesize, 0, height_, dst, dst_stride);
    const char tag = 'F';
    writeAll(fd_, &tag, 1);
    writeAll(fd_, rgb_.data(), rgb_.size());
    ++frames_sent_;
    return true;
  }

  void sendError(const std::string& message) {
    const std::string text = message + memoryNote();
    const char tag = 'X';
    const auto n = static_cast<std::uint32_t>(std::min<std::size_t>(text.size(), kMaxTextBytes));
    writeAll(fd_, &tag, 1);
    writeAll(fd_, &n, sizeof n);
    writeAll(fd_, text.data(), n);
  }

  int fd_;
  std::unique_ptr<AVFormatContext, InputClose> input_;
  std::unique_ptr<AVCodecContext, CodecContextFree> codec_;
  std::unique_ptr<AVFrame, FrameFree> frame_;
  std::unique_ptr<SwsContext, SwsFree> sws_;
  AVPixelFormat sws_format_ = AV_PIX_FMT_NONE;
  AVColorSpace sws_colorspace_ = AVCOL_SPC_UNSPECIFIED;
  AVColorRange sws_range_ = AVCOL_RANGE_UNSPECIFIED;
  std::vector<uint8_t> rgb_;
  std::string codec_name_;
  int stream_index_ = -1;
  std::int64_t file_bytes_ = -1;
  std::int64_t cut_at_byte_ = INT64_MAX;  // the first frame data not all in the file, if any
  std::int64_t index_end_byte_ = 0;
  int width_ = 0, height_ = 0, rate_num_ = 0, rate_den_ = 1;
  bool header_sent_ = false;
  long frames_sent_ = 0;
  long packets_decoded_ = 0;  // of the video stream, not marked discard
};

/// The child's work (ChildProcess: under its memory bound, killed with tourgen): decodes
/// `path` into the pipe; the exit status.
int decodeInChild(const ChildContext& ctx, const std::string& path, const VideoReaderLimits& limits) {
  const int fd = ctx.output_fd;
  ::signal(SIGPIPE, SIG_DFL);  // the parent closed the pipe: nothing more to do
  // Only the pipe stays open (besides 0-2): the child holds no other reader's pipe.
  if (fd > 3) ::close_range(3, static_cast<unsigned>(fd) - 1, 0);
  ::close_range(static_cast<unsigned>(fd) + 1, ~0u, 0);
  if (ctx.address_space_limit_bytes > 0)
    g_start_bytes = ctx.address_space_at_fork_bytes, g_bound_bytes = limits.max_memory_growth_bytes;
  av_log_set_callback(captureLog);
  try {
    ChildDecoder(fd).run(path);
  } catch (const std::bad_alloc&) {
    return kExitOutOfMemory;
  } catch (...) {
    return kExitThrew;
  }
  return 0;
}

}  // namespace

// ---- Parent --------------------------------------------------------------------------

VideoFrameReader::VideoFrameReader() : child_(std::make_unique<ChildProcess>()) {}

VideoFrameReader::~VideoFrameReader() = default;  // ~ChildProcess stops the child

int VideoFrameReader::childPid() const { return child_->pid(); }

void VideoFrameReader::stopChild() { child_->stop(); }

bool VideoFrameReader::readFull(void* data, std::size_t n, bool& timed_out) {
  timed_out = false;
  char* p = static_cast<char*>(data);
  const auto limit = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(limits_.max_silence_s, 1e9)));  // 1e9 s: for ever
  auto last_data = std::chrono::steady_clock::now();
  while (n > 0) {
    const long r = child_->read(p, n, last_data + limit);
    if (r < 0) {
      timed_out = true;
      return false;
    }
    if (r == 0) return false;  // EOF: the child exited or died
    p += r;
    n -= static_cast<std::size_t>(r);
    last_data = std::chrono::steady_clock::now();
  }
  return true;
}

bool VideoFrameReader::readText(std::string& text, bool& timed_out) {
  text.clear();
  std::uint32_t n = 0;
  if (!readFull(&n, sizeof n, timed_out)) return false;
  if (n > kMaxTextBytes) {
    text = "cannot read " + path_ + ": the video reader sent garbage (a text of " + std::to_string(n) + " bytes)";
    return false;
  }
  std::string bytes(n, '\0');
  if (!readFull(bytes.data(), n, timed_out)) return false;
  text = std::move(bytes);
  return true;
}

std::string VideoFrameReader::childFailure(const std::string& doing, bool timed_out) {
  state_ = Next::Error;
  const std::string prefix = "cannot read " + path_ + ": the video reader (FFmpeg) ";
  if (timed_out) {
    stopChild();
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", limits_.max_silence_s);
    return error_ = prefix + "sent nothing for " + seconds + " s " + doing + " and was stopped";
  }
  // The pipe ended: the child is exiting. Its own status if it comes within 2 s.
  child_->closeOutput();
  ChildEnd end;
  if (!child_->waitUntil(std::chrono::steady_clock::now() + std::chrono::seconds(2), end)) end = child_->stop();
  if (end.signal > 0) {
    const int sig = end.signal;
    const char* name = ::strsignal(sig);
    const std::string what = "signal " + std::to_string(sig) + (name ? std::string(", ") + name : std::string());
    if (sig == SIGKILL) return error_ = prefix + "was killed (" + what + ") " + doing;
    return error_ = prefix + "crashed (" + what + ") " + doing;
  }
  if (end.exited) {
    const int code = end.exit_code;
    if (code == kExitOutOfMemory) {
      char mib[32];
      std::snprintf(mib, sizeof mib, "%g", static_cast<double>(limits_.max_memory_growth_bytes) / (1 << 20));
      return error_ = prefix + "ran out of memory (its limit: " + mib + " MiB more than at its start) " + doing;
    }
    return error_ = prefix + "stopped (exit status " + std::to_string(code) + ") " + doing;
  }
  return error_ = prefix + "stopped " + doing;
}

bool VideoFrameReader::open(const std::string& path, std::string& why, const VideoReaderLimits& limits) {
  stopChild();
  path_ = path;
  limits_ = limits;
  info_ = {};
  frames_read_ = 0;
  state_ = Next::Error;
  auto fail = [&](const std::string& text) {
    stopChild();
    state_ = Next::Error;
    why = error_ = text;
    return false;
  };
  if (!(limits.max_silence_s > 0)) return fail("cannot read " + path + ": the silence limit must be > 0 s");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fail("cannot read " + path + ": " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) return fail("cannot read " + path + ": a directory, not a video file");
  if (S_ISREG(st.st_mode) && st.st_size == 0) return fail("cannot read " + path + ": the file is empty (0 bytes)");

  ChildProcessLimits child_limits;
  child_limits.memory_growth_bytes = limits.max_memory_growth_bytes;
  ChildStartError not_started;
  if (!child_->start(
          child_limits, [&](const ChildContext& ctx) { return decodeInChild(ctx, path, limits); }, not_started))
    return fail("cannot read " + path + ": cannot start the video reader: " + std::strerror(not_started.error));
  ::fcntl(child_->outputFd(), F_SETPIPE_SZ, kPipeBytes);  // fewer wake-ups per frame; the default 64 KiB if refused

  const std::string doing = "while opening the file";
  bool timed_out = false;
  char tag = 0;
  if (!readFull(&tag, 1, timed_out)) return fail(childFailure(doing, timed_out));
  if (tag == 'X') {
    std::string text;
    if (!readText(text, timed_out)) return fail(text.empty() ? childFailure(doing, timed_out) : text);
    return fail("cannot read " + path + ": " + text);
  }
  if (tag != 'H') return fail("cannot read " + path + ": the video reader sent garbage " + doing);
  std::int32_t fields[4] = {};
  std::string codec;
  if (!readFull(fields, sizeof fields, timed_out)) return fail(childFailure(doing, timed_out));
  if (!readText(codec, timed_out)) return fail(codec.empty() ? childFailure(doing, timed_out) : codec);
  const int width = fields[0], height = fields[1];
  if (width < 1 || height < 1 || width > kMaxSidePixels || height > kMaxSidePixels)
    return fail("cannot read " + path + ": frames of " + sizeText(width, height) +
                " pixels, outside the limit of 1.." + std::to_string(kMaxSidePixels) + " pixels a side");
  info_.width = width;
  info_.height = height;
  if (fields[2] > 0 && fields[3] > 0) {
    info_.rate_num = fields[2];
    info_.rate_den = fields[3];
    info_.fps = static_cast<double>(fields[2]) / fields[3];
  }
  info_.codec = codec;
  state_ = Next::Frame;
  error_.clear();
  return true;
}

VideoFrameReader::Next VideoFrameReader::next(std::vector<uint8_t>& rgb, std::string& why) {
  if (state_ != Next::Frame) {
    if (state_ == Next::Error) why = error_;
    return state_;
  }
  const std::string doing = "on frame " + std::to_string(frames_read_);
  bool timed_out = false;
  char tag = 0;
  auto fail = [&](const std::string& text) {
    stopChild();
    state_ = Next::Error;
    why = error_ = text;
    return Next::Error;
  };
  if (!readFull(&tag, 1, timed_out)) return fail(childFailure(doing, timed_out));
  if (tag == 'F') {
    rgb.resize(static_cast<std::size_t>(info_.width) * info_.height * 3);
    if (!readFull(rgb.data(), rgb.size(), timed_out)) return fail(childFailure(doing, timed_out));
    ++frames_read_;
    return Next::Frame;
  }
  if (tag == 'E') {
    stopChild();
    state_ = Next::End;
    return Next::End;
  }
  if (tag == 'X') {
    std::string text;
    if (!readText(text, timed_out)) return fail(text.empty() ? childFailure(doing, timed_out) : text);
    return fail("cannot read " + path_ + ": " + text);
  }
  return fail("cannot read " + path_ + ": the video reader sent garbage " + doing);
}

}  // namespace tourgen
