// The cells a ray from the guide crosses, kept per CT'' (step, angle) (sight_profiles.h).
#include "sight_profiles.h"

#include <algorithm>
#include <cmath>

namespace tourgen {
namespace {

constexpr double kRangeSlack_m = 1e-6;

float down(double x) { return std::nextafter(static_cast<float>(x), -INFINITY); }
float up(double x) { return std::nextafter(static_cast<float>(x), INFINITY); }

/// Cells [lo, hi] whose closed strips hold [a, b] (a point on a line touches both).
void strips(double a, double b, int& lo, int& hi) {
  lo = static_cast<int>(std::floor(a)), hi = static_cast<int>(std::floor(b));
  if (a == std::floor(a)) --lo;
}

}  // namespace

SightProfiles::SightProfiles(const HeightColumns& columns, std::size_t slots)
    : c_(columns), start_(slots, -1), count_(slots, 0), edge_(slots, 0) {}

void SightProfiles::build(std::size_t q, double u0, double v0, double du, double dv, double reach) {
  const OccupancyGrid& g = c_.frame;
  const double c = g.cell_m, U0 = g.origin_u_m, V0 = g.origin_v_m, U1 = U0 + g.width * c, V1 = V0 + g.height * c;
  start_[q] = static_cast<int64_t>(cells_.size());
  count_[q] = 0;
  edge_[q] = 0;
  if (!(u0 > U0 && u0 < U1 && v0 > V0 && v0 < V1)) return;  // the guide off the grid: nothing is clear
  // Where the ray reaches the grid's edge (touching it leaves the grid, as sightLineClear).
  double t_end = reach;
  if (du > 0) t_end = std::min(t_end, (U1 - u0) / du);
  if (du < 0) t_end = std::min(t_end, (U0 - u0) / du);
  if (dv > 0) t_end = std::min(t_end, (V1 - v0) / dv);
  if (dv < 0) t_end = std::min(t_end, (V0 - v0) / dv);
  edge_[q] = down(t_end - kRangeSlack_m);
  const double inv = 1 / c;
  int ilo, ihi;
  strips((std::min(u0, u0 + t_end * du) - U0) * inv, (std::max(u0, u0 + t_end * du) - U0) * inv, ilo, ihi);
  ilo = std::max(ilo, 0), ihi = std::min(ihi, g.width - 1);
  for (int i = ilo; i <= ihi; ++i) {
    double ta = 0, tb = t_end;  // the ray inside column i (closed)
    if (du != 0) {
      double t0 = (U0 + i * c - u0) / du, t1 = (U0 + (i + 1) * c - u0) / du;
      if (t0 > t1) std::swap(t0, t1);
      ta = std::max(ta, t0), tb = std::min(tb, t1);
    }
    if (ta > tb + kRangeSlack_m) continue;
    int jlo, jhi;
    const double pa = v0 + ta * dv, pb = v0 + tb * dv;
    strips((std::min(pa, pb) - V0) * inv, (std::max(pa, pb) - V0) * inv, jlo, jhi);
    jlo = std::max(jlo, 0), jhi = std::min(jhi, g.height - 1);
    for (int j = jlo; j <= jhi; ++j) {
      double sa = ta, sb = tb;
      if (dv != 0) {
        double r0 = (V0 + j * c - v0) / dv, r1 = (V0 + (j + 1) * c - v0) / dv;
        if (r0 > r1) std::swap(r0, r1);
        sa = std::max(ta, r0), sb = std::min(tb, r1);
        if (sa > sb) std::swap(sa, sb);  // a touch the rounding missed
      }
      cells_.push_back({down(std::max(0.0, sa - kRangeSlack_m)), up(sb + kRangeSlack_m),
                        static_cast<uint32_t>(static_cast<std::size_t>(j) * g.width + i)});
    }
  }
  count_[q] = static_cast<uint32_t>(cells_.size() - start_[q]);
  std::sort(cells_.begin() + start_[q], cells_.end(), [](const Cell& a, const Cell& b) { return a.s0 < b.s0; });
}

bool SightProfiles::clear(std::size_t q, double l, double h, double g) const {
  if (!(l < edge_[q])) return false;  // the segment reaches the grid's edge (or the guide is off it)
  const OccupancyGrid& grid = c_.frame;
  const double floor = c_.floor_y_m, slope = l > 0 ? (h - g) / l : 0.0;
  const double last = l + kRangeSlack_m;
  const Cell* cell = cells_.data() + start_[q];
  for (uint32_t n = 0; n < count_[q]; ++n) {
    const Cell& e = cell[n];
    if (e.s0 > last) break;  // sorted: the rest lie beyond the camera
    const double a = std::max(0.0, static_cast<double>(e.s0)), b = std::min(l, static_cast<double>(e.s1));
    double ya = g + slope * a, yb = g + slope * std::max(a, b);
    if (l <= 0) ya = std::min(g, h), yb = std::max(g, h);
    const int i = static_cast<int>(e.cell % static_cast<uint32_t>(grid.width));
    const int j = static_cast<int>(e.cell / static_cast<uint32_t>(grid.width));
    if (heightRangeBlocked(c_, i, j, floor + std::min(ya, yb), floor + std::max(ya, yb))) return false;
  }
  return true;
}

}  // namespace tourgen
