// The observer at scale (issue 5 goals): a 1024 x 1024 workspace (0.1 m cells, 400
// random boxes, seed 20261212); the distance map with 120 bins (<= 2 s, <= 256 MB);
// a CT'' of ~100 M cells, 3000 steps x 201 distances x 171 angles (optimal <= 3 s,
// best-first <= 0.5 s, <= 1 GB). The target circles the middle of the map. The planners
// run as `tourgen plan` runs them: on a SightIndex with a 120-bin distance map, built
// once beforehand (its build is timed by the first benchmark). Each planner runs with both
// f4 modes (argument 0: the paper's, in the guide's frame; 1: the world displacement).
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <random>

#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"

namespace {

constexpr unsigned kSeed = 20261212;

const tourgen::OccupancyGrid& workspace() {
  static tourgen::OccupancyGrid g = [] {
    tourgen::OccupancyGrid w;
    w.cell_m = 0.1, w.width = 1024, w.height = 1024;
    w.blocked.assign(1024u * 1024u, 0);
    std::mt19937 rng(kSeed);
    std::uniform_int_distribution<int> pos(10, 1000), size(5, 30);
    for (int b = 0; b < 400; ++b) {
      const int i0 = pos(rng), j0 = pos(rng), wi = size(rng), hi = size(rng);
      // keep the target's ring (radius 30 m round the centre, +-12 m) clear
      const double du = (i0 - 512) * 0.1, dv = (j0 - 512) * 0.1;
      if (std::fabs(std::hypot(du, dv) - 30.0) < 12.0) continue;
      for (int j = j0; j < std::min(1024, j0 + hi); ++j)
        for (int i = i0; i < std::min(1024, i0 + wi); ++i) w.blocked[static_cast<std::size_t>(j) * 1024 + i] = 1;
    }
    return w;
  }();
  return g;
}

std::vector<tourgen::TargetState> target(int steps) {
  std::vector<tourgen::TargetState> t;
  for (int k = 0; k < steps; ++k) {  // 1.2 m/s round a circle of 30 m
    const double a = 1.2 * 0.1 * k / 30.0;
    t.push_back({51.2 + 30 * std::cos(a), 51.2 + 30 * std::sin(a), a + M_PI / 2});
  }
  return t;
}

tourgen::ObserverParams params() {
  tourgen::ObserverParams p;
  p.l_min_m = 1.0, p.l_max_m = 11.0, p.l_step_m = 0.05;                     // 201 distances
  p.alpha_range_rad = 110 * M_PI / 180, p.alpha_step_rad = 1.3 * M_PI / 180;  // 169 angles
  p.v_max_mps = 2.0, p.dt_s = 0.1, p.camera_radius_m = 0.2, p.start_l_m = 3.0;
  return p;
}

long peakRssMB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6) / 1024;
  return -1;
}

/// The index the planners use, with a distance map covering l_max, built once.
const tourgen::SightIndex& sightIndex() {
  static tourgen::DistanceMap dm(workspace(), 120, params().l_max_m);
  static tourgen::SightIndex index(workspace(), params().camera_radius_m, &dm);
  return index;
}

void BM_DistanceMap1024x1024x120(benchmark::State& state) {
  for (auto _ : state) {
    tourgen::DistanceMap dm(workspace(), 120, 6.0);
    state.counters["MB"] = dm.bytes() / 1048576.0;
  }
  state.counters["peak_rss_MB"] = peakRssMB();
}
BENCHMARK(BM_DistanceMap1024x1024x120)->Unit(benchmark::kMillisecond)->Iterations(1);

tourgen::ObserverParams paramsFor(const benchmark::State& state) {
  tourgen::ObserverParams p = params();
  p.f4 = state.range(0) ? tourgen::F4Mode::World : tourgen::F4Mode::Paper;
  return p;
}

const char* f4Name(const benchmark::State& state) { return state.range(0) ? "f4 world" : "f4 paper"; }

void BM_Optimal100M(benchmark::State& state) {
  const auto t = target(3000);
  const auto p = paramsFor(state);
  const tourgen::CTSpace ct = tourgen::makeCTSpace(3000, p);
  sightIndex();
  for (auto _ : state) {
    auto plan = tourgen::planOptimal(sightIndex(), t, p, {});
    state.counters["found"] = plan.found;
    state.counters["legal_cells_reached"] = static_cast<double>(plan.cells_visited);
    state.counters["threads"] = plan.threads;
    state.counters["exact_rays"] = static_cast<double>(plan.exact_los_tests);
  }
  state.counters["ct_cells"] = static_cast<double>(ct.size());
  state.counters["peak_rss_MB"] = peakRssMB();
  state.SetLabel(std::to_string(ct.steps) + " x " + std::to_string(ct.n_l) + " x " + std::to_string(ct.n_alpha) + ", " +
                 f4Name(state));
}
BENCHMARK(BM_Optimal100M)->Unit(benchmark::kMillisecond)->Iterations(1)->Arg(0)->Arg(1);

void BM_BestFirst100M(benchmark::State& state) {
  const auto t = target(3000);
  const auto p = paramsFor(state);
  sightIndex();
  for (auto _ : state) {
    auto plan = tourgen::planBestFirst(sightIndex(), t, p, {});
    state.counters["found"] = plan.found;
    state.counters["cells_visited"] = static_cast<double>(plan.cells_visited);
  }
  state.counters["peak_rss_MB"] = peakRssMB();
  state.SetLabel(f4Name(state));
}
BENCHMARK(BM_BestFirst100M)->Unit(benchmark::kMillisecond)->Iterations(1)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
