// tourgen::video: VideoFrameReader reads back what VideoEncoder wrote (frame count, size,
// rate, order, the codec's loss as PSNR) and refuses what is not a video with a message,
// with no crash, no hang and no child process left behind. Files live in a per-process
// temporary directory.
#include <gtest/gtest.h>

#include <memory>
#include <malloc.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "test_paths.h"
#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"
#include "tourgen/video/video_reader.h"

#if defined(__SANITIZE_ADDRESS__)
#define TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_UNDER_ASAN 1
#endif
#endif

namespace fs = std::filesystem;
using namespace tourgen;

namespace {

using Next = VideoFrameReader::Next;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<uint8_t> fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// Frame `t` of the test video, packed RGB: smooth gradients (red across, green down, blue
/// a slow wave) and a 24-pixel red-on-dark square moving 4 pixels right a frame.
std::vector<uint8_t> patternFrame(int width, int height, int t) {
  std::vector<uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  const int square_x = 8 + 4 * t, square_y = height / 2 - 12;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t* p = rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
      if (x >= square_x && x < square_x + 24 && y >= square_y && y < square_y + 24) {
        p[0] = 230, p[1] = 30, p[2] = 40;
        continue;
      }
      p[0] = static_cast<uint8_t>(x * 255 / std::max(1, width - 1));
      p[1] = static_cast<uint8_t>(y * 255 / std::max(1, height - 1));
      p[2] = static_cast<uint8_t>(128 + 60 * std::sin((x + y) / 20.0));
    }
  return rgb;
}

/// patternFrame with fresh noise in every frame (seeded by `t`), so that every frame takes
/// about as many bytes in the MP4 as the first.
std::vector<uint8_t> noisyFrame(int width, int height, int t) {
  std::vector<uint8_t> rgb = patternFrame(width, height, t);
  std::mt19937 random(static_cast<unsigned>(1000 + t));
  for (uint8_t& v : rgb) v = static_cast<uint8_t>(std::clamp(int{v} + static_cast<int>(random() % 41) - 20, 0, 255));
  return rgb;
}

/// PSNR [dB] of the top-left width x height pixels of `a` (rows a_width pixels long)
/// against `b` (packed, width pixels a row), over all three channels; 99 when equal.
double psnrDb(const std::vector<uint8_t>& a, int a_width, const std::vector<uint8_t>& b, int width, int height) {
  double squared = 0;
  for (int y = 0; y < height; ++y)
    for (int i = 0; i < width * 3; ++i) {
      const int d = a[static_cast<std::size_t>(y) * a_width * 3 + i] - b[static_cast<std::size_t>(y) * width * 3 + i];
      squared += static_cast<double>(d) * d;
    }
  const double mse = squared / (3.0 * width * height);
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

class VideoReaderTest : public ::testing::Test {
 protected:
  // A folder made new for the suite (test_paths.h); only it is removed at the end.
  static std::unique_ptr<test::ScratchDir> scratch_;
  static fs::path dir_;
  static void SetUpTestSuite() {
    scratch_ = std::make_unique<test::ScratchDir>("test_video_reader");
    dir_ = scratch_->dir;
  }
  static void TearDownTestSuite() { scratch_.reset(); }
  // A hang fails the test run loudly (SIGALRM) instead of blocking ctest.
  void SetUp() override { ::alarm(120); }
  void TearDown() override { ::alarm(0); }

  static std::string file(const std::string& name) { return (dir_ / name).string(); }

  /// Encodes `count` pattern frames (noisy ones if `noisy`) at `fps`; false with `why` on
  /// failure.
  static bool encode(const std::string& path, int width, int height, double fps, int count, std::string& why,
                     bool noisy = false) {
    VideoEncoder encoder;
    if (!encoder.open(path, width, height, fps, why)) return false;
    for (int t = 0; t < count; ++t) {
      const std::vector<uint8_t> rgb = noisy ? noisyFrame(width, height, t) : patternFrame(width, height, t);
      if (!encoder.addFrame(rgb.data(), static_cast<std::size_t>(width) * 3, why)) return false;
    }
    return encoder.finish(why);
  }

  /// Reads `path` to its end (at most `limit` calls); the frames read and the last outcome.
  static Next readAll(VideoFrameReader& reader, long& frames, std::string& why, int limit = 1000) {
    std::vector<uint8_t> rgb;
    frames = 0;
    Next n = Next::Error;
    for (int i = 0; i < limit; ++i) {
      n = reader.next(rgb, why);
      if (n != Next::Frame) break;
      ++frames;
    }
    return n;
  }

  /// True when `pid` is no child of this process any more (reaped, no zombie).
  static bool reaped(int pid) {
    int status = 0;
    errno = 0;
    return ::waitpid(pid, &status, WNOHANG) == -1 && errno == ECHILD;
  }
};
std::unique_ptr<test::ScratchDir> VideoReaderTest::scratch_;
fs::path VideoReaderTest::dir_;

TEST_F(VideoReaderTest, ReadsBackEveryFrameInOrderWithinTheCodecsLoss) {
  constexpr int kWidth = 160, kHeight = 96, kFrames = 30;
  std::string why;
  const std::string path = file("moving.mp4");
  ASSERT_TRUE(encode(path, kWidth, kHeight, 25, kFrames, why)) << why;
  std::vector<std::vector<uint8_t>> sources;
  for (int t = 0; t < kFrames; ++t) sources.push_back(patternFrame(kWidth, kHeight, t));

  VideoFrameReader reader;
  ASSERT_TRUE(reader.open(path, why)) << why;
  EXPECT_GT(reader.childPid(), 0);
  EXPECT_EQ(reader.info().width, kWidth);
  EXPECT_EQ(reader.info().height, kHeight);
  EXPECT_EQ(reader.info().rate_num, 25);
  EXPECT_EQ(reader.info().rate_den, 1);
  EXPECT_DOUBLE_EQ(reader.info().fps, 25.0);
  EXPECT_EQ(reader.info().codec, "h264");

  std::vector<uint8_t> rgb;
  double min_psnr_db = 99, min_margin_db = 99;
  int k = 0;
  for (; k < kFrames + 5; ++k) {
    const Next n = reader.next(rgb, why);
    if (n != Next::Frame) {
      EXPECT_EQ(n, Next::End) << why;
      break;
    }
    ASSERT_LT(k, kFrames);
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(kWidth) * kHeight * 3);
    const double own = psnrDb(rgb, kWidth, sources[k], kWidth, kHeight);
    EXPECT_GE(own, 30.0) << "frame " << k;
    min_psnr_db = std::min(min_psnr_db, own);
    // In order: frame k is closer to source k than to the sources 3 frames away (the
    // square 12 pixels off).
    for (int other : {k - 3, k + 3}) {
      if (other < 0 || other >= kFrames) continue;
      const double off = psnrDb(rgb, kWidth, sources[other], kWidth, kHeight);
      EXPECT_GT(own, off + 3) << "frame " << k << " against source " << other;
      min_margin_db = std::min(min_margin_db, own - off);
    }
  }
  EXPECT_EQ(k, kFrames);
  EXPECT_EQ(reader.framesRead(), kFrames);
  EXPECT_EQ(reader.next(rgb, why), Next::End);  // and again
  EXPECT_EQ(reader.childPid(), -1);
  RecordProperty("min_psnr_db", std::to_string(min_psnr_db));
  RecordProperty("min_order_margin_db", std::to_string(min_margin_db));
  std::cout << "[ measured ] H.264 crf 20 round trip, 160x96, 30 frames: min PSNR " << min_psnr_db
            << " dB; own frame beats the frames 3 away by >= " << min_margin_db << " dB\n";
}

TEST_F(VideoReaderTest, OddSizesComeBackAtThePaddedEvenSizeProbeVideoReports) {
  constexpr int kWidth = 161, kHeight = 97, kFrames = 8;
  std::string why;
  const std::string path = file("odd.mp4");
  ASSERT_TRUE(encode(path, kWidth, kHeight, 25, kFrames, why)) << why;
  const auto probed = probeVideo(path, why);
  ASSERT_TRUE(probed) << why;

  VideoFrameReader reader;
  ASSERT_TRUE(reader.open(path, why)) << why;
  const int width = reader.info().width, height = reader.info().height;
  EXPECT_EQ(width, 162);
  EXPECT_EQ(height, 98);
  EXPECT_EQ(width, probed->width);
  EXPECT_EQ(height, probed->height);
  std::vector<uint8_t> rgb;
  for (int t = 0; t < kFrames; ++t) {
    ASSERT_EQ(reader.next(rgb, why), Next::Frame) << why;
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(width) * height * 3);
    EXPECT_GE(psnrDb(rgb, width, patternFrame(kWidth, kHeight, t), kWidth, kHeight), 30.0) << "frame " << t;
    // The padding repeats the last column and row (within the codec's loss).
    double column_diff = 0, row_diff = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int c = 0; c < 3; ++c)
        column_diff += std::abs(rgb[(y * width + kWidth) * 3 + c] - rgb[(y * width + kWidth - 1) * 3 + c]);
    for (int x = 0; x < kWidth; ++x)
      for (int c = 0; c < 3; ++c)
        row_diff += std::abs(rgb[(kHeight * width + x) * 3 + c] - rgb[((kHeight - 1) * width + x) * 3 + c]);
    EXPECT_LT(column_diff / (3 * kHeight), 6.0) << "frame " << t;
    EXPECT_LT(row_diff / (3 * kWidth), 6.0) << "frame " << t;
  }
  EXPECT_EQ(reader.next(rgb, why), Next::End) << why;
}

TEST_F(VideoReaderTest, RefusesFilesThatAreNoVideoWithAMessage) {
  std::string why;
  VideoFrameReader reader;

  const std::string missing = file("no_such_dir/tour.mp4");
  EXPECT_FALSE(reader.open(missing, why));
  EXPECT_TRUE(contains(why, missing)) << why;
  EXPECT_TRUE(contains(why, "No such file or directory")) << why;

  const std::string empty = file("empty.mp4");
  writeBytes(empty, {});
  why.clear();
  EXPECT_FALSE(reader.open(empty, why));
  EXPECT_TRUE(contains(why, empty)) << why;
  EXPECT_TRUE(contains(why, "empty")) << why;

  why.clear();
  EXPECT_FALSE(reader.open(dir_.string(), why));
  EXPECT_TRUE(contains(why, "directory")) << why;

  // A PNG is an image FFmpeg can decode, but no video.
  const std::string png = file("frame.png");
  const std::vector<uint8_t> pixels = patternFrame(64, 48, 0);
  ASSERT_TRUE(writePng(png, pixels.data(), 64, 48, 64 * 3, why)) << why;
  why.clear();
  EXPECT_FALSE(reader.open(png, why));
  EXPECT_TRUE(contains(why, png)) << why;
  EXPECT_TRUE(contains(why, "still image")) << why;
  // ... also under a video's name.
  fs::copy_file(png, file("frame_png.mp4"));
  why.clear();
  EXPECT_FALSE(reader.open(file("frame_png.mp4"), why));
  EXPECT_TRUE(contains(why, "still image")) << why;

  const std::string text = file("text.mp4");
  writeBytes(text, std::vector<uint8_t>(100, 'x'));
  why.clear();
  EXPECT_FALSE(reader.open(text, why));
  EXPECT_TRUE(contains(why, text)) << why;
  EXPECT_TRUE(contains(why, "not a video file FFmpeg can read")) << why;

  std::mt19937 random(12345);
  std::vector<uint8_t> noise(64 * 1024);
  for (uint8_t& b : noise) b = static_cast<uint8_t>(random());
  const std::string noisy = file("random.mp4");
  writeBytes(noisy, noise);
  why.clear();
  EXPECT_FALSE(reader.open(noisy, why));
  EXPECT_TRUE(contains(why, noisy)) << why;
  std::cout << "[ message  ] " << why << "\n";

  // After a refusal: no child, and next() says why.
  EXPECT_EQ(reader.childPid(), -1);
  std::vector<uint8_t> rgb;
  std::string again;
  EXPECT_EQ(reader.next(rgb, again), Next::Error);
  EXPECT_EQ(again, why);
}

// An MP4 cut to half its length: its index (at the front, "+faststart") lists frame data past
// the end, so the frames before the cut come back and then Error, naming the cut; never End,
// which would pass a short video off as whole. (Cut inside the first frame, open fails with
// the same message.) Noisy frames, so that the cut falls near frame 30 of 60.
TEST_F(VideoReaderTest, AnMp4CutInHalfGivesTheFramesBeforeTheCutThenAnError) {
  std::string why;
  const std::string whole = file("whole.mp4");
  ASSERT_TRUE(encode(whole, 160, 96, 25, 60, why, /*noisy=*/true)) << why;
  std::vector<uint8_t> bytes = fileBytes(whole);
  bytes.resize(bytes.size() / 2);
  const std::string cut = file("cut.mp4");
  writeBytes(cut, bytes);

  VideoFrameReader reader;
  ASSERT_TRUE(reader.open(cut, why)) << why;
  long frames = 0;
  EXPECT_EQ(readAll(reader, frames, why), Next::Error);
  EXPECT_GE(frames, 10);  // the frames before the cut, the decoder flushed
  EXPECT_LT(frames, 60);
  EXPECT_TRUE(contains(why, cut)) << why;
  EXPECT_TRUE(contains(why, "cut short")) << why;
  std::cout << "[ message  ] after " << frames << " frames: " << why << "\n";
  EXPECT_EQ(reader.childPid(), -1);
}

// Bytes overwritten in the middle of the frames: whatever the decoder makes of it (frames,
// an Error), the reader answers and the test process lives.
TEST_F(VideoReaderTest, DamagedFramesNeverTakeTheProcessDown) {
  std::string why;
  const std::string whole = file("to_damage.mp4");
  ASSERT_TRUE(encode(whole, 160, 96, 25, 30, why)) << why;
  const std::vector<uint8_t> original = fileBytes(whole);
  std::mt19937 random(777);
  for (int variant = 0; variant < 6; ++variant) {
    std::vector<uint8_t> bytes = original;
    const std::size_t from = bytes.size() * (2 + variant) / 10, count = 64u << variant;
    for (std::size_t i = from; i < std::min(bytes.size(), from + count); ++i) bytes[i] = static_cast<uint8_t>(random());
    const std::string path = file("damaged_" + std::to_string(variant) + ".mp4");
    writeBytes(path, bytes);
    VideoFrameReader reader;
    why.clear();
    if (!reader.open(path, why)) {
      EXPECT_TRUE(contains(why, path)) << why;
      std::cout << "[ outcome  ] " << count << " bytes at " << from << ": open fails: " << why << "\n";
      continue;
    }
    long frames = 0;
    const Next n = readAll(reader, frames, why);
    EXPECT_NE(n, Next::Frame) << "variant " << variant;
    std::cout << "[ outcome  ] " << count << " bytes at " << from << ": " << frames << " frames, then "
              << (n == Next::End ? "End" : "Error: " + why) << "\n";
    if (n == Next::Error) {
      EXPECT_TRUE(contains(why, path)) << why;
    }
    EXPECT_EQ(reader.childPid(), -1);
  }
}

TEST_F(VideoReaderTest, DestroyingTheReaderEarlyLeavesNoChildBehind) {
  std::string why;
  const std::string path = file("early.mp4");
  ASSERT_TRUE(encode(path, 160, 96, 25, 30, why)) << why;
  int pid = -1;
  {
    VideoFrameReader reader;
    ASSERT_TRUE(reader.open(path, why)) << why;
    std::vector<uint8_t> rgb;
    ASSERT_EQ(reader.next(rgb, why), Next::Frame) << why;
    ASSERT_EQ(reader.next(rgb, why), Next::Frame) << why;
    pid = reader.childPid();
    ASSERT_GT(pid, 0);
    EXPECT_EQ(::kill(pid, 0), 0);  // still there (decoding, or blocked on the full pipe)
  }
  EXPECT_TRUE(reaped(pid));

  // Opening another video on the same reader stops the first child too.
  VideoFrameReader reader;
  ASSERT_TRUE(reader.open(path, why)) << why;
  const int first = reader.childPid();
  ASSERT_TRUE(reader.open(path, why)) << why;
  EXPECT_TRUE(reaped(first));
  long frames = 0;
  EXPECT_EQ(readAll(reader, frames, why), Next::End) << why;
  EXPECT_EQ(frames, 30);
}

// The child killed by a signal (as if FFmpeg crashed): Error naming the signal and the frame.
// SIGABRT rather than SIGSEGV, which AddressSanitizer would catch and turn into exit status 1.
TEST_F(VideoReaderTest, AChildKilledByASignalIsReportedAsACrash) {
  std::string why;
  const std::string path = file("crash.mp4");  // 30 frames of 184 KB: more than the pipe holds
  ASSERT_TRUE(encode(path, 320, 192, 25, 30, why)) << why;
  VideoFrameReader reader;
  ASSERT_TRUE(reader.open(path, why)) << why;
  const int pid = reader.childPid();
  ASSERT_EQ(::kill(pid, SIGABRT), 0);
  long frames = 0;
  EXPECT_EQ(readAll(reader, frames, why), Next::Error);
  EXPECT_LT(frames, 30);
  EXPECT_TRUE(contains(why, path)) << why;
  EXPECT_TRUE(contains(why, "crashed (signal 6")) << why;
  EXPECT_TRUE(contains(why, "on frame " + std::to_string(frames))) << why;
  EXPECT_TRUE(reaped(pid));
}

// A child that stops sending (stopped here with SIGSTOP) is killed after the silence limit.
TEST_F(VideoReaderTest, ASilentChildIsStoppedAfterTheLimit) {
  std::string why;
  const std::string path = file("silent.mp4");  // 30 frames of 184 KB: more than the pipe holds
  ASSERT_TRUE(encode(path, 320, 192, 25, 30, why)) << why;
  VideoFrameReader reader;
  VideoReaderLimits limits;
  limits.max_silence_s = 0.5;
  ASSERT_TRUE(reader.open(path, why, limits)) << why;
  const int pid = reader.childPid();
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  long frames = 0;
  EXPECT_EQ(readAll(reader, frames, why), Next::Error);
  EXPECT_LT(frames, 30);
  EXPECT_TRUE(contains(why, "sent nothing for 0.5 s on frame " + std::to_string(frames))) << why;
  EXPECT_TRUE(reaped(pid));
}


// The child's memory bound (RLIMIT_AS, not applied under AddressSanitizer): 1 or 2 MiB of
// growth is too little to decode the frames; the reader says so (FFmpeg's own error may not)
// and the test process lives. The bound is on the growth of the address space: free space
// in the heap the child inherits from this process is not counted, so the frames are made
// larger (one RGB frame alone) than all of that free space.
TEST_F(VideoReaderTest, AChildOverItsMemoryBoundFailsWithAMessage) {
#ifdef TEST_UNDER_ASAN
  GTEST_SKIP() << "RLIMIT_AS is not applied under AddressSanitizer";
#endif
  std::string why;
  const std::string path = file("big.mp4");
  const std::size_t free_heap_bytes = mallinfo2().fordblks;
  int width = 0, height = 0;
  for (auto [w, h] : {std::pair{1280, 720}, {1920, 1080}, {3840, 2160}})
    if (static_cast<std::size_t>(w) * h * 3 > free_heap_bytes + (2u << 20)) {
      width = w, height = h;
      break;
    }
  if (width == 0) GTEST_SKIP() << "this process has " << free_heap_bytes << " bytes of free heap for the child";
  ASSERT_TRUE(encode(path, width, height, 25, 3, why)) << why;
  for (unsigned mib : {1u, 2u}) {
    VideoReaderLimits limits;
    limits.max_memory_growth_bytes = mib << 20;
    VideoFrameReader reader;
    long frames = 0;
    why.clear();
    if (reader.open(path, why, limits)) {
      EXPECT_EQ(readAll(reader, frames, why), Next::Error);
    }
    EXPECT_LT(frames, 3);
    EXPECT_TRUE(contains(why, path)) << why;
    EXPECT_TRUE(contains(why, "memory")) << why;
    std::cout << "[ message  ] " << width << "x" << height << ", free heap " << free_heap_bytes << " bytes, " << mib
              << " MiB: " << why << "\n";
    EXPECT_EQ(reader.childPid(), -1);
  }
}

}  // namespace
