#include "tourgen/video/encoder.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/cpu.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include "ffmpeg_owners.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

namespace tourgen {
namespace {

using ffmpeg::CodecContextFree;
using ffmpeg::FrameFree;
using ffmpeg::InputClose;
using ffmpeg::PacketFree;
using ffmpeg::SwsFree;
std::string avError(int code) { return ffmpeg::errorText(code); }

// Owners of the FFmpeg objects (ffmpeg_owners.h) and the output context's.
/// An output context: closes its file (if still open) and frees the context.
struct OutputFree {
  void operator()(AVFormatContext* f) const {
    if (!(f->oformat->flags & AVFMT_NOFILE)) avio_closep(&f->pb);
    avformat_free_context(f);
  }
};
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextFree>;
using FramePtr = std::unique_ptr<AVFrame, FrameFree>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;

// x264 with a fixed thread count gives the same bytes for the same frames (checked for
// 1 and 2 threads), but see x264Params.
constexpr int kEncoderThreads = 2;

/// x264 options: its warnings only (not its statistics). On AVX-512 machines x264 0.164
/// (Debian 12) gives bytes that depend on uninitialised memory when the width in
/// macroblocks is not a multiple of 16 (seen with 320 x 240 frames); capping it at AVX2,
/// which every AVX-512 CPU has, makes it deterministic at about the same speed.
std::string x264Params() {
  std::string params = "log=1";
  if (av_get_cpu_flags() & AV_CPU_FLAG_AVX512) params += ":asm=AVX2,SSE2Fast,Cache64";
  return params;
}

/// `fps` as text: "12.5", "29.97", "nan".
std::string rateText(double fps) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", fps);
  return text;
}

}  // namespace

bool videoFrameRate(double fps, int& num, int& den) {
  if (!(fps > 0 && fps <= 1000)) return false;  // NaN too
  const double ntsc_k = std::round(fps * 1.001);  // 29.97 * 1.001 = 29.99997 -> 30
  if (ntsc_k >= 1 && std::fabs(fps - ntsc_k * 1000 / 1001) <= 1e-5 * fps && std::fabs(fps - std::round(fps)) > 1e-9) {
    num = static_cast<int>(ntsc_k) * 1000, den = 1001;
    return true;
  }
  const AVRational q = av_d2q(fps, 1000000);  // the best fraction with |num|, |den| <= 1e6
  if (q.num <= 0 || q.den <= 0) return false;
  num = q.num, den = q.den;
  return true;
}

struct VideoEncoder::Impl {
  std::unique_ptr<AVFormatContext, OutputFree> format;
  CodecContextPtr codec;
  AVStream* stream = nullptr;  // owned by `format`
  FramePtr frame;              // yuv420p, padded (even) size
  PacketPtr packet;
  std::unique_ptr<SwsContext, SwsFree> sws;
  std::vector<uint8_t> padded_rgb;  // only for odd sizes
  std::string path;
  int width = 0, height = 0;  // input size in pixels
  int frames = 0;
  bool failed = false;  // an error left the file unusable

  bool writing() const { return format != nullptr; }
  /// Closes the file (if still open) and frees the FFmpeg objects; `frames` stays.
  void release() {
    sws.reset();
    packet.reset();
    frame.reset();
    codec.reset();
    stream = nullptr;
    format.reset();
    padded_rgb = {};
  }

  bool fail(std::string& why, const std::string& what) {
    failed = true;
    why = what;
    return false;
  }
  /// Sends `f` (nullptr: flush) and writes every packet the encoder has ready.
  bool encode(const AVFrame* f, std::string& why) {
    int rc = avcodec_send_frame(codec.get(), f);
    if (rc < 0) return fail(why, "cannot encode a frame of " + path + ": " + avError(rc));
    for (;;) {
      rc = avcodec_receive_packet(codec.get(), packet.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return true;
      if (rc < 0) return fail(why, "cannot encode a frame of " + path + ": " + avError(rc));
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      rc = av_interleaved_write_frame(format.get(), packet.get());  // takes the packet's data
      if (rc < 0) return fail(why, "cannot write " + path + ": " + avError(rc));
    }
  }
};

VideoEncoder::VideoEncoder() = default;
VideoEncoder::~VideoEncoder() = default;

int VideoEncoder::framesWritten() const { return impl_ ? impl_->frames : 0; }

bool VideoEncoder::open(const std::string& path, int width, int height, double fps, std::string& why, int crf) {
  return openAt(path, path, width, height, fps, why, crf);
}

bool VideoEncoder::openAt(const std::string& url, const std::string& path, int width, int height, double fps,
                          std::string& why, int crf) {
  if (impl_ && impl_->writing()) {
    why = "cannot open " + path + ": the encoder is still writing " + impl_->path;
    return false;
  }
  int rate_num = 0, rate_den = 1;  // frames per second = rate_num / rate_den
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384 || !videoFrameRate(fps, rate_num, rate_den) ||
      crf < 0 || crf > 51) {
    why = "cannot open " + path + ": invalid video (" + std::to_string(width) + "x" +
          std::to_string(height) + " at " + rateText(fps) + " fps, crf " + std::to_string(crf) + ")";
    return false;
  }
  impl_.reset();  // the previous video, if any, is finished
  auto m = std::make_unique<Impl>();
  m->path = path;
  m->width = width;
  m->height = height;
  const int even_w = width + (width & 1), even_h = height + (height & 1);

  AVFormatContext* raw_format = nullptr;
  // The muxer opens `url` again to move the index to the front (faststart).
  int rc = avformat_alloc_output_context2(&raw_format, nullptr, "mp4", url.c_str());
  if (rc < 0 || !raw_format) {
    why = "cannot open " + path + ": no MP4 muxer: " + avError(rc);
    return false;
  }
  m->format.reset(raw_format);

  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!codec) {
    why = "cannot open " + path + ": this FFmpeg build has no H.264 encoder (libx264 missing)";
    return false;
  }
  m->stream = avformat_new_stream(m->format.get(), nullptr);
  m->codec.reset(avcodec_alloc_context3(codec));
  m->frame.reset(av_frame_alloc());
  m->packet.reset(av_packet_alloc());
  if (!m->stream || !m->codec || !m->frame || !m->packet) {
    why = "cannot open " + path + ": out of memory";
    return false;
  }
  AVCodecContext* c = m->codec.get();
  c->width = even_w;
  c->height = even_h;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->time_base = AVRational{rate_den, rate_num};  // one tick a frame: frame k has pts k
  c->framerate = AVRational{rate_num, rate_den};
  c->sample_aspect_ratio = AVRational{1, 1};
  c->color_range = AVCOL_RANGE_MPEG;  // what swscale writes below: BT.709, limited range
  c->colorspace = AVCOL_SPC_BT709;
  c->color_primaries = AVCOL_PRI_BT709;
  c->color_trc = AVCOL_TRC_BT709;
  c->thread_count = kEncoderThreads;
  if (m->format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (std::strcmp(codec->name, "libx264") == 0) {
    av_opt_set(c->priv_data, "preset", "veryfast", 0);
    av_opt_set_double(c->priv_data, "crf", crf, 0);
    av_opt_set(c->priv_data, "x264-params", x264Params().c_str(), 0);
  }
  rc = avcodec_open2(c, codec, nullptr);
  if (rc < 0) {
    why = "cannot open " + path + ": encoder " + codec->name + " refused " + std::to_string(even_w) + "x" +
          std::to_string(even_h) + " yuv420p: " + avError(rc);
    return false;
  }
  rc = avcodec_parameters_from_context(m->stream->codecpar, c);
  if (rc < 0) {
    why = "cannot open " + path + ": " + avError(rc);
    return false;
  }
  // A hint: the MP4 muxer takes a multiple of its denominator (12.5 fps: 1/12800 s, 1024
  // ticks a frame; 29.97: 1/30000 s, 1001 ticks), so every packet's time stays exact.
  m->stream->time_base = c->time_base;
  m->stream->avg_frame_rate = c->framerate;
  m->stream->r_frame_rate = c->framerate;

  m->frame->format = AV_PIX_FMT_YUV420P;
  m->frame->width = even_w;
  m->frame->height = even_h;
  rc = av_frame_get_buffer(m->frame.get(), 0);
  if (rc < 0) {
    why = "cannot open " + path + ": " + avError(rc);
    return false;
  }
  m->sws.reset(sws_getContext(even_w, even_h, AV_PIX_FMT_RGB24, even_w, even_h, AV_PIX_FMT_YUV420P,
                              SWS_BICUBIC, nullptr, nullptr, nullptr));
  if (!m->sws) {
    why = "cannot open " + path + ": no RGB to yuv420p conversion";
    return false;
  }
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  sws_setColorspaceDetails(m->sws.get(), bt709, /*srcRange full*/ 1, bt709, /*dstRange limited*/ 0, 0,
                           1 << 16, 1 << 16);
  if (even_w != width || even_h != height) m->padded_rgb.resize(static_cast<std::size_t>(even_w) * even_h * 3);

  rc = avio_open(&m->format->pb, url.c_str(), AVIO_FLAG_WRITE);
  if (rc < 0) {
    why = "cannot open " + path + " for writing: " + avError(rc);
    return false;
  }
  AVDictionary* options = nullptr;
  av_dict_set(&options, "movflags", "+faststart", 0);
  rc = avformat_write_header(m->format.get(), &options);
  av_dict_free(&options);
  if (rc < 0) {
    why = "cannot write " + path + ": " + avError(rc);
    m->release();
    std::error_code ec;
    if (url == path && std::filesystem::is_regular_file(path, ec)) std::filesystem::remove(path, ec);  // else the caller's
    return false;
  }
  impl_ = std::move(m);
  return true;
}

bool VideoEncoder::addFrame(const uint8_t* rgb, std::size_t stride, std::string& why) {
  if (!impl_ || !impl_->writing()) {
    why = "cannot add a frame: no video is open";
    return false;
  }
  Impl& m = *impl_;
  if (m.failed) {
    why = "cannot add a frame to " + m.path + ": an earlier error stopped the encoder";
    return false;
  }
  const std::size_t row_bytes = static_cast<std::size_t>(m.width) * 3;
  if (!rgb || stride < row_bytes || stride > static_cast<std::size_t>(INT32_MAX)) {
    why = "cannot add a frame to " + m.path + ": invalid pixels (stride " + std::to_string(stride) +
          " bytes for " + std::to_string(m.width) + " pixels a row)";
    return false;
  }
  const uint8_t* src = rgb;
  int src_stride = static_cast<int>(stride);
  if (!m.padded_rgb.empty()) {  // repeat the last column and row up to the even size
    const int even_w = m.frame->width, even_h = m.frame->height;
    const std::size_t padded_row_bytes = static_cast<std::size_t>(even_w) * 3;
    for (int y = 0; y < even_h; ++y) {
      const uint8_t* in = rgb + static_cast<std::size_t>(std::min(y, m.height - 1)) * stride;
      uint8_t* out = m.padded_rgb.data() + y * padded_row_bytes;
      std::memcpy(out, in, row_bytes);
      if (even_w != m.width) std::memcpy(out + row_bytes, in + row_bytes - 3, 3);
    }
    src = m.padded_rgb.data();
    src_stride = static_cast<int>(padded_row_bytes);
  }
  int rc = av_frame_make_writable(m.frame.get());
  if (rc < 0) return m.fail(why, "cannot encode a frame of " + m.path + ": " + avError(rc));
  sws_scale(m.sws.get(), &src, &src_stride, 0, m.frame->height, m.frame->data, m.frame->linesize);
  m.frame->pts = m.frames;
  if (!m.encode(m.frame.get(), why)) return false;
  ++m.frames;
  return true;
}

bool VideoEncoder::finish(std::string& why) {
  if (!impl_ || !impl_->writing()) {
    why = "cannot finish: no video is open";
    return false;
  }
  struct Release {  // closes the file and frees the encoder whatever happens below
    Impl* m;
    ~Release() { m->release(); }
  } release{impl_.get()};
  Impl* m = impl_.get();
  if (m->failed) {
    why = "cannot finish " + m->path + ": an earlier error stopped the encoder";
    return false;
  }
  if (!m->encode(nullptr, why)) return false;
  int rc = av_write_trailer(m->format.get());
  if (rc < 0) {
    why = "cannot write " + m->path + ": " + avError(rc);
    return false;
  }
  avio_flush(m->format->pb);
  rc = m->format->pb->error;
  const int close_rc = avio_closep(&m->format->pb);
  if (rc >= 0) rc = close_rc;
  if (rc < 0) {
    why = "cannot write " + m->path + ": " + avError(rc);
    return false;
  }
  return true;
}

std::optional<VideoInfo> probeVideo(const std::string& path, std::string& why) {
  AVFormatContext* raw_input = nullptr;
  int rc = avformat_open_input(&raw_input, path.c_str(), nullptr, nullptr);
  if (rc < 0) {
    why = "cannot open " + path + ": " + avError(rc);
    return std::nullopt;
  }
  std::unique_ptr<AVFormatContext, InputClose> input(raw_input);
  rc = avformat_find_stream_info(input.get(), nullptr);
  if (rc < 0) {
    why = "cannot read " + path + ": " + avError(rc);
    return std::nullopt;
  }
  const AVCodec* decoder = nullptr;
  const int index = av_find_best_stream(input.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (index < 0) {
    why = "cannot read " + path + ": " + (index == AVERROR_STREAM_NOT_FOUND ? "no video stream" : avError(index));
    return std::nullopt;
  }
  const AVStream* stream = input->streams[index];
  const AVCodecParameters* par = stream->codecpar;
  VideoInfo info;
  info.codec = avcodec_get_name(par->codec_id);
  const char* pix_name = av_get_pix_fmt_name(static_cast<AVPixelFormat>(par->format));
  info.pixel_format = pix_name ? pix_name : "unknown";
  info.width = par->width;
  info.height = par->height;
  const AVRational rate = stream->avg_frame_rate.num > 0 ? stream->avg_frame_rate : stream->r_frame_rate;
  if (rate.num > 0 && rate.den > 0) {
    info.fps = av_q2d(rate);
    info.rate_num = rate.num;
    info.rate_den = rate.den;
  }
  if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0)
    info.duration_s = stream->duration * av_q2d(stream->time_base);
  else if (input->duration != AV_NOPTS_VALUE)
    info.duration_s = static_cast<double>(input->duration) / AV_TIME_BASE;

  if (!decoder) {
    why = "cannot read " + path + ": no decoder for " + info.codec;
    return std::nullopt;
  }
  CodecContextPtr codec(avcodec_alloc_context3(decoder));
  FramePtr frame(av_frame_alloc());
  PacketPtr packet(av_packet_alloc());
  if (!codec || !frame || !packet) {
    why = "cannot read " + path + ": out of memory";
    return std::nullopt;
  }
  rc = avcodec_parameters_to_context(codec.get(), par);
  if (rc >= 0) rc = avcodec_open2(codec.get(), decoder, nullptr);
  if (rc < 0) {
    why = "cannot decode " + path + ": " + avError(rc);
    return std::nullopt;
  }
  // Sends `p` (nullptr: flush) and counts the frames that come out; a negative code on error.
  auto decode = [&](const AVPacket* p) {
    int code = avcodec_send_packet(codec.get(), p);
    while (code >= 0) {
      code = avcodec_receive_frame(codec.get(), frame.get());
      if (code == AVERROR(EAGAIN) || code == AVERROR_EOF) return 0;
      if (code >= 0) ++info.frames;
    }
    return code;
  };
  while ((rc = av_read_frame(input.get(), packet.get())) >= 0) {
    const int code = packet->stream_index == index ? decode(packet.get()) : 0;
    av_packet_unref(packet.get());
    if (code < 0) {
      why = "cannot decode " + path + ": " + avError(code);
      return std::nullopt;
    }
  }
  if (rc != AVERROR_EOF) {
    why = "cannot read " + path + ": " + avError(rc);
    return std::nullopt;
  }
  rc = decode(nullptr);
  if (rc < 0) {
    why = "cannot decode " + path + ": " + avError(rc);
    return std::nullopt;
  }
  return info;
}

void quietVideoLibraries() { av_log_set_level(AV_LOG_WARNING); }

}  // namespace tourgen
