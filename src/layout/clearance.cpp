#include "tourgen/layout/clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

/// Columns of the transform: of a binary grid, the 1D transform is the distance to the
/// nearest blocked cell of the column, found by a pass down and one up the rows; each
/// thread takes a stretch of every row (contiguous memory). kNone: none in the column. T is
/// 16 bits for grids up to 65,534 rows (all layouts: kMaxGridCells), 32 beyond.
template <class T>
void columnDistances(const OccupancyGrid& g, int threads, std::vector<T>& col) {
  constexpr T kNone = std::numeric_limits<T>::max();
  const int W = g.width, H = g.height;
  col.resize(static_cast<std::size_t>(W) * H);
  inParts(W, threads, 64, [&](int, int i0, int i1) {
    for (int j = 0; j < H; ++j) {
      const uint8_t* b = g.blocked.data() + static_cast<std::size_t>(j) * W;
      T* c = col.data() + static_cast<std::size_t>(j) * W;
      const T* below = j > 0 ? c - W : nullptr;
      for (int i = i0; i < i1; ++i) c[i] = b[i] ? T{0} : (below && below[i] != kNone ? T(below[i] + 1) : kNone);
    }
    for (int j = H - 2; j >= 0; --j) {
      T* c = col.data() + static_cast<std::size_t>(j) * W;
      const T* above = c + W;
      for (int i = i0; i < i1; ++i)
        if (above[i] != kNone && (c[i] == kNone || above[i] + 1 < c[i])) c[i] = T(above[i] + 1);
    }
  });
}

/// Rows: the squared column distances through Felzenszwalb & Huttenlocher's 1D transform.
template <class T>
void rowTransforms(const OccupancyGrid& g, int threads, const std::vector<T>& col, std::vector<float>& dist_m) {
  constexpr T kNone = std::numeric_limits<T>::max();
  const int W = g.width, H = g.height;
  const double inf = 1e20;
  dist_m.resize(col.size());
  inParts(H, threads, 64, [&](int, int first, int last) {
    std::vector<double> f(W), d(W), z(W + 1);
    std::vector<int> v(W);
    for (int j = first; j < last; ++j) {
      const T* c = col.data() + static_cast<std::size_t>(j) * W;
      for (int i = 0; i < W; ++i) f[i] = c[i] == kNone ? inf : double(c[i]) * c[i];
      edt1d(f, d, v, z);
      float* out = dist_m.data() + static_cast<std::size_t>(j) * W;
      for (int i = 0; i < W; ++i) out[i] = static_cast<float>(d[i] >= inf * 0.5 ? 1e9 : std::sqrt(d[i]) * g.cell_m);
    }
  });
}

}  // namespace

ClearanceMap::ClearanceMap(const OccupancyGrid& g, int threads_wanted) : grid_(g) {
  const int threads = threads_wanted > 0 ? threads_wanted : workerThreads(4);
  if (g.height < 65535) {
    std::vector<uint16_t> col;
    columnDistances(g, threads, col);
    rowTransforms(g, threads, col, dist_m_);
  } else {
    std::vector<int32_t> col;
    columnDistances(g, threads, col);
    rowTransforms(g, threads, col, dist_m_);
  }
}

double ClearanceMap::exactClearance(double u, double v, double limit) const {
  return tourgen::exactClearance(grid_, u, v, limit);
}

double exactClearance(const OccupancyGrid& g, double u, double v, double limit) {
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
