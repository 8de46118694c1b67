// tourgen diff on two folders of 1,000 frames of 640 x 360 (issue 18 goal: at most 10 s on
// the 2-core CI machine, PNG decoding included), and on two MP4s as long as the demo tour's
// (3,196 frames of 640 x 360; goal at most 30 s, decoding included). The frames: a
// fixed-seed scene of 40 coloured boxes on a gradient, moving a little from frame to frame;
// B is A with one box recoloured in every tenth frame. Written once (with tourgen's PNG
// writer, compression 1 as render writes frames; the MP4s with its encoder, crf 20 as run
// writes tour.mp4), then `tourgen diff A B --quiet` is timed as a user runs it. With
// TOURGEN_DEMO_MP4=output/factory-demo/tour.mp4 (make demo's), that video against itself too.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"

namespace {

constexpr unsigned kSeed = 20261217;
constexpr int kFrames = 1000, kWidth = 640, kHeight = 360;
constexpr int kVideoFrames = 3196;  // the demo tour's, at 30 frames/s

/// The bench's own folder, made new (and removed at the end).
const std::filesystem::path& base() {
  static const std::filesystem::path b = [] {
    const auto p = std::filesystem::temp_directory_path() / ("tourgen_bench_diff_" + std::to_string(getpid()));
    if (std::filesystem::exists(p)) std::abort();
    std::filesystem::create_directories(p);
    return p;
  }();
  return b;
}

/// Frame `frame` of A (recolour false) or of B into `rgb`.
class Scene {
 public:
  Scene() {
    std::mt19937 rng(kSeed);
    struct Box {
      int x, y, w, h;
      uint8_t r, g, b;
    };
    for (int k = 0; k < 40; ++k)
      boxes_.push_back({static_cast<int>(rng() % 600), static_cast<int>(rng() % 320), 10 + static_cast<int>(rng() % 60),
                        10 + static_cast<int>(rng() % 60), static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                        static_cast<uint8_t>(rng())});
  }
  void frame(int frame, bool b_side, std::vector<uint8_t>& rgb) const {
    rgb.resize(3 * kWidth * kHeight);
    {
      for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
          uint8_t* p = &rgb[3 * (y * kWidth + x)];
          p[0] = static_cast<uint8_t>(x * 255 / kWidth), p[1] = static_cast<uint8_t>(y * 255 / kHeight), p[2] = 90;
        }
      auto draw = [&](const Box& b, bool recolour) {
        const int ox = b.x + frame % 17, oy = b.y + frame % 11;
        for (int y = oy; y < std::min(kHeight, oy + b.h); ++y)
          for (int x = ox; x < std::min(kWidth, ox + b.w); ++x) {
            uint8_t* p = &rgb[3 * (y * kWidth + x)];
            p[0] = recolour ? 255 - b.r : b.r, p[1] = b.g, p[2] = b.b;
          }
      };
      for (const Box& b : boxes_) draw(b, false);
      if (b_side && frame % 10 == 0) draw(boxes_[static_cast<std::size_t>(frame) % boxes_.size()], true);
    }
  }

 private:
  struct Box {
    int x, y, w, h;
    uint8_t r, g, b;
  };
  std::vector<Box> boxes_;
};

struct Folders {
  std::string a, b;
  double bytes = 0;
};

const Folders& folders() {
  static const Folders f = [] {
    Folders out;
    out.a = (base() / "A").string(), out.b = (base() / "B").string();
    std::filesystem::create_directories(out.a);
    std::filesystem::create_directories(out.b);
    const Scene scene;
    std::vector<uint8_t> rgb;
    for (int frame = 0; frame < kFrames; ++frame) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%06d.png", frame);
      std::string why;
      for (bool b_side : {false, true}) {
        scene.frame(frame, b_side, rgb);
        if (!tourgen::writePng((b_side ? out.b : out.a) + name, rgb.data(), kWidth, kHeight, 3 * kWidth, why)) std::abort();
      }
      out.bytes += 2.0 * static_cast<double>(std::filesystem::file_size(out.a + name));
    }
    return out;
  }();
  return f;
}

const Folders& videos() {
  static const Folders f = [] {
    tourgen::quietVideoLibraries();
    Folders out;
    out.a = (base() / "a.mp4").string(), out.b = (base() / "b.mp4").string();
    const Scene scene;
    std::vector<uint8_t> rgb;
    for (bool b_side : {false, true}) {
      tourgen::VideoEncoder video;
      std::string why;
      if (!video.open(b_side ? out.b : out.a, kWidth, kHeight, 30, why)) std::abort();
      for (int frame = 0; frame < kVideoFrames; ++frame) {
        scene.frame(frame, b_side, rgb);
        if (!video.addFrame(rgb.data(), 3 * kWidth, why)) std::abort();
      }
      if (!video.finish(why)) std::abort();
      out.bytes += static_cast<double>(std::filesystem::file_size(b_side ? out.b : out.a));
    }
    return out;
  }();
  return f;
}

void BM_DiffTwoFolders1000Frames(benchmark::State& state) {
  const Folders& f = folders();
  const std::string cmd = std::string(TOURGEN_EXE) + " diff " + f.a + " " + f.b + " --quiet";
  int status = 0;
  for (auto _ : state) status = std::system(cmd.c_str());
  // Exit 1: the recoloured frames are over the default limits, as they should be.
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 1) state.SkipWithError("tourgen diff did not report the changes");
  state.counters["frames"] = kFrames;
  state.counters["png_MB"] = f.bytes / 1048576.0;
  state.SetLabel("640x360, seed " + std::to_string(kSeed) + ", every tenth frame changed");
}
BENCHMARK(BM_DiffTwoFolders1000Frames)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_DiffTwoMp4sAsLongAsTheDemo(benchmark::State& state) {
  const Folders& f = videos();
  const std::string cmd = std::string(TOURGEN_EXE) + " diff " + f.a + " " + f.b + " --quiet";
  int status = 0;
  for (auto _ : state) status = std::system(cmd.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 1) state.SkipWithError("tourgen diff did not report the changes");
  state.counters["frames"] = kVideoFrames;
  state.counters["mp4_MB"] = f.bytes / 1048576.0;
  state.SetLabel("640x360 H.264 crf 20, seed " + std::to_string(kSeed) + ", every tenth frame changed");
}
BENCHMARK(BM_DiffTwoMp4sAsLongAsTheDemo)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_DiffTheDemoMp4AgainstItself(benchmark::State& state) {
  const char* demo = std::getenv("TOURGEN_DEMO_MP4");
  if (!demo || !std::filesystem::is_regular_file(demo)) {
    state.SkipWithError("set TOURGEN_DEMO_MP4 to make demo's output/factory-demo/tour.mp4");
    for (auto _ : state) {
    }
    return;
  }
  const std::string cmd = std::string(TOURGEN_EXE) + " diff " + demo + " " + demo + " --quiet";
  int status = 0;
  for (auto _ : state) status = std::system(cmd.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError("tourgen diff found a change in one video");
  state.SetLabel(demo);
}
BENCHMARK(BM_DiffTheDemoMp4AgainstItself)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(base());
  return 0;
}
