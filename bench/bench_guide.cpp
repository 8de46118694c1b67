// Guide planning (issue 4 goals): the demo tour <= 100 ms; 30 stops in a 1000 x 1000
// grid (100 m x 100 m at 0.1 m) <= 1 s. Layouts are built once, outside the timing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "tourgen/guide/guide.h"
#include "tourgen/layout/layout.h"
#include "tourgen/scene/load.h"
#include "tourgen/tour/tour.h"

namespace {

constexpr unsigned kSeed = 20261212;

void BM_GuideDemoTour(benchmark::State& state) {
  tourgen::Diagnostics diag;
  static auto tour = tourgen::readTourFile(TOURGEN_SOURCE_DIR "/tours/factory-demo.yaml", diag);
  static auto scene = tourgen::loadScene(tour->model, {}, diag);
  static auto layout = tourgen::buildLayout(*scene, {}, diag);
  tourgen::GuideParams gp;
  gp.radius_m = tour->guide.radius_m, gp.speed_mps = tour->guide.speed_mps;
  gp.acceleration_mps2 = tour->guide.acceleration_mps2, gp.turning_radius_m = tour->guide.turning_radius_m;
  std::vector<tourgen::GuideStop> stops;
  for (const auto& s : tour->guide.stops) stops.push_back({s.x_m, -s.z_m, s.dwell_s, std::nullopt, s.label});
  double length = 0;
  for (auto _ : state) {
    auto plan = tourgen::planGuide(layout->walk_grid, gp, tour->guide.start_x_m, -tour->guide.start_z_m, M_PI / 2, stops);
    if (plan.status != tourgen::GuideStatus::Ok) state.SkipWithError("plan failed");
    length = plan.length_m;
  }
  state.counters["length_m"] = length;
  state.counters["stops"] = static_cast<double>(stops.size());
  state.SetLabel("tours/factory-demo.yaml, 710x510 cells");
}
BENCHMARK(BM_GuideDemoTour)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_Guide30StopsIn1000x1000(benchmark::State& state) {
  // A 100 m x 100 m grid with 400 random blocked rectangles (0.5-3 m).
  tourgen::OccupancyGrid g;
  g.origin_u_m = 0, g.origin_v_m = 0, g.cell_m = 0.1, g.width = 1000, g.height = 1000;
  g.blocked.assign(1000000, 0);
  std::mt19937 rng(kSeed);
  std::uniform_int_distribution<int> pos(20, 960), size(5, 30);
  for (int b = 0; b < 400; ++b) {
    const int i0 = pos(rng), j0 = pos(rng), w = size(rng), h = size(rng);
    for (int j = j0; j < std::min(1000, j0 + h); ++j)
      for (int i = i0; i < std::min(1000, i0 + w); ++i) g.blocked[static_cast<std::size_t>(j) * 1000 + i] = 1;
  }
  for (int k = 0; k < 1000; ++k) {  // walls round the edge
    g.blocked[k] = g.blocked[999000 + k] = g.blocked[static_cast<std::size_t>(k) * 1000] = g.blocked[static_cast<std::size_t>(k) * 1000 + 999] = 1;
  }
  tourgen::GuideParams gp;
  const tourgen::ClearanceMap cm(g);
  std::uniform_real_distribution<double> U(2.0, 98.0);
  std::vector<tourgen::GuideStop> stops;
  while (stops.size() < 30) {
    const double u = U(rng), v = U(rng);
    if (cm.exactClearance(u, v, 2) >= 0.8) stops.push_back({u, v, 2.0, std::nullopt, "s"});
  }
  double length = 0;
  int status = 0;
  for (auto _ : state) {
    auto plan = tourgen::planGuide(g, gp, 50, 50, 0, stops);
    length = plan.length_m;
    status = static_cast<int>(plan.status);
  }
  state.counters["length_m"] = length;
  state.counters["status"] = status;  // 0 = ok
  state.SetLabel("seed " + std::to_string(kSeed) + ", 400 boxes, 30 stops");
}
BENCHMARK(BM_Guide30StopsIn1000x1000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
