#pragma once
// The parts of the conservative rasterisation (rasterize.cpp) that more than one slicer
// uses: a triangle clipped to a height slab, and the cells a convex map polygon touches,
// row by row. rasterizeBand blocks those cells in an OccupancyGrid; the height columns
// (height_columns.cpp) set one level's bit in them. Private to tourgen::layout.
#include <algorithm>
#include <cmath>

#include "tourgen/layout/grid.h"

namespace tourgen::raster {

struct P3 {
  double x, y, z;
};
struct P2 {
  double u, v;
};

/// Keeps the part of `in` with sign * (y - limit) >= 0. Returns the vertex count.
inline int clipY(const P3* in, int n, double limit, double sign, P3* out) {
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const P3& a = in[k];
    const P3& b = in[(k + 1) % n];
    const double da = sign * (a.y - limit), db = sign * (b.y - limit);
    if (da >= 0) out[m++] = a;
    if ((da > 0 && db < 0) || (da < 0 && db > 0)) {
      const double t = da / (da - db);
      out[m++] = {a.x + t * (b.x - a.x), limit, a.z + t * (b.z - a.z)};
    }
  }
  return m;
}

/// The part of triangle q (9 floats: three world points) inside the closed slab
/// y in [y_lo, y_hi], projected onto the map (u = x, v = -z), into `flat` (room for 8).
/// Returns its vertex count, 0 when the triangle does not reach the slab.
inline int clipTriangleToSlab(const float* q, double y_lo, double y_hi, P2* flat) {
  const float lo = std::min({q[1], q[4], q[7]}), hi = std::max({q[1], q[4], q[7]});
  if (hi < y_lo || lo > y_hi) return 0;  // entirely below or above the slab
  P3 tri[3], a[8], b[8];
  for (int k = 0; k < 3; ++k) tri[k] = {q[3 * k], q[3 * k + 1], q[3 * k + 2]};
  int m = 3;
  const P3* poly = tri;
  if (lo < y_lo) {
    m = clipY(poly, m, y_lo, +1, a);
    poly = a;
  }
  if (hi > y_hi && m > 0) {
    m = clipY(poly, m, y_hi, -1, b);
    poly = b;
  }
  for (int k = 0; k < m; ++k) flat[k] = {mapU(poly[k].x), mapV(poly[k].z)};
  return m;
}

/// Calls mark(j, i0, i1) for every row j of `g`'s frame that the convex polygon p[0..n)
/// touches, with [i0, i1] the cells of that row it touches (clamped to the grid; i0 > i1
/// when none inside). Per row the polygon's u-extent inside the row's closed v-slab is
/// exact (vertices inside the slab plus edge crossings of its lines), so a segment on the
/// map (a vertical face, a zero-thickness wall) touches every cell it crosses.
template <class MarkRow>
void forEachTouchedRow(const P2* p, int n, const OccupancyGrid& g, MarkRow&& mark) {
  double v_min = p[0].v, v_max = p[0].v;
  for (int k = 1; k < n; ++k) v_min = std::min(v_min, p[k].v), v_max = std::max(v_max, p[k].v);
  const int j0 = std::max(g.cellV(v_min), 0);
  const int j1 = std::min(g.cellV(v_max), g.height - 1);
  for (int j = j0; j <= j1; ++j) {
    const double vb = g.origin_v_m + j * g.cell_m, vt = vb + g.cell_m;
    double u_min = 1e300, u_max = -1e300;
    for (int k = 0; k < n; ++k) {
      const P2& a = p[k];
      const P2& b = p[(k + 1) % n];
      if (a.v >= vb && a.v <= vt) u_min = std::min(u_min, a.u), u_max = std::max(u_max, a.u);
      if (a.v == b.v) continue;
      for (double line : {vb, vt}) {  // where the edge crosses the row's bounding lines
        if ((a.v - line) * (b.v - line) < 0) {
          const double u = a.u + (line - a.v) / (b.v - a.v) * (b.u - a.u);
          u_min = std::min(u_min, u), u_max = std::max(u_max, u);
        }
      }
    }
    if (u_min <= u_max) mark(j, std::max(g.cellU(u_min), 0), std::min(g.cellU(u_max), g.width - 1));
  }
}

}  // namespace tourgen::raster
