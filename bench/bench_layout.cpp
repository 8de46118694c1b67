// Slicing 1M triangles into 1000 x 1000 grids (100 m x 100 m at 0.1 m), issue 3 goal:
// <= 1 s for both layouts together. The scene: 83,334 closed boxes (12 triangles each)
// of random size 0.2–1.5 m and height 0.3–3 m at positions from a fixed-seed generator,
// on a 100 m x 100 m floor. Also the plant-sized clearance and outlines, and the height
// columns (the 3D sight model) of the demo factory with lines of sight through them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <random>

#include "tourgen/layout/audit3d.h"
#include "tourgen/layout/clearance.h"
#include "tourgen/layout/free_space.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/polygons.h"
#include "tourgen/scene/load.h"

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

/// The demo factory (models/factory.wrl) and its layout at 0.1 m cells (the columns' frame
/// and floor), loaded once.
struct Factory {
  tourgen::Scene scene;
  tourgen::Layout layout;
};
const Factory& factory() {
  static const Factory f = [] {
    tourgen::Diagnostics diag;
    auto s = tourgen::loadScene(std::string(TOURGEN_SOURCE_DIR) + "/models/factory.wrl", {}, diag);
    if (!s) std::abort();
    auto L = tourgen::buildLayout(*s, tourgen::LayoutOptions{}, diag);
    if (!L) std::abort();
    return Factory{std::move(*s), std::move(*L)};
  }();
  return f;
}

tourgen::HeightColumns factoryColumns() {
  const Factory& f = factory();
  tourgen::Diagnostics diag;
  auto c = tourgen::buildHeightColumns(f.scene, f.layout.walk_grid, f.layout.floor_y_m, {}, diag);
  if (!c) std::abort();
  return std::move(*c);
}

/// Building the height columns of the demo factory: 0.1 m cells and levels, the default
/// ceiling (the model's top, at most 8 m above the floor).
void BM_HeightColumnsFactory(benchmark::State& state) {
  const Factory& f = factory();
  tourgen::HeightColumns c;
  for (auto _ : state) {
    c = factoryColumns();
    benchmark::DoNotOptimize(c.bits.data());
  }
  state.counters["triangles"] = static_cast<double>(f.scene.triangleCount());
  state.counters["cells"] = static_cast<double>(c.frame.width) * c.frame.height;
  state.counters["levels"] = c.levels;
  state.counters["open_above"] = c.open_above;  // 0: the 8 m bound cut the model
  state.counters["memory_MB"] = c.memoryBytes() / 1e6;
  state.counters["occupied_share"] = static_cast<double>(c.occupiedCount()) / (c.bits.size() / c.words * c.levels);
  state.SetLabel("models/factory.wrl, " + std::to_string(c.frame.width) + "x" + std::to_string(c.frame.height) +
                 " cells of 0.1 m, " + std::to_string(c.levels) + " levels of 0.1 m");
}
BENCHMARK(BM_HeightColumnsFactory)->Unit(benchmark::kMillisecond)->Iterations(3);

/// `n` lines of sight over the columns' map (fixed seed kSeed): a camera anywhere at least
/// 6 m inside the map at 1.2-4.0 m, the guide's chest (1.3 m) 1.2-6.0 m away in any direction.
void sightLines(const tourgen::HeightColumns& c, int n, std::vector<tourgen::WorldPoint>& cams,
                std::vector<tourgen::WorldPoint>& guides) {
  const tourgen::OccupancyGrid& g = c.frame;
  const double fy = c.floor_y_m;
  cams.resize(static_cast<std::size_t>(n));
  guides.resize(static_cast<std::size_t>(n));
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(g.origin_u_m + 6, g.origin_u_m + g.width * g.cell_m - 6),
      v(g.origin_v_m + 6, g.origin_v_m + g.height * g.cell_m - 6), h(1.2, 4.0), l(1.2, 6.0), a(0, 2 * M_PI);
  for (std::size_t k = 0; k < cams.size(); ++k) {
    const double cu = u(rng), cv = v(rng), len = l(rng), ang = a(rng);
    cams[k] = {cu, fy + h(rng), -cv};
    guides[k] = {cu + len * std::cos(ang), fy + 1.3, -(cv + len * std::sin(ang))};
  }
}

/// 100,000 lines of sight through the factory's columns: a camera anywhere on the map at
/// 1.2-4.0 m, the guide's chest (1.3 m) 1.2-6.0 m away in any direction (fixed seed).
void BM_HeightColumnsSightLines100k(benchmark::State& state) {
  static const tourgen::HeightColumns c = factoryColumns();
  constexpr int kQueries = 100000;
  std::vector<tourgen::WorldPoint> cams, guides;
  sightLines(c, kQueries, cams, guides);
  int clear = 0;
  for (auto _ : state) {
    clear = 0;
    for (int k = 0; k < kQueries; ++k) clear += tourgen::sightLineClear(c, cams[k], guides[k]);
    benchmark::DoNotOptimize(clear);
  }
  state.counters["queries"] = kQueries;
  state.counters["clear_share"] = static_cast<double>(clear) / kQueries;
  state.counters["per_query"] = benchmark::Counter(kQueries, benchmark::Counter::kIsIterationInvariantRate |
                                                                 benchmark::Counter::kInvert);
  state.SetLabel("seed " + std::to_string(kSeed) + ", models/factory.wrl, 0.1 m cells and levels");
}
BENCHMARK(BM_HeightColumnsSightLines100k)->Unit(benchmark::kMillisecond)->Iterations(5);

/// The exact 3D audit of the demo factory: every triangle, any height.
tourgen::TriangleAudit factoryAudit() {
  tourgen::Diagnostics diag;
  auto a = tourgen::buildTriangleAudit(factory().scene, {}, diag);
  if (!a) std::abort();
  return std::move(*a);
}

/// Building the exact 3D audit of the demo factory (AABB tree of its triangles).
void BM_TriangleAuditFactory(benchmark::State& state) {
  std::optional<tourgen::TriangleAudit> a;
  for (auto _ : state) {
    a.reset();
    a.emplace(factoryAudit());
  }
  state.counters["triangles"] = static_cast<double>(a->triangleCount());
  state.counters["degenerate"] = static_cast<double>(a->degenerateCount());
  state.counters["memory_MB"] = a->memoryBytes() / 1e6;
  state.SetLabel("models/factory.wrl, every triangle, any height");
}
BENCHMARK(BM_TriangleAuditFactory)->Unit(benchmark::kMillisecond)->Iterations(3);

/// 100,000 exact lines of sight in the factory: the same camera and guide points as
/// BM_HeightColumnsSightLines100k, checked against the triangles; columns_clear_share is
/// what the columns clear of the same lines (never more than the exact share).
void BM_TriangleAuditSightLines100k(benchmark::State& state) {
  static const tourgen::TriangleAudit a = factoryAudit();
  static const tourgen::HeightColumns c = factoryColumns();
  constexpr int kQueries = 100000;
  std::vector<tourgen::WorldPoint> cams, guides;
  sightLines(c, kQueries, cams, guides);
  int clear = 0;
  for (auto _ : state) {
    clear = 0;
    for (int k = 0; k < kQueries; ++k) clear += a.segmentClear(cams[k], guides[k]);
    benchmark::DoNotOptimize(clear);
  }
  int columns_clear = 0;
  for (int k = 0; k < kQueries; ++k) columns_clear += tourgen::sightLineClear(c, cams[k], guides[k]);
  state.counters["queries"] = kQueries;
  state.counters["triangles"] = static_cast<double>(a.triangleCount());
  state.counters["clear_share"] = static_cast<double>(clear) / kQueries;
  state.counters["columns_clear_share"] = static_cast<double>(columns_clear) / kQueries;
  state.counters["per_query"] = benchmark::Counter(kQueries, benchmark::Counter::kIsIterationInvariantRate |
                                                                 benchmark::Counter::kInvert);
  state.SetLabel("seed " + std::to_string(kSeed) +
                 ", models/factory.wrl, camera 1.2-4.0 m, chest 1.3 m, 1.2-6.0 m apart");
}
BENCHMARK(BM_TriangleAuditSightLines100k)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
