// Load time and peak memory of a generated 1M-triangle VRML97 scene (issue 2 goal:
// <= 1 s and <= 200 MB on the 2-core CI machine), read as tourgen reads it (in a child
// process) and in process (issue 15 goal: the child process costs at most 5 % more time
// and no more peak memory in the parent).
// The scene: 4 PROTO kinds (grid meshes of 250, 500, 1000 and 2000 triangles, as
// IndexedFaceSets with per-instance colour fields), instanced in Transforms at positions
// drawn from a fixed-seed generator until the total reaches the triangle target.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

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

/// The isolation's cost, measured so that this machine's drift cancels: kRounds rounds,
/// each loading the scene once each way (the order alternating), and the median of the
/// rounds' time ratios. Peak memory per load: VmHWM reset before each (clear_refs 5).
void BM_LoadVrml1M_ChildVsInProcess(benchmark::State& state) {
  constexpr int kRounds = 21;
  long triangles = 0, instances = 0;
  const std::string path = generateScene(triangles, instances);
  std::vector<double> child_ms, here_ms, ratio;
  long child_parent_peak_kib = 0, here_peak_kib = 0;
  auto loadOnce = [&](bool in_process, long& peak_kib) {
    { std::ofstream("/proc/self/clear_refs") << "5"; }
    tourgen::LoadOptions options;
    options.in_process = in_process;
    tourgen::Diagnostics diag;
    const auto t0 = std::chrono::steady_clock::now();
    auto scene = tourgen::loadScene(path, options, diag);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!scene) std::abort();
    benchmark::DoNotOptimize(scene->positions.data());
    peak_kib = std::max(peak_kib, peakRssKiB());
    return ms;
  };
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      double c, h;
      if (r % 2 == 0) c = loadOnce(false, child_parent_peak_kib), h = loadOnce(true, here_peak_kib);
      else h = loadOnce(true, here_peak_kib), c = loadOnce(false, child_parent_peak_kib);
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
  state.counters["parent_peak_MB"] = child_parent_peak_kib / 1024.0;
  state.counters["in_process_peak_MB"] = here_peak_kib / 1024.0;
  state.counters["child_peak_MB"] = childPeakRssKiB() / 1024.0;
  state.SetLabel("seed " + std::to_string(kSeed) + ", 1M triangles, interleaved");
}
BENCHMARK(BM_LoadVrml1M_ChildVsInProcess)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
