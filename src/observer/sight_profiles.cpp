// The cells a ray from the guide crosses, kept per CT'' (step, angle) (sight_profiles.h).
#include "sight_profiles.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

bool SightProfiles::clearBoth(std::size_t q, double l, double h, double g0, double g1) const {
  return clear(q, l, h, g0) && clear(q, l, h, g1);
}

namespace {

/// A closed interval of slopes a box blocks.
struct Slopes {
  double lo, hi;
};

/// Adds [a.lo, a.hi] to the sorted, disjoint intervals of u (merging what it meets).
void addSlopes(std::vector<Slopes>& u, Slopes a) {
  auto it = std::lower_bound(u.begin(), u.end(), a.lo, [](const Slopes& x, double v) { return x.hi < v; });
  auto end = it;
  while (end != u.end() && end->lo <= a.hi) a.lo = std::min(a.lo, end->lo), a.hi = std::max(a.hi, end->hi), ++end;
  it = u.erase(it, end);
  u.insert(it, a);
}

bool inSlopes(const std::vector<Slopes>& u, double x) {
  auto it = std::lower_bound(u.begin(), u.end(), x, [](const Slopes& s, double v) { return s.hi < v; });
  return it != u.end() && it->lo <= x;
}

/// The slopes from (0, g) that meet the box [sa, se] x [y0, y1] (heights above the floor
/// [m]), widened outwards for rounding; all slopes when the box holds the point itself.
Slopes boxSlopes(double sa, double se, double y0, double y1, double g) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Slopes r;
  if (sa <= 0) {
    if (y0 <= g && g <= y1) return {-inf, inf};
    r = y0 > g ? Slopes{(y0 - g) / se, inf} : Slopes{-inf, (y1 - g) / se};
  } else {
    r = {std::min((y0 - g) / sa, (y0 - g) / se), std::max((y1 - g) / sa, (y1 - g) / se)};
  }
  r.lo -= 1e-12 * (1 + std::fabs(r.lo)), r.hi += 1e-12 * (1 + std::fabs(r.hi));
  return r;
}

}  // namespace

void SightProfiles::clearAll(std::size_t q, double l0, double l_step, int n_l, double h0, double h_step, int n_h,
                             double g0, double g1, uint64_t* out) const {
  const int rows = n_l * n_h;
  for (int w = 0; w < (rows + 63) / 64; ++w) out[w] = 0;
  const double level = c_.level_m, slack = 1e-9;
  const double h_top = h0 + (n_h - 1) * h_step;
  const bool inside = std::min({h0, g0, g1}) - slack >= 0 && (c_.open_above || std::max({h_top, g0, g1}) + slack <= c_.levels * level);
  if (!inside) {  // the columns' range may be left: the cell walk with the full rule
    for (int n = 0; n < n_h; ++n)
      for (int i = 0; i < n_l; ++i)
        if (clearBoth(q, l0 + i * l_step, h0 + n * h_step, g0, g1)) out[(n * n_l + i) >> 6] |= uint64_t{1} << ((n * n_l + i) & 63);
    return;
  }
  // The boxes: each run of occupied levels of each cell the ray crosses (closed slabs),
  // in the order the ray meets the cells; a box wholly below or above every segment's
  // heights (the floor slab, a roof) is left out: no segment reaches it.
  struct Box {
    double sa, sb, y0, y1;
  };
  const double seg_lo = std::min({h0, g0, g1}) - slack, seg_hi = std::max({h_top, g0, g1}) + slack;
  std::vector<Box> boxes;
  const Cell* cell = cells_.data() + start_[q];
  const int words = c_.words;
  for (uint32_t n = 0; n < count_[q]; ++n) {
    const uint64_t* col = c_.bits.data() + static_cast<std::size_t>(cell[n].cell) * words;
    int k = 0;
    while (k < c_.levels) {
      // The next occupied level at or above k, and the end of its run.
      const int w = k >> 6;
      const uint64_t rest = col[w] & (~uint64_t{0} << (k & 63));
      if (!rest) {
        k = (w + 1) << 6;
        continue;
      }
      k = (w << 6) + __builtin_ctzll(rest);
      int e = k;
      while (e + 1 < c_.levels && ((col[(e + 1) >> 6] >> ((e + 1) & 63)) & 1u)) ++e;
      const double y0 = k * level - slack, y1 = (e + 1) * level + slack;
      if (y1 >= seg_lo && y0 <= seg_hi) boxes.push_back({cell[n].s0, cell[n].s1, y0, y1});
      k = e + 1;
    }
  }
  const double g[2] = {g0, g1};
  std::vector<Slopes> full[2];
  std::vector<std::size_t> open;  // reached boxes that end beyond the distance so far
  std::size_t next = 0;           // the first box not yet reached (boxes are in order of sa)
  for (int i = 0; i < n_l; ++i) {
    const double l = l0 + i * l_step, last = l + kRangeSlack_m;
    if (!(l < edge_[q]) || !(l > 0)) {
      if (l > 0 || !(l < edge_[q])) continue;  // off the grid: blocked
      for (int n = 0; n < n_h; ++n)             // l = 0: the cell walk
        if (clearBoth(q, l, h0 + n * h_step, g0, g1)) out[(n * n_l + i) >> 6] |= uint64_t{1} << ((n * n_l + i) & 63);
      continue;
    }
    // Boxes reached by l join the open ones; open boxes wholly before l join the unions,
    // the rest are clipped at l.
    while (next < boxes.size() && boxes[next].sa <= last) open.push_back(next++);
    for (std::size_t o = 0; o < open.size();) {
      const Box& b = boxes[open[o]];
      if (b.sb <= l) {
        for (int t = 0; t < 2; ++t) addSlopes(full[t], boxSlopes(b.sa, b.sb, b.y0, b.y1, g[t]));
        open[o] = open.back(), open.pop_back();
      } else {
        ++o;
      }
    }
    for (int n = 0; n < n_h; ++n) {
      const double h = h0 + n * h_step;
      bool seen = true;
      for (int t = 0; t < 2 && seen; ++t) {
        const double slope = (h - g[t]) / l;
        if (inSlopes(full[t], slope)) seen = false;
        for (std::size_t o = 0; o < open.size() && seen; ++o) {
          const Box& x = boxes[open[o]];
          const Slopes sl = boxSlopes(x.sa, std::max(x.sa, l), x.y0, x.y1, g[t]);
          if (slope >= sl.lo && slope <= sl.hi) seen = false;
        }
      }
      if (seen) out[(n * n_l + i) >> 6] |= uint64_t{1} << ((n * n_l + i) & 63);
    }
  }
}

}  // namespace tourgen
