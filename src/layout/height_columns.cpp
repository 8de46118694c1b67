// The height columns (height_columns.h): each triangle clipped to every level slab it
// spans and rasterised there as the bands are (rasterize_parts.h); lines of sight walked
// cell by cell on the map with the segment's height range in each cell.
#include "tourgen/layout/height_columns.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "rasterize_parts.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/timing.h"
#include "tourgen/layout/layout.h"

namespace tourgen {
namespace {

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g m", v);
  return buf;
}

/// Slack added to a segment's height range in a cell [m], against the rounding of the
/// range's ends (the guarantee is about the true segment).
constexpr double kHeightSlack_m = 1e-9;

/// The mask of levels [k0, k1] inside word w of a column (0 when they miss it).
std::uint64_t levelMask(int k0, int k1, int w) {
  const int lo = std::max(k0, 64 * w), hi = std::min(k1, 64 * w + 63);
  if (lo > hi) return 0;
  const int n = hi - lo + 1;
  const std::uint64_t ones = n == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1);
  return ones << (lo - 64 * w);
}

/// Checks the options and the frame; the error names the one that is wrong.
bool checkOptions(const Scene& scene, const OccupancyGrid& f, double floor_y_m, const HeightColumnsOptions& o,
                  Diagnostics& diag) {
  const std::string& file = scene.source_path;
  if (!(o.level_m > 0) || !std::isfinite(o.level_m)) {
    diag.error(file, 0, "the height level must be > 0 m (got " + metres(o.level_m) + "); e.g. 0.1");
    return false;
  }
  if (o.ceiling_m && (!(*o.ceiling_m > 0) || !std::isfinite(*o.ceiling_m))) {
    diag.error(file, 0, "the ceiling must lie above the floor (got " + metres(*o.ceiling_m) +
                            " above it); e.g. 6, or leave it out for the model's top");
    return false;
  }
  if (!(o.max_ceiling_m > 0) || !std::isfinite(o.max_ceiling_m)) {
    diag.error(file, 0, "the ceiling bound must lie above the floor (got " + metres(o.max_ceiling_m) +
                            " above it); the default is 8");
    return false;
  }
  if (!std::isfinite(floor_y_m)) {
    diag.error(file, 0, "the floor height must be a finite number (got " + metres(floor_y_m) + ")");
    return false;
  }
  if (!(f.cell_m > 0) || !std::isfinite(f.cell_m) || f.width < 1 || f.height < 1 || f.width > kMaxGridCells ||
      f.height > kMaxGridCells || !std::isfinite(f.origin_u_m) || !std::isfinite(f.origin_v_m)) {
    diag.error(file, 0, "the height columns' grid must have a cell > 0 m and 1 to " + std::to_string(kMaxGridCells) +
                            " cells a side (got " + std::to_string(f.width) + " x " + std::to_string(f.height) +
                            " cells of " + metres(f.cell_m) + ")");
    return false;
  }
  return true;
}

/// Sets level k's bit in every cell the part of each triangle inside its slab touches.
void rasterizeLevels(const Scene& scene, HeightColumns& c) {
  const float* pos = scene.positions.data();
  const std::size_t n = scene.triangleCount();
  const double f = c.floor_y_m, L = c.level_m, top = c.topY();
  raster::P2 flat[8];
  for (std::size_t t = 0; t < n; ++t) {
    const float* q = pos + 9 * t;
    const double lo = std::min({q[1], q[4], q[7]}), hi = std::max({q[1], q[4], q[7]});
    if (hi < f || lo > top) continue;
    // The slabs it may reach, one more each side: the clip decides (a triangle on a slab
    // boundary is in both slabs, whatever the division rounds to).
    const int k0 = static_cast<int>(std::max(0.0, std::floor((lo - f) / L) - 1));
    const int k1 = static_cast<int>(std::min(c.levels - 1.0, std::floor((hi - f) / L) + 1));
    for (int k = k0; k <= k1; ++k) {
      const int m = raster::clipTriangleToSlab(q, f + k * L, f + (k + 1) * L, flat);
      if (m == 0) continue;
      const std::uint64_t bit = std::uint64_t{1} << (k & 63);
      const int word = k >> 6;
      raster::forEachTouchedRow(flat, m, c.frame, [&](int j, int i0, int i1) {
        for (int i = i0; i <= i1; ++i) c.bits[c.cellWord(i, j) + word] |= bit;
      });
    }
  }
}

}  // namespace

HeightRange heightRangeLevels(const HeightColumns& c, double y_lo, double y_hi, std::uint64_t mask[2]) {
  mask[0] = mask[1] = 0;
  y_lo -= kHeightSlack_m, y_hi += kHeightSlack_m;
  const double top = c.topY();
  if (y_lo < c.floor_y_m) return HeightRange::Blocked;
  if (y_hi > top && !c.open_above) return HeightRange::Blocked;
  if (y_lo > top) return HeightRange::Free;
  // Level k's closed slab [k, k+1] (in levels) meets [a, b] iff a - 1 <= k <= b.
  const double a = (y_lo - c.floor_y_m) / c.level_m, b = (std::min(y_hi, top) - c.floor_y_m) / c.level_m;
  const int k0 = std::max(0, static_cast<int>(std::ceil(a)) - 1);
  const int k1 = std::min(c.levels - 1, static_cast<int>(std::floor(b)));
  if (k0 > k1) return HeightRange::Free;
  for (int w = 0; w < c.words; ++w) mask[w] = levelMask(k0, k1, w);
  return HeightRange::Levels;
}

bool levelsBlocked(const HeightColumns& c, const std::uint64_t levels[2], double y_lo, double y_hi) {
  std::uint64_t mask[2];
  switch (heightRangeLevels(c, y_lo, y_hi, mask)) {
    case HeightRange::Blocked: return true;
    case HeightRange::Free: return false;
    case HeightRange::Levels: break;
  }
  for (int w = 0; w < c.words; ++w)
    if (levels[w] & mask[w]) return true;
  return false;
}

bool heightRangeBlocked(const HeightColumns& c, int i, int j, double y_lo, double y_hi) {
  return levelsBlocked(c, c.bits.data() + c.cellWord(i, j), y_lo, y_hi);
}

bool HeightColumns::anyOccupied(int i, int j, int k0, int k1) const {
  const std::uint64_t* col = bits.data() + cellWord(i, j);
  for (int w = 0; w < words; ++w)
    if (col[w] & levelMask(k0, k1, w)) return true;
  return false;
}

std::size_t HeightColumns::occupiedCount() const {
  std::size_t n = 0;
  for (std::uint64_t w : bits) n += static_cast<std::size_t>(__builtin_popcountll(w));
  return n;
}

double heightColumnsBytes(const OccupancyGrid& frame, int levels) {
  const int words = levels <= 64 ? 1 : 2;
  return static_cast<double>(frame.width) * frame.height * words * sizeof(std::uint64_t);
}

std::optional<HeightColumns> buildHeightColumns(const Scene& scene, const OccupancyGrid& frame, double floor_y_m,
                                                const HeightColumnsOptions& o, Diagnostics& diag) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!checkOptions(scene, frame, floor_y_m, o, diag)) return std::nullopt;
  const std::string& file = scene.source_path;
  const double model_top = scene.triangleCount() ? scene.bounds().max.y : floor_y_m;
  const double ceiling = o.ceiling_m ? *o.ceiling_m : std::max(o.level_m, std::min(model_top - floor_y_m, o.max_ceiling_m));
  // Whole levels up to the ceiling (a ceiling within 1e-9 levels of a level counts as on it).
  const double n_levels = std::max(1.0, std::ceil(ceiling / o.level_m - 1e-9));
  if (n_levels > kMaxHeightLevels) {
    diag.error(file, 0, "the height level " + metres(o.level_m) + " makes " + std::to_string(static_cast<long>(n_levels)) +
                            " levels up to the ceiling " + metres(ceiling) + " above the floor, over the limit of " +
                            std::to_string(kMaxHeightLevels) + "; make the level " +
                            metres(ceiling / kMaxHeightLevels * 1.001) + " or larger, or lower the ceiling");
    return std::nullopt;
  }
  const int levels = static_cast<int>(n_levels);
  const double bytes = heightColumnsBytes(frame, levels);
  std::string why;
  if (!fitsMemoryBudget(bytes, why)) {
    diag.error(file, 0, "the height columns of a " + std::to_string(frame.width) + " x " + std::to_string(frame.height) +
                            " grid at " + std::to_string(levels) + " levels " + why +
                            "; use a larger cell, a larger level or a lower ceiling");
    return std::nullopt;
  }
  HeightColumns c;
  c.frame = frame;
  c.frame.blocked.clear();
  c.frame.blocked.shrink_to_fit();
  c.floor_y_m = floor_y_m;
  c.level_m = o.level_m;
  c.levels = levels;
  c.words = levels <= 64 ? 1 : 2;
  c.open_above = model_top <= c.topY();
  c.bits.assign(static_cast<std::size_t>(frame.width) * frame.height * c.words, 0);
  rasterizeLevels(scene, c);
  c.build_s = secondsSince(t0);
  return c;
}

bool sightLineClear(const HeightColumns& c, const WorldPoint& from, const WorldPoint& to) {
  const OccupancyGrid& g = c.frame;
  const double cell = g.cell_m;
  const double u0 = mapU(from.x), v0 = mapV(from.z), u1 = mapU(to.x), v1 = mapV(to.z);
  const double du = u1 - u0, dv = v1 - v0, dy = to.y - from.y;
  // An end on or off the grid's edge leaves the grid (as below; also keeps NaN and huge
  // coordinates out of the cell arithmetic).
  const double U0 = g.origin_u_m, V0 = g.origin_v_m, U1 = U0 + g.width * cell, V1 = V0 + g.height * cell;
  if (!(std::min(u0, u1) > U0 && std::max(u0, u1) < U1 && std::min(v0, v1) > V0 && std::max(v0, v1) < V1))
    return false;
  // Column strips the projection spans (a point on a column line touches both columns).
  const double umin = std::min(u0, u1), umax = std::max(u0, u1);
  const double fu0 = (umin - g.origin_u_m) / cell, fu1 = (umax - g.origin_u_m) / cell;
  int i0 = static_cast<int>(std::floor(fu0)), i1 = static_cast<int>(std::floor(fu1));
  if (fu0 == std::floor(fu0)) --i0;
  for (int i = i0; i <= i1; ++i) {
    if (i < 0 || i >= g.width) return false;  // leaves the grid
    // The segment's parameter range inside column i (closed), and its v-range there.
    double ta = 0, tb = 1;
    if (du != 0) {
      ta = std::clamp((std::max(umin, g.origin_u_m + i * cell) - u0) / du, 0.0, 1.0);
      tb = std::clamp((std::min(umax, g.origin_u_m + (i + 1) * cell) - u0) / du, 0.0, 1.0);
      if (ta > tb) std::swap(ta, tb);
    }
    const double pa = v0 + ta * dv, pb = v0 + tb * dv;
    const double fv0 = (std::min(pa, pb) - g.origin_v_m) / cell, fv1 = (std::max(pa, pb) - g.origin_v_m) / cell;
    int j0 = static_cast<int>(std::floor(fv0)), j1 = static_cast<int>(std::floor(fv1));
    if (fv0 == std::floor(fv0)) --j0;
    if (j0 < 0 || j1 >= g.height) return false;
    for (int j = j0; j <= j1; ++j) {
      // The parameter range inside cell (i, j)'s closed square: column range and row range.
      double sa = ta, sb = tb;
      if (dv != 0) {
        double r0 = (g.origin_v_m + j * cell - v0) / dv, r1 = (g.origin_v_m + (j + 1) * cell - v0) / dv;
        if (r0 > r1) std::swap(r0, r1);
        sa = std::max(ta, r0), sb = std::min(tb, r1);
        if (sa > sb) std::swap(sa, sb);  // a touch the rounding missed: the gap between them
      }
      const double ya = from.y + sa * dy, yb = from.y + sb * dy;
      if (heightRangeBlocked(c, i, j, std::min(ya, yb), std::max(ya, yb))) return false;
    }
  }
  return true;
}

bool levelsNear(const HeightColumns& c, double x_m, double z_m, double radius_m, std::uint64_t levels[2]) {
  const OccupancyGrid& g = c.frame;
  const double u = mapU(x_m), v = mapV(z_m), r = radius_m, cell = g.cell_m;
  const double U0 = g.origin_u_m, V0 = g.origin_v_m, U1 = U0 + g.width * cell, V1 = V0 + g.height * cell;
  levels[0] = levels[1] = 0;
  if (!(u - r >= U0 && u + r <= U1 && v - r >= V0 && v + r <= V1)) return false;  // the disk leaves the grid
  const int i0 = std::max(0, g.cellU(u - r)), i1 = std::min(g.width - 1, g.cellU(u + r));
  const int j0 = std::max(0, g.cellV(v - r)), j1 = std::min(g.height - 1, g.cellV(v + r));
  for (int j = j0; j <= j1; ++j) {
    const double vb = V0 + j * cell, dv = std::max({vb - v, 0.0, v - (vb + cell)});
    for (int i = i0; i <= i1; ++i) {
      const double ub = U0 + i * cell, du = std::max({ub - u, 0.0, u - (ub + cell)});
      // Cells closer than r, and those whose square holds the axis (also for r = 0).
      const double d2 = du * du + dv * dv;
      if (!(d2 < r * r || d2 == 0)) continue;
      const std::uint64_t* col = c.bits.data() + c.cellWord(i, j);
      for (int w = 0; w < c.words; ++w) levels[w] |= col[w];
    }
  }
  return true;
}

bool bodyFree(const HeightColumns& c, double x_m, double z_m, double radius_m, double y_lo_m, double y_hi_m) {
  std::uint64_t levels[2];
  return levelsNear(c, x_m, z_m, radius_m, levels) && !levelsBlocked(c, levels, y_lo_m, y_hi_m);
}

}  // namespace tourgen
