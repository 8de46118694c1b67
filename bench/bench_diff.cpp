// tourgen diff on two folders of 1,000 frames of 640 x 360 (issue 18 goal: at most 10 s on
// the 2-core CI machine, PNG decoding included). The frames: a fixed-seed scene of 40
// coloured boxes on a gradient, moving a little from frame to frame; B is A with one box
// recoloured in every tenth frame. Written once (with tourgen's PNG writer, compression 1 as
// render writes frames), then `tourgen diff A B --quiet` is timed as a user runs it.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tourgen/video/png_io.h"

namespace {

constexpr unsigned kSeed = 20261217;
constexpr int kFrames = 1000, kWidth = 640, kHeight = 360;

struct Folders {
  std::string a, b;
  double bytes = 0;
};

const Folders& folders() {
  static const Folders f = [] {
    Folders out;
    const auto base = std::filesystem::temp_directory_path() / ("tourgen_bench_diff_" + std::to_string(getpid()));
    if (std::filesystem::exists(base)) std::abort();  // a folder of its own, made new (and removed at the end)
    out.a = (base / "A").string(), out.b = (base / "B").string();
    std::filesystem::create_directories(out.a);
    std::filesystem::create_directories(out.b);
    std::mt19937 rng(kSeed);
    struct Box {
      int x, y, w, h;
      uint8_t r, g, b;
    };
    std::vector<Box> boxes;
    for (int k = 0; k < 40; ++k)
      boxes.push_back({static_cast<int>(rng() % 600), static_cast<int>(rng() % 320), 10 + static_cast<int>(rng() % 60),
                       10 + static_cast<int>(rng() % 60), static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                       static_cast<uint8_t>(rng())});
    std::vector<uint8_t> rgb(3 * kWidth * kHeight);
    for (int frame = 0; frame < kFrames; ++frame) {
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
      for (const Box& b : boxes) draw(b, false);
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%06d.png", frame);
      std::string why;
      if (!tourgen::writePng(out.a + name, rgb.data(), kWidth, kHeight, 3 * kWidth, why)) std::abort();
      if (frame % 10 == 0) draw(boxes[frame % boxes.size()], true);
      if (!tourgen::writePng(out.b + name, rgb.data(), kWidth, kHeight, 3 * kWidth, why)) std::abort();
      out.bytes += 2.0 * static_cast<double>(std::filesystem::file_size(out.a + name));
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

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(std::filesystem::path(folders().a).parent_path());
  return 0;
}
