#pragma once
// Exact audits against the obstacle outlines (the traced blocked cells, not simplified),
// with CGAL's exact predicates: the ground truth the fast checks of the planners (grid
// walks, distance transforms, the distance map) are tested and audited against.
#include <memory>
#include <vector>

#include "tourgen/layout/grid.h"
#include "tourgen/layout/polygons.h"

namespace tourgen {

class ObstacleAudit {
 public:
  /// The outlines of `grid`'s blocked cells; the grid's rectangle is the map (leaving it
  /// counts as hitting an obstacle).
  explicit ObstacleAudit(const OccupancyGrid& grid);
  ~ObstacleAudit();
  /// True when the closed segment touches no obstacle and stays inside the map.
  bool segmentClear(double u0, double v0, double u1, double v1) const;
  /// True when the closed disk touches no obstacle and lies inside the map.
  bool diskClear(double u, double v, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tourgen
