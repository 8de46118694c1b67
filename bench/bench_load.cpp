// Load time and peak memory of a generated 1M-triangle VRML97 scene (issue 2 goal:
// <= 1 s and <= 200 MB on the 2-core CI machine), read as tourgen reads it (in a child
// process) and in process (issue 15 goal: the child process costs at most 5 % more time
// and no more peak memory in the parent).
// The scene: 4 PROTO kinds (grid meshes of 250, 500, 1000 and 2000 triangles, as
// IndexedFaceSets with per-instance colour fields), instanced in Transforms at positions
// drawn from a fixed-seed generator until the total reaches the triangle target.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tourgen/scene/load.h"

namespace {

constexpr unsigned kSeed = 20261212;
constexpr long kTargetTriangles = 1000000;

struct Kind {
  const char* name;
  int nx, nz;  // grid quads; triangles = 2 nx nz
};
constexpr Kind kKinds[] = {{"PanelS", 25, 5}, {"PanelM", 25, 10}, {"PanelL", 25, 20}, {"PanelXL", 40, 25}};

void writeProto(std::FILE* f, const Kind& k) {
  std::fprintf(f, "PROTO %s [ field SFColor colour 0.6 0.6 0.6 ] {\n  Shape {\n", k.name);
  std::fprintf(f, "    appearance Appearance { material Material { diffuseColor IS colour } }\n");
  std::fprintf(f, "    geometry IndexedFaceSet {\n      coord Coordinate { point [\n");
  for (int j = 0; j <= k.nz; ++j)
    for (int i = 0; i <= k.nx; ++i)
      std::fprintf(f, "%g %g %g,\n", i * 0.1, 0.05 * ((i + j) % 3), j * 0.1);
  std::fprintf(f, "      ] }\n      coordIndex [\n");
  const int row = k.nx + 1;
  for (int j = 0; j < k.nz; ++j)
    for (int i = 0; i < k.nx; ++i) {
      const int a = j * row + i;
      std::fprintf(f, "%d %d %d -1 %d %d %d -1\n", a, a + row, a + 1, a + 1, a + row, a + row + 1);
    }
  std::fprintf(f, "      ]\n    }\n  }\n}\n");
}

/// Writes the scene once; returns its path and sets the triangle and instance counts.
std::string generateScene(long& triangles, long& instances) {
  const auto path = std::filesystem::temp_directory_path() / "tourgen_bench_1M.wrl";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) std::abort();
  std::fprintf(f, "#VRML V2.0 utf8\n# tourgen bench_load scene, seed %u\n", kSeed);
  for (const Kind& k : kKinds) writeProto(f, k);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), col(0.1, 0.9);
  std::uniform_int_distribution<int> kind(0, 3);
  triangles = 0;
  instances = 0;
  while (triangles < kTargetTriangles) {
    const Kind& k = kKinds[kind(rng)];
    std::fprintf(f, "DEF Part_%ld Transform { translation %.3f 0 %.3f children %s { colour %.2f %.2f %.2f } }\n",
                 instances, pos(rng), pos(rng), k.name, col(rng), col(rng), col(rng));
    triangles += 2L * k.nx * k.nz;
    ++instances;
  }
  std::fclose(f);
  return path.string();
}

long peakRssKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

long childPeakRssKiB() {
  rusage ru{};
  return getrusage(RUSAGE_CHILDREN, &ru) == 0 ? ru.ru_maxrss : -1;
}

/// Arg 0: as tourgen loads (in a child process, issue 15); arg 1: in this process.
/// The child-process case runs first, so its peak_rss_MB is the parent's own peak.
void BM_LoadVrml1M(benchmark::State& state) {
  static long triangles = 0, instances = 0;
  static const std::string path = generateScene(triangles, instances);
  tourgen::LoadOptions options;
  options.in_process = state.range(0) == 1;
  std::size_t loaded = 0;
  for (auto _ : state) {
    tourgen::Diagnostics diag;
    auto scene = tourgen::loadScene(path, options, diag);
    if (!scene) {
      state.SkipWithError("load failed");
      return;
    }
    loaded = scene->triangleCount();
    benchmark::DoNotOptimize(scene->positions.data());
  }
  state.counters["triangles"] = static_cast<double>(loaded);
  state.counters["instances"] = static_cast<double>(instances);
  state.counters["peak_rss_MB"] = peakRssKiB() / 1024.0;
  if (!options.in_process) state.counters["child_peak_rss_MB"] = childPeakRssKiB() / 1024.0;
  state.counters["file_MB"] = std::filesystem::file_size(path) / 1048576.0;
  state.SetLabel(std::string(options.in_process ? "in process" : "child process") + ", seed " +
                 std::to_string(kSeed) + ", 4 PROTO kinds");
}
BENCHMARK(BM_LoadVrml1M)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);

/// `bench_load --one-load child|here PATH`: one load in a fresh process, as tourgen loads
/// (once per run, on a cold heap); prints "ms peak_kib".
int oneLoad(const std::string& mode, const std::string& path) {
  tourgen::LoadOptions options;
  options.in_process = mode == "here";
  tourgen::Diagnostics diag;
  const auto t0 = std::chrono::steady_clock::now();
  auto scene = tourgen::loadScene(path, options, diag);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!scene) return 1;
  benchmark::DoNotOptimize(scene->positions.data());
  std::printf("%.3f %ld\n", ms, peakRssKiB());
  return 0;
}

/// The isolation's cost as a user meets it: kRounds rounds, each loading the scene once
/// each way in a fresh process (the order alternating, so this machine's drift cancels),
/// and the median of the rounds' time ratios; peaks are the loading process's VmHWM.
void BM_LoadVrml1M_ChildVsInProcess(benchmark::State& state) {
  constexpr int kRounds = 21;
  long triangles = 0, instances = 0;
  const std::string path = generateScene(triangles, instances);
  std::vector<double> child_ms, here_ms, ratio, child_peak, here_peak;
  auto loadOnce = [&](const char* mode, std::vector<double>& peaks) {
    const std::string cmd = "/proc/" + std::to_string(getpid()) + "/exe --one-load " + mode + " " + path;
    std::FILE* p = popen(cmd.c_str(), "r");
    double ms = -1, kib = -1;
    if (!p || std::fscanf(p, "%lf %lf", &ms, &kib) != 2) std::abort();
    pclose(p);
    peaks.push_back(kib / 1024.0);
    return ms;
  };
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      double c, h;
      if (r % 2 == 0) c = loadOnce("child", child_peak), h = loadOnce("here", here_peak);
      else h = loadOnce("here", here_peak), c = loadOnce("child", child_peak);
      child_ms.push_back(c), here_ms.push_back(h), ratio.push_back(c / h);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["rounds"] = kRounds;
  state.counters["child_ms_median"] = median(child_ms);
  state.counters["in_process_ms_median"] = median(here_ms);
  state.counters["overhead_pct_median"] = 100.0 * (median(ratio) - 1.0);
  state.counters["parent_peak_MB_median"] = median(child_peak);
  state.counters["in_process_peak_MB_median"] = median(here_peak);
  state.SetLabel("seed " + std::to_string(kSeed) + ", 1M triangles, fresh process per load");
}
BENCHMARK(BM_LoadVrml1M_ChildVsInProcess)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--one-load") return oneLoad(argv[2], argv[3]);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
