// Slicing 1M triangles into 1000 x 1000 grids (100 m x 100 m at 0.1 m), issue 3 goal:
// <= 1 s for both layouts together. The scene: 83,334 closed boxes (12 triangles each)
// of random size 0.2–1.5 m and height 0.3–3 m at positions from a fixed-seed generator,
// on a 100 m x 100 m floor.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "tourgen/layout/clearance.h"
#include "tourgen/layout/free_space.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/polygons.h"

namespace {

constexpr unsigned kSeed = 20261212;

void addQuad(tourgen::Scene& s, uint32_t o, const float* a, const float* b, const float* c, const float* d) {
  const float* v[6] = {a, b, c, a, c, d};
  for (const float* p : v) s.positions.insert(s.positions.end(), p, p + 3);
  for (int k = 0; k < 6; ++k) s.normals.insert(s.normals.end(), {0, 1, 0});
  s.object_ids.insert(s.object_ids.end(), 2, o);
  s.material_ids.insert(s.material_ids.end(), 2, 0);
}

tourgen::Scene makeScene(std::size_t boxes) {
  tourgen::Scene s;
  s.source_path = "bench";
  s.materials.push_back({});
  s.objects.push_back({"Floor"});
  const float f0[3] = {0, 0, 0}, f1[3] = {0, 0, 100}, f2[3] = {100, 0, 100}, f3[3] = {100, 0, 0};
  addQuad(s, 0, f0, f1, f2, f3);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<float> pos(0.5f, 98.0f), size(0.2f, 1.5f), height(0.3f, 3.0f);
  for (std::size_t b = 0; b < boxes; ++b) {
    const uint32_t o = static_cast<uint32_t>(s.objects.size());
    s.objects.push_back({"Box"});
    const float x0 = pos(rng), z0 = pos(rng), x1 = x0 + size(rng), z1 = z0 + size(rng), y1 = height(rng);
    const float p[8][3] = {{x0, 0, z0}, {x1, 0, z0}, {x1, 0, z1}, {x0, 0, z1},
                           {x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}};
    addQuad(s, o, p[4], p[7], p[6], p[5]);
    addQuad(s, o, p[0], p[1], p[2], p[3]);
    addQuad(s, o, p[3], p[2], p[6], p[7]);
    addQuad(s, o, p[1], p[0], p[4], p[5]);
    addQuad(s, o, p[2], p[1], p[5], p[6]);
    addQuad(s, o, p[0], p[3], p[7], p[4]);
  }
  return s;
}

const tourgen::Scene& scene() {
  static const tourgen::Scene s = makeScene(83334);
  return s;
}

tourgen::OccupancyGrid grid() {
  tourgen::OccupancyGrid g;
  g.origin_u_m = 0, g.origin_v_m = -100, g.cell_m = 0.1, g.width = 1000, g.height = 1000;
  g.blocked.assign(1000000, 0);
  return g;
}

/// The rasterisation of both bands alone (the goal).
void BM_RasterizeBothBands1M(benchmark::State& state) {
  const tourgen::Scene& s = scene();
  for (auto _ : state) {
    tourgen::OccupancyGrid walk = grid(), sight = grid();
    tourgen::rasterizeBand(s, 0.1, 2.0, walk);
    tourgen::rasterizeBand(s, 1.25, 1.75, sight);
    benchmark::DoNotOptimize(walk.blocked.data());
    benchmark::DoNotOptimize(sight.blocked.data());
  }
  state.counters["triangles"] = static_cast<double>(s.triangleCount());
  state.SetLabel("seed " + std::to_string(kSeed) + ", 1000x1000 cells of 0.1 m");
}
BENCHMARK(BM_RasterizeBothBands1M)->Unit(benchmark::kMillisecond)->Iterations(5);

/// Everything `tourgen slice` computes: floor, both bands, solid fill, components, polygons.
void BM_BuildLayout1M(benchmark::State& state) {
  const tourgen::Scene& s = scene();
  tourgen::LayoutOptions o;
  o.margin_m = 0;
  double slice = 0, polys = 0, comps = 0;
  std::size_t walk_blocked = 0;
  for (auto _ : state) {
    tourgen::Diagnostics diag;
    auto L = tourgen::buildLayout(s, o, diag);
    if (!L) {
      state.SkipWithError("buildLayout failed");
      return;
    }
    slice = L->slice_s, polys = L->polygons_s, comps = L->components_s;
    walk_blocked = L->walk_grid.blockedCount();
  }
  state.counters["slice_and_fill_s"] = slice;
  state.counters["polygons_s"] = polys;
  state.counters["components_s"] = comps;
  state.counters["walk_blocked_share"] = walk_blocked / 1e6;
  state.SetLabel("seed " + std::to_string(kSeed));
}
BENCHMARK(BM_BuildLayout1M)->Unit(benchmark::kMillisecond)->Iterations(3);

/// A plant-sized layout (issue 21): 7,040 x 7,040 cells of 0.1 m, rectangles of 1.5-9 m in
/// 30 x 30 m blocks with 6 m aisles (like tools/bench/make_plant.py's plant, ~30 % blocked).
const tourgen::OccupancyGrid& plantGrid() {
  static const tourgen::OccupancyGrid g = [] {
    tourgen::OccupancyGrid p;
    p.cell_m = 0.1, p.width = p.height = 7040, p.origin_u_m = -352, p.origin_v_m = -352;
    p.blocked.assign(static_cast<std::size_t>(p.width) * p.height, 0);
    std::mt19937 rng(kSeed);
    std::uniform_int_distribution<int> side(15, 90), offset(0, 240);
    for (int bj = 0; bj + 300 <= p.height; bj += 360)
      for (int bi = 0; bi + 300 <= p.width; bi += 360)
        for (int k = 0; k < 7; ++k) {
          const int i0 = bi + offset(rng), j0 = bj + offset(rng), w = side(rng), h = side(rng);
          for (int j = j0; j < std::min(bj + 300, j0 + h); ++j)
            for (int i = i0; i < std::min(bi + 300, i0 + w); ++i) p.blocked[static_cast<std::size_t>(j) * p.width + i] = 1;
        }
    return p;
  }();
  return g;
}

/// The clearance map (the guide's and the camera's distance transform) of the plant grid,
/// on 1, 2 and 4 threads.
void BM_ClearanceMapPlant(benchmark::State& state) {
  const tourgen::OccupancyGrid& g = plantGrid();
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    tourgen::ClearanceMap cm(g, threads);
    benchmark::DoNotOptimize(cm.centreDistance(100, 100));
  }
  state.counters["cells"] = static_cast<double>(g.blocked.size());
  state.counters["blocked_share"] = static_cast<double>(g.blockedCount()) / g.blocked.size();
  state.SetLabel("seed " + std::to_string(kSeed) + ", 7040x7040 cells, " + std::to_string(threads) + " threads");
}
BENCHMARK(BM_ClearanceMapPlant)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Free-space components and the outline tracing of the plant grid (on rows' runs).
void BM_ComponentsAndOutlinesPlant(benchmark::State& state) {
  const tourgen::OccupancyGrid& g = plantGrid();
  std::size_t comps = 0, polys = 0;
  for (auto _ : state) {
    comps = tourgen::analyseFreeSpace(g).components.size();
    polys = tourgen::traceBlockedRegions(g).size();
  }
  state.counters["components"] = static_cast<double>(comps);
  state.counters["polygons"] = static_cast<double>(polys);
  state.SetLabel("seed " + std::to_string(kSeed) + ", 7040x7040 cells");
}
BENCHMARK(BM_ComponentsAndOutlinesPlant)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
