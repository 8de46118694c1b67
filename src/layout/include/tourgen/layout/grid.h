#pragma once
// OccupancyGrid: a 2D map of the floor plane, one byte per cell.
// Map frame (DESIGN.md): u = world X, v = world -Z, seen from above.
// Cell (i, j) covers u in [origin_u + i*cell_m, origin_u + (i+1)*cell_m) and
// v in [origin_v + j*cell_m, ...); it is stored at cells[j * width + i] (row 0 = lowest v).
#include <cmath>
#include <cstdint>
#include <vector>

namespace tourgen {

struct OccupancyGrid {
  double origin_u_m = 0, origin_v_m = 0;  ///< lower-left corner of cell (0, 0)
  double cell_m = 0.1;                   ///< cell edge [m]
  int width = 0, height = 0;             ///< cells along u, along v
  std::vector<uint8_t> blocked;          ///< 1 = an obstacle touches the cell

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  bool isBlocked(int i, int j) const { return blocked[static_cast<std::size_t>(j) * width + i] != 0; }
  /// Cell containing the map point (u, v); may be outside the grid.
  int cellU(double u) const { return static_cast<int>(std::floor((u - origin_u_m) / cell_m)); }
  int cellV(double v) const { return static_cast<int>(std::floor((v - origin_v_m) / cell_m)); }
  double centreU(int i) const { return origin_u_m + (i + 0.5) * cell_m; }
  double centreV(int j) const { return origin_v_m + (j + 0.5) * cell_m; }
  std::size_t blockedCount() const;
};

/// World (x, z) to map (u, v) and back.
inline double mapU(double x) { return x; }
inline double mapV(double z) { return -z; }

}  // namespace tourgen
