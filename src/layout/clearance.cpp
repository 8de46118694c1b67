#include "tourgen/layout/clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "tourgen/base/threads.h"

namespace tourgen {
namespace {

/// 1D squared distance transform of f (Felzenszwalb & Huttenlocher), in cell units.
void edt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  auto meet = [&](int q, int p) {  // where the parabolas of q and p intersect
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
  };
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) {  // z[0] = -inf stops it at k = 0
      --k;
      s = meet(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = (double(q) - v[k]) * (double(q) - v[k]) + f[v[k]];
  }
}

/// Runs body(first, last) on [0, n) split into one contiguous part per thread (each part's
/// work is the same as on one thread: the result does not depend on the team).
template <class Body>
void inParts(int n, int threads, const Body& body) {
  threads = std::max(1, std::min(threads, n / 64));  // small grids: one thread
  if (threads == 1) return body(0, n);
  std::vector<std::thread> team;
  for (int t = 1; t < threads; ++t) team.emplace_back([&, t] { body(n * t / threads, n * (t + 1) / threads); });
  body(0, n / threads);
  for (std::thread& th : team) th.join();
}

}  // namespace

ClearanceMap::ClearanceMap(const OccupancyGrid& g) : grid_(g) {
  const int W = g.width, H = g.height;
  const double inf = 1e20;
  std::vector<double> grid2(static_cast<std::size_t>(W) * H);
  for (std::size_t k = 0; k < grid2.size(); ++k) grid2[k] = g.blocked[k] ? 0.0 : inf;
  const int threads = workerThreads(4);
  // Columns, then rows: each 1D transform on its own, so the parts run side by side.
  inParts(W, threads, [&](int first, int last) {
    std::vector<double> f(H), d(H), z(H + 1);
    std::vector<int> v(H);
    for (int i = first; i < last; ++i) {
      for (int j = 0; j < H; ++j) f[j] = grid2[static_cast<std::size_t>(j) * W + i];
      edt1d(f, d, v, z);
      for (int j = 0; j < H; ++j) grid2[static_cast<std::size_t>(j) * W + i] = d[j];
    }
  });
  dist_m_.resize(grid2.size());
  inParts(H, threads, [&](int first, int last) {
    std::vector<double> f(W), d(W), z(W + 1);
    std::vector<int> v(W);
    for (int j = first; j < last; ++j) {
      double* row = grid2.data() + static_cast<std::size_t>(j) * W;
      std::copy(row, row + W, f.begin());
      edt1d(f, d, v, z);
      float* out = dist_m_.data() + static_cast<std::size_t>(j) * W;
      for (int i = 0; i < W; ++i) out[i] = static_cast<float>(d[i] >= inf * 0.5 ? 1e9 : std::sqrt(d[i]) * g.cell_m);
    }
  });
}

double ClearanceMap::exactClearance(double u, double v, double limit) const {
  const OccupancyGrid& g = grid_;
  const double c = g.cell_m;
  // The map's edges.
  double best = std::min({u - g.origin_u_m, g.origin_u_m + g.width * c - u, v - g.origin_v_m,
                          g.origin_v_m + g.height * c - v, limit});
  if (best <= 0) return 0;
  const int i0 = std::max(0, g.cellU(u - best)), i1 = std::min(g.width - 1, g.cellU(u + best));
  const int j0 = std::max(0, g.cellV(v - best)), j1 = std::min(g.height - 1, g.cellV(v + best));
  for (int j = j0; j <= j1; ++j) {
    const double y0 = g.origin_v_m + j * c;
    const double dy = v < y0 ? y0 - v : (v > y0 + c ? v - y0 - c : 0.0);
    if (dy >= best) continue;
    const uint8_t* row = g.blocked.data() + static_cast<std::size_t>(j) * g.width;
    for (int i = i0; i <= i1; ++i) {
      if (!row[i]) continue;
      const double x0 = g.origin_u_m + i * c;
      const double dx = u < x0 ? x0 - u : (u > x0 + c ? u - x0 - c : 0.0);
      const double dd = std::sqrt(dx * dx + dy * dy);
      if (dd < best) best = dd;
    }
  }
  return best;
}

}  // namespace tourgen
