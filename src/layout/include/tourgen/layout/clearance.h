#pragma once
// Clearance of a layout (the guide walks the walk layout with it, the camera checks its
// disk in the sight layout with it): the exact Euclidean distance transform between cell
// centres (Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions"),
// and the exact distance from any map point to the nearest blocked cell square.
#include <vector>

#include "tourgen/layout/grid.h"

namespace tourgen {

class ClearanceMap {
 public:
  /// Built on `threads` threads (0: workerThreads(4)); the result is the same on any number.
  explicit ClearanceMap(const OccupancyGrid& grid, int threads = 0);
  const OccupancyGrid& grid() const { return grid_; }
  /// Distance from the centre of cell (i, j) to the nearest blocked cell's centre [m]
  /// (a large value when nothing is blocked). Lower bound of the point's clearance:
  /// clearance(any point of the cell) >= centreDistance - cell * sqrt(2).
  double centreDistance(int i, int j) const { return dist_m_[static_cast<std::size_t>(j) * grid_.width + i]; }
  /// Exact distance from the map point to the nearest blocked cell square, up to
  /// `limit_m` (returns limit_m when nothing is that close). Outside the grid counts as
  /// blocked (the map's edge is a wall).
  double exactClearance(double u_m, double v_m, double limit_m) const;

 private:
  const OccupancyGrid& grid_;
  std::vector<float> dist_m_;
};

/// The same exact distance, from the grid alone (no transform needed).
double exactClearance(const OccupancyGrid& grid, double u_m, double v_m, double limit_m);

}  // namespace tourgen
