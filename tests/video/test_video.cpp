// tourgen::video: PNG frames (libpng) and H.264/MP4 encoding (FFmpeg), checked on files in a
// per-process temporary directory.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;
using namespace tourgen;

namespace {

std::vector<uint8_t> fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// An RGB image with rows `stride` bytes apart (the padding bytes are 0xEE).
struct Image {
  int width = 0, height = 0;
  std::size_t stride = 0;
  std::vector<uint8_t> bytes;
  uint8_t* pixel(int x, int y) { return bytes.data() + y * stride + x * 3; }
};

/// Frame `t` of a test video: a diagonal gradient moving right and a white square moving down.
Image movingFrame(int width, int height, int t, std::size_t pad_bytes = 0) {
  Image im{width, height, static_cast<std::size_t>(width) * 3 + pad_bytes, {}};
  im.bytes.assign(im.stride * height, 0xEE);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t* p = im.pixel(x, y);
      const bool square = x >= 40 && x < 100 && y >= 2 * t && y < 2 * t + 60;
      p[0] = square ? 255 : static_cast<uint8_t>(x + 4 * t);
      p[1] = square ? 255 : static_cast<uint8_t>(y);
      p[2] = square ? 255 : static_cast<uint8_t>((x + y) / 2);
    }
  return im;
}

// A minimal PNG writer (stored deflate blocks) to make the colour types writePng never
// produces: grey, grey+alpha, palette, 16-bit, 1-bit.
uint32_t crc32(const uint8_t* data, std::size_t size, uint32_t crc = 0) {
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void putBe32(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
}

void putChunk(std::vector<uint8_t>& png, const char* type, const std::vector<uint8_t>& data) {
  putBe32(png, static_cast<uint32_t>(data.size()));
  const std::size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  putBe32(png, crc32(png.data() + start, png.size() - start));
}

/// A PNG of `rows` (each already packed, without the filter byte).
std::vector<uint8_t> handMadePng(int width, int height, int bit_depth, int colour_type,
                                 const std::vector<std::vector<uint8_t>>& rows,
                                 const std::vector<uint8_t>& palette = {}, const std::vector<uint8_t>& trns = {}) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> ihdr;
  putBe32(ihdr, static_cast<uint32_t>(width));
  putBe32(ihdr, static_cast<uint32_t>(height));
  ihdr.insert(ihdr.end(), {static_cast<uint8_t>(bit_depth), static_cast<uint8_t>(colour_type), 0, 0, 0});
  putChunk(png, "IHDR", ihdr);
  if (!palette.empty()) putChunk(png, "PLTE", palette);
  if (!trns.empty()) putChunk(png, "tRNS", trns);
  std::vector<uint8_t> raw;
  for (const auto& row : rows) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), row.begin(), row.end());
  }
  std::vector<uint8_t> z = {0x78, 0x01, 0x01};  // zlib header, one final stored block
  const auto size = static_cast<uint16_t>(raw.size());
  z.insert(z.end(), {static_cast<uint8_t>(size), static_cast<uint8_t>(size >> 8),
                     static_cast<uint8_t>(~size), static_cast<uint8_t>(~size >> 8)});
  z.insert(z.end(), raw.begin(), raw.end());
  uint32_t a = 1, b = 0;  // Adler-32
  for (uint8_t v : raw) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  putBe32(z, (b << 16) | a);
  putChunk(png, "IDAT", z);
  putChunk(png, "IEND", {});
  return png;
}

class VideoTest : public ::testing::Test {
 protected:
  static fs::path dir_;
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tourgen_test_video_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static std::string file(const std::string& name) { return (dir_ / name).string(); }

  /// Encodes `count` moving frames; true when every call succeeded.
  static bool encode(const std::string& path, int width, int height, double fps, int count, std::string& why,
                     int* frames_written = nullptr) {
    VideoEncoder encoder;
    if (!encoder.open(path, width, height, fps, why)) return false;
    for (int t = 0; t < count; ++t) {
      const Image im = movingFrame(width, height, t, 5);
      if (!encoder.addFrame(im.bytes.data(), im.stride, why)) return false;
    }
    const bool ok = encoder.finish(why);
    if (frames_written) *frames_written = encoder.framesWritten();
    return ok;
  }
};
fs::path VideoTest::dir_;

TEST_F(VideoTest, PngRoundTripGivesTheExactPixels) {
  Image im = movingFrame(37, 23, 3, 7);
  im.pixel(0, 0)[0] = 0;
  im.pixel(36, 22)[2] = 255;
  std::string why;
  ASSERT_TRUE(writePng(file("round.png"), im.bytes.data(), im.width, im.height, im.stride, why)) << why;
  std::vector<uint8_t> rgb;
  int width = 0, height = 0;
  ASSERT_TRUE(readPng(file("round.png"), rgb, width, height, why)) << why;
  ASSERT_EQ(width, 37);
  ASSERT_EQ(height, 23);
  ASSERT_EQ(rgb.size(), 37u * 23u * 3u);
  for (int y = 0; y < height; ++y)
    ASSERT_TRUE(std::equal(rgb.begin() + y * 37 * 3, rgb.begin() + (y + 1) * 37 * 3, im.pixel(0, y))) << "row " << y;
}

TEST_F(VideoTest, PngOfTheSamePixelsHasTheSameBytes) {
  const Image im = movingFrame(64, 48, 1);
  std::string why;
  for (int level : {0, 1, 9}) {
    ASSERT_TRUE(writePng(file("a.png"), im.bytes.data(), im.width, im.height, im.stride, why, level)) << why;
    ASSERT_TRUE(writePng(file("b.png"), im.bytes.data(), im.width, im.height, im.stride, why, level)) << why;
    const auto a = fileBytes(file("a.png"));
    EXPECT_GT(a.size(), 100u);
    EXPECT_EQ(a, fileBytes(file("b.png"))) << "compression " << level;
  }
  // The level is honoured: stored (0) is bigger than the best (9).
  ASSERT_TRUE(writePng(file("a.png"), im.bytes.data(), im.width, im.height, im.stride, why, 0)) << why;
  ASSERT_TRUE(writePng(file("b.png"), im.bytes.data(), im.width, im.height, im.stride, why, 9)) << why;
  EXPECT_GT(fs::file_size(file("a.png")), 2 * fs::file_size(file("b.png")));
}

TEST_F(VideoTest, ReadPngConvertsGreyPaletteAlphaAnd16BitToRgb) {
  struct Case {
    const char* name;
    std::vector<uint8_t> png;
    std::array<uint8_t, 6> expected;  // pixels (0,0) and (1,0)
  };
  const std::vector<Case> cases = {
      {"grey8", handMadePng(2, 1, 8, 0, {{10, 200}}), {10, 10, 10, 200, 200, 200}},
      {"grey1", handMadePng(2, 1, 1, 0, {{0x40}}), {0, 0, 0, 255, 255, 255}},
      {"greyalpha8", handMadePng(2, 1, 8, 4, {{30, 0, 90, 255}}), {30, 30, 30, 90, 90, 90}},
      {"palette", handMadePng(2, 1, 8, 3, {{1, 0}}, {1, 2, 3, 250, 100, 50}, {0, 128}),
       {250, 100, 50, 1, 2, 3}},
      {"rgba16", handMadePng(2, 1, 16, 6, {{0xAB, 0xAB, 0x12, 0x12, 0x00, 0x00, 0xFF, 0xFF,  //
                                             0xFF, 0xFF, 0x80, 0x80, 0x01, 0x01, 0x00, 0x00}}),
       {0xAB, 0x12, 0x00, 0xFF, 0x80, 0x01}},
  };
  for (const Case& c : cases) {
    const std::string path = file(std::string(c.name) + ".png");
    writeBytes(path, c.png);
    std::vector<uint8_t> rgb;
    int width = 0, height = 0;
    std::string why;
    ASSERT_TRUE(readPng(path, rgb, width, height, why)) << c.name << ": " << why;
    EXPECT_EQ(width, 2) << c.name;
    EXPECT_EQ(height, 1) << c.name;
    ASSERT_EQ(rgb.size(), 6u) << c.name;
    EXPECT_TRUE(std::equal(rgb.begin(), rgb.end(), c.expected.begin())) << c.name;
  }
}

TEST_F(VideoTest, ReadPngRejectsTruncatedCorruptAndNonPngFiles) {
  const Image im = movingFrame(64, 64, 2);
  std::string why;
  ASSERT_TRUE(writePng(file("whole.png"), im.bytes.data(), im.width, im.height, im.stride, why)) << why;
  const auto whole = fileBytes(file("whole.png"));
  ASSERT_GT(whole.size(), 200u);

  std::vector<std::pair<std::string, std::vector<uint8_t>>> bad;
  bad.emplace_back("half.png", std::vector<uint8_t>(whole.begin(), whole.begin() + whole.size() / 2));
  bad.emplace_back("no_iend.png", std::vector<uint8_t>(whole.begin(), whole.end() - 12));
  bad.emplace_back("signature_only.png", std::vector<uint8_t>(whole.begin(), whole.begin() + 8));
  bad.emplace_back("four_bytes.png", std::vector<uint8_t>(whole.begin(), whole.begin() + 4));
  auto flipped = whole;
  flipped[whole.size() / 2] ^= 0x5A;  // inside IDAT: a CRC (or zlib) error
  bad.emplace_back("corrupt.png", flipped);
  const std::string text = "this is not a picture\n";
  bad.emplace_back("text.png", std::vector<uint8_t>(text.begin(), text.end()));
  bad.emplace_back("empty.png", std::vector<uint8_t>{});

  for (const auto& [name, bytes] : bad) {
    writeBytes(file(name), bytes);
    std::vector<uint8_t> rgb = {1, 2, 3};
    int width = 7, height = 9;
    why.clear();
    EXPECT_FALSE(readPng(file(name), rgb, width, height, why)) << name;
    EXPECT_TRUE(contains(why, file(name))) << name << ": " << why;
    EXPECT_GT(why.size(), file(name).size() + 5) << name << ": " << why;
    EXPECT_EQ(width, 7) << name;  // outputs untouched on failure
    EXPECT_EQ(rgb.size(), 3u) << name;
  }
  std::vector<uint8_t> rgb;
  int width = 0, height = 0;
  EXPECT_FALSE(readPng(file("missing.png"), rgb, width, height, why));
  EXPECT_TRUE(contains(why, "No such file")) << why;
  // A FIFO named like a frame is refused at once, never waited on (open() of a FIFO waits
  // for a writer: a writer that comes after 2 s ends such a wait, so the old reader failed
  // late with "not a PNG" instead of hanging the test).
  ASSERT_EQ(::mkfifo(file("fifo.png").c_str(), 0600), 0);
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const int fd = ::open(file("fifo.png").c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(readPng(file("fifo.png"), rgb, width, height, why));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_TRUE(contains(why, "not a regular file")) << why;
  writer.join();
  EXPECT_FALSE(readPng("/dev/zero", rgb, width, height, why));
  EXPECT_TRUE(contains(why, "not a regular file")) << why;
}

TEST_F(VideoTest, WritePngFailuresNameThePathAndLeaveNoFile) {
  const Image im = movingFrame(64, 64, 0);
  std::string why;
  const std::string missing = file("no_such_dir/frame.png");
  EXPECT_FALSE(writePng(missing, im.bytes.data(), im.width, im.height, im.stride, why));
  EXPECT_TRUE(contains(why, missing)) << why;
  EXPECT_TRUE(contains(why, "No such file or directory")) << why;
  EXPECT_FALSE(fs::exists(missing));

  why.clear();
  EXPECT_FALSE(writePng(file("bad.png"), im.bytes.data(), im.width, im.height, 10, why));  // stride < 3 * width
  EXPECT_TRUE(contains(why, file("bad.png"))) << why;
  EXPECT_FALSE(fs::exists(file("bad.png")));

  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full for a full-disk test";
  Image noise{512, 512, 512 * 3, std::vector<uint8_t>(512 * 512 * 3)};
  uint32_t state = 12345;
  for (auto& v : noise.bytes) v = static_cast<uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  why.clear();
  EXPECT_FALSE(writePng("/dev/full", noise.bytes.data(), noise.width, noise.height, noise.stride, why));
  EXPECT_TRUE(contains(why, "cannot write /dev/full: No space left on device")) << why;
  EXPECT_TRUE(fs::exists("/dev/full"));  // only regular files are removed
}

TEST_F(VideoTest, EncodesAndProbesA320x240Video) {
  std::string why;
  int frames_written = 0;
  const std::string path = file("moving.mp4");
  ASSERT_TRUE(encode(path, 320, 240, 24, 48, why, &frames_written)) << why;
  EXPECT_EQ(frames_written, 48);
  const auto info = probeVideo(path, why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->codec, "h264");
  EXPECT_EQ(info->pixel_format, "yuv420p");
  EXPECT_EQ(info->width, 320);
  EXPECT_EQ(info->height, 240);
  EXPECT_NEAR(info->fps, 24.0, 1e-6);
  EXPECT_EQ(info->frames, 48);
  EXPECT_NEAR(info->duration_s, 2.0, 0.05);

  // +faststart: the index (moov) comes before the media data (mdat).
  const auto bytes = fileBytes(path);
  const std::string text(bytes.begin(), bytes.end());
  const auto moov = text.find("moov"), mdat = text.find("mdat");
  ASSERT_NE(moov, std::string::npos);
  ASSERT_NE(mdat, std::string::npos);
  EXPECT_LT(moov, mdat);
}

TEST_F(VideoTest, FractionalFrameRatesAreKeptExactly) {
  // 12.5 fps is 25/2 exactly; 29.97 is NTSC's 30000/1001. Rounding either to an integer
  // (the old int rate) makes the video play too fast or too slow: 50 frames at 13 fps
  // last 3.85 s, not 4 s; 29.97 taken as 30 changes the rate the file says it has.
  struct Case {
    double fps;
    int count, num, den;
  } cases[] = {{12.5, 50, 25, 2}, {29.97, 60, 30000, 1001}, {23.976, 48, 24000, 1001}, {0.5, 3, 1, 2}};
  for (const Case& c : cases) {
    std::string why;
    const std::string path = file("rate_" + std::to_string(c.num) + "_" + std::to_string(c.den) + ".mp4");
    ASSERT_TRUE(encode(path, 160, 120, c.fps, c.count, why)) << c.fps << ": " << why;
    const auto info = probeVideo(path, why);
    ASSERT_TRUE(info) << why;
    EXPECT_EQ(info->frames, c.count) << c.fps;
    EXPECT_EQ(info->rate_num, c.num) << c.fps;
    EXPECT_EQ(info->rate_den, c.den) << c.fps;
    const double frame_s = double(c.den) / c.num;
    EXPECT_NEAR(info->duration_s, c.count * frame_s, frame_s) << c.fps;
    EXPECT_NEAR(info->fps, double(c.num) / c.den, 1e-9) << c.fps;
  }
}

TEST_F(VideoTest, AnIntegerFrameRateStaysAnInteger) {
  std::string why;
  const std::string path = file("rate_25.mp4");
  ASSERT_TRUE(encode(path, 160, 120, 25, 10, why)) << why;
  const auto info = probeVideo(path, why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->rate_num, 25);
  EXPECT_EQ(info->rate_den, 1);
}

TEST_F(VideoTest, InvalidFrameRatesAreRefusedNamingTheRate) {
  VideoEncoder encoder;
  for (double fps : {0.0, -12.5, 1000.5, std::nan("")}) {
    std::string why;
    EXPECT_FALSE(encoder.open(file("bad_rate.mp4"), 160, 120, fps, why)) << fps;
    EXPECT_TRUE(contains(why, file("bad_rate.mp4"))) << why;
    EXPECT_TRUE(contains(why, " fps")) << why;
  }
  EXPECT_FALSE(fs::exists(file("bad_rate.mp4")));
}

TEST_F(VideoTest, OddSizesArePaddedToEvenOnes) {
  std::string why;
  const std::string path = file("odd.mp4");
  ASSERT_TRUE(encode(path, 321, 241, 30, 12, why)) << why;
  const auto info = probeVideo(path, why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->width, 322);
  EXPECT_EQ(info->height, 242);
  EXPECT_EQ(info->frames, 12);
  EXPECT_NEAR(info->fps, 30.0, 1e-6);
  EXPECT_NEAR(info->duration_s, 0.4, 0.05);
}

TEST_F(VideoTest, TheSameFramesGiveTheSameMp4Bytes) {
  std::string why;
  ASSERT_TRUE(encode(file("first.mp4"), 320, 240, 24, 30, why)) << why;
  ASSERT_TRUE(encode(file("second.mp4"), 320, 240, 24, 30, why)) << why;
  const auto first = fileBytes(file("first.mp4"));
  EXPECT_GT(first.size(), 1000u);
  EXPECT_EQ(first, fileBytes(file("second.mp4")));
}

TEST_F(VideoTest, EncoderErrorsNameTheFile) {
  std::string why;
  const std::string missing = file("no_such_dir/tour.mp4");
  VideoEncoder encoder;
  EXPECT_FALSE(encoder.open(missing, 320, 240, 24, why));
  EXPECT_TRUE(contains(why, missing)) << why;
  EXPECT_TRUE(contains(why, "No such file or directory")) << why;
  EXPECT_FALSE(fs::exists(missing));

  why.clear();
  EXPECT_FALSE(encoder.open(file("zero.mp4"), 0, 240, 24, why));
  EXPECT_TRUE(contains(why, file("zero.mp4"))) << why;
  const Image im = movingFrame(320, 240, 0);
  why.clear();
  EXPECT_FALSE(encoder.addFrame(im.bytes.data(), im.stride, why));  // not open
  EXPECT_FALSE(why.empty());
  why.clear();
  EXPECT_FALSE(encoder.finish(why));
  EXPECT_FALSE(why.empty());

  // Misuse of an open encoder, then finishing twice.
  ASSERT_TRUE(encoder.open(file("misuse.mp4"), 320, 240, 24, why)) << why;
  why.clear();
  EXPECT_FALSE(encoder.open(file("other.mp4"), 320, 240, 24, why));
  EXPECT_TRUE(contains(why, file("misuse.mp4"))) << why;
  why.clear();
  EXPECT_FALSE(encoder.addFrame(im.bytes.data(), 320, why));  // stride < 3 * width
  EXPECT_TRUE(contains(why, file("misuse.mp4"))) << why;
  ASSERT_TRUE(encoder.addFrame(im.bytes.data(), im.stride, why)) << why;
  ASSERT_TRUE(encoder.finish(why)) << why;
  EXPECT_EQ(encoder.framesWritten(), 1);
  why.clear();
  EXPECT_FALSE(encoder.finish(why));
  EXPECT_FALSE(why.empty());
  const auto info = probeVideo(file("misuse.mp4"), why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->frames, 1);
}

TEST_F(VideoTest, EncodingOntoAFullDiskFails) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full for a full-disk test";
  std::string why;
  EXPECT_FALSE(encode("/dev/full", 320, 240, 24, 48, why));
  EXPECT_TRUE(contains(why, "/dev/full")) << why;
  EXPECT_TRUE(contains(why, "No space left on device")) << why;
  EXPECT_TRUE(fs::exists("/dev/full"));
}

TEST_F(VideoTest, AnUnfinishedEncoderCleansUpInItsDestructor) {
  std::string why;
  {
    VideoEncoder encoder;
    ASSERT_TRUE(encoder.open(file("unfinished.mp4"), 320, 240, 24, why)) << why;
    for (int t = 0; t < 5; ++t) {
      const Image im = movingFrame(320, 240, t);
      ASSERT_TRUE(encoder.addFrame(im.bytes.data(), im.stride, why)) << why;
    }
    EXPECT_EQ(encoder.framesWritten(), 5);
  }  // no finish(): the file is incomplete, the destructor closes and frees everything
  EXPECT_FALSE(probeVideo(file("unfinished.mp4"), why));
}

TEST_F(VideoTest, ProbeRejectsMissingAndNonVideoFiles) {
  std::string why;
  const std::string missing = file("no_such_dir/tour.mp4");
  EXPECT_FALSE(probeVideo(missing, why));
  EXPECT_TRUE(contains(why, missing)) << why;
  EXPECT_TRUE(contains(why, "No such file or directory")) << why;

  const std::string text = file("text.mp4");
  writeBytes(text, std::vector<uint8_t>(100, 'x'));
  why.clear();
  EXPECT_FALSE(probeVideo(text, why));
  EXPECT_TRUE(contains(why, text)) << why;
}

}  // namespace
