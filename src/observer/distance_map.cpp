#include "tourgen/observer/distance_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace tourgen {

DistanceMap::DistanceMap(const OccupancyGrid& g, int bins, double max_range_m) : g_(g), bins_(std::max(8, bins)) {
  const auto t0 = std::chrono::steady_clock::now();
  const ClearanceMap cm(g);
  const double c = g.cell_m;
  const double half = M_PI / bins_;  // half the bin's width
  const double widen = std::tan(half), base = c / std::sqrt(2.0);
  const double range = std::min(max_range_m, 255.0 * c);
  const double eps = 1e-3 * c;
  dm_.assign(static_cast<std::size_t>(g.width) * g.height * bins_, 0);
  // A lower bound of the clearance of any point of the map: the distance transform of
  // its cell's centre, minus the cell's diagonal (the exact value can only be larger).
  auto clearanceLow = [&](double u, double v) {
    const int i = g.cellU(u), j = g.cellV(v);
    if (!g.inside(i, j)) return 0.0;
    return std::max(0.0, cm.centreDistance(i, j) - c * std::sqrt(2.0));
  };
  std::vector<double> cs(bins_), sn(bins_);
  for (int b = 0; b < bins_; ++b) cs[b] = std::cos(2 * M_PI * b / bins_), sn[b] = std::sin(2 * M_PI * b / bins_);
  auto rows = [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < g.width; ++i) {
        if (g.isBlocked(i, j)) continue;
        const double u0 = g.centreU(i), v0 = g.centreV(j);
        uint8_t* out = dm_.data() + (static_cast<std::size_t>(j) * g.width + i) * bins_;
        for (int b = 0; b < bins_; ++b) {
          double t = 0;
          for (int iter = 0; iter < 4096 && t < range; ++iter) {
            const double gap = clearanceLow(u0 + t * cs[b], v0 + t * sn[b]) - (base + t * widen) - eps;
            if (gap <= 0) break;
            t += std::max(gap / (1 + widen), 0.0);
            if (gap < 0.25 * c) break;  // close enough: stop rather than creep
          }
          // The invariant holds up to t; keep whole cells below it.
          out[b] = static_cast<uint8_t>(std::clamp(std::floor(std::min(t, range) / c), 0.0, 255.0));
        }
      }
  };
  const int threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w)
    pool.emplace_back(rows, g.height * w / threads, g.height * (w + 1) / threads);
  for (std::thread& th : pool) th.join();
  build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double DistanceMap::freeDistance(double u, double v, double angle) const {
  const int i = g_.cellU(u), j = g_.cellV(v);
  if (!g_.inside(i, j)) return 0;
  double a = std::fmod(angle, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  const int b = static_cast<int>(std::lround(a / (2 * M_PI) * bins_)) % bins_;
  return dm_[(static_cast<std::size_t>(j) * g_.width + i) * bins_ + b] * g_.cell_m;
}

bool DistanceMap::certainlyClear(double u0, double v0, double u1, double v1) const {
  const double len = std::hypot(u1 - u0, v1 - v0);
  return len <= freeDistance(u0, v0, std::atan2(v1 - v0, u1 - u0));
}

}  // namespace tourgen
