// Load time and peak memory of a generated 1M-triangle VRML97 scene (issue 2 goal:
// <= 1 s and <= 200 MB on the 2-core CI machine).
// The scene: 4 PROTO kinds (grid meshes of 250, 500, 1000 and 2000 triangles, as
// IndexedFaceSets with per-instance colour fields), instanced in Transforms at positions
// drawn from a fixed-seed generator until the total reaches the triangle target.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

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

void BM_LoadVrml1M(benchmark::State& state) {
  static long triangles = 0, instances = 0;
  static const std::string path = generateScene(triangles, instances);
  std::size_t loaded = 0;
  for (auto _ : state) {
    tourgen::Diagnostics diag;
    auto scene = tourgen::loadScene(path, {}, diag);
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
  state.counters["file_MB"] = std::filesystem::file_size(path) / 1048576.0;
  state.SetLabel("seed " + std::to_string(kSeed) + ", 4 PROTO kinds");
}
BENCHMARK(BM_LoadVrml1M)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
