#pragma once
// Internal to src/video: owners of the FFmpeg objects the encoder and the reader hold, and
// FFmpeg's text for an error code. Include after the FFmpeg headers (extern "C").
#include <memory>
#include <string>

namespace tourgen::ffmpeg {

inline std::string errorText(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

struct CodecContextFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
struct InputClose {
  void operator()(AVFormatContext* f) const { avformat_close_input(&f); }
};

}  // namespace tourgen::ffmpeg
