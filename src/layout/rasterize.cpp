// Conservative rasterisation of a height band (issue 3): each triangle is clipped to
// the slab y in [y_lo, y_hi] (Sutherland–Hodgman against two planes), projected onto
// the floor (u = x, v = -z), and every grid cell the projected convex polygon touches
// is blocked. Per cell row the polygon's u-extent inside the row's v-slab is exact
// (vertices inside the slab plus edge crossings of the slab lines), so a vertical face
// (a segment on the map) and a wall of zero thickness block every cell they cross.
// The clipping and the row walk are in rasterize_parts.h (the height columns use them).
#include <algorithm>

#include "rasterize_parts.h"
#include "tourgen/layout/layout.h"

namespace tourgen {

std::size_t OccupancyGrid::blockedCount() const {
  return static_cast<std::size_t>(std::count(blocked.begin(), blocked.end(), uint8_t{1}));
}

void rasterizeBand(const Scene& scene, double y_lo, double y_hi, OccupancyGrid& grid) {
  const float* pos = scene.positions.data();
  const std::size_t n = scene.triangleCount();
  raster::P2 flat[8];
  auto markRow = [&grid](int j, int i0, int i1) {
    uint8_t* row = grid.blocked.data() + static_cast<std::size_t>(j) * grid.width;
    for (int i = i0; i <= i1; ++i) row[i] = 1;
  };
  for (std::size_t t = 0; t < n; ++t) {
    const int m = raster::clipTriangleToSlab(pos + 9 * t, y_lo, y_hi, flat);
    if (m > 0) raster::forEachTouchedRow(flat, m, grid, markRow);
  }
}

}  // namespace tourgen
