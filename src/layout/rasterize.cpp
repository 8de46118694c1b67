// Conservative rasterisation of a height band (issue 3): each triangle is clipped to
// the slab y in [y_lo, y_hi] (Sutherland–Hodgman against two planes), projected onto
// the floor (u = x, v = -z), and every grid cell the projected convex polygon touches
// is blocked. Per cell row the polygon's u-extent inside the row's v-slab is exact
// (vertices inside the slab plus edge crossings of the slab lines), so a vertical face
// (a segment on the map) and a wall of zero thickness block every cell they cross.
#include <algorithm>
#include <cmath>

#include "tourgen/layout/layout.h"

namespace tourgen {
namespace {

struct P3 {
  double x, y, z;
};
struct P2 {
  double u, v;
};

/// Keeps the part of `in` with sign * (y - limit) >= 0. Returns the vertex count.
int clipY(const P3* in, int n, double limit, double sign, P3* out) {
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

void markRow(OccupancyGrid& g, int j, double u_min, double u_max) {
  int i0 = g.cellU(u_min), i1 = g.cellU(u_max);
  i0 = std::max(i0, 0);
  i1 = std::min(i1, g.width - 1);
  uint8_t* row = g.blocked.data() + static_cast<std::size_t>(j) * g.width;
  for (int i = i0; i <= i1; ++i) row[i] = 1;
}

void rasterizePolygon(const P2* p, int n, OccupancyGrid& g) {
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
    if (u_min <= u_max) markRow(g, j, u_min, u_max);
  }
}

}  // namespace

std::size_t OccupancyGrid::blockedCount() const {
  return static_cast<std::size_t>(std::count(blocked.begin(), blocked.end(), uint8_t{1}));
}

void rasterizeBand(const Scene& scene, double y_lo, double y_hi, OccupancyGrid& grid) {
  const float* pos = scene.positions.data();
  const std::size_t n = scene.triangleCount();
  P3 tri[3], a[8], b[8];
  P2 flat[8];
  for (std::size_t t = 0; t < n; ++t) {
    const float* q = pos + 9 * t;
    const float lo = std::min({q[1], q[4], q[7]}), hi = std::max({q[1], q[4], q[7]});
    if (hi < y_lo || lo > y_hi) continue;  // entirely below or above the band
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
    if (m == 0) continue;
    for (int k = 0; k < m; ++k) flat[k] = {mapU(poly[k].x), mapV(poly[k].z)};
    rasterizePolygon(flat, m, grid);
  }
}

}  // namespace tourgen
