#pragma once
// Obstacle polygons of a layout, in map coordinates [m]: the outlines of the blocked
// cells (4-connected regions), holes included, simplified with CGAL within half a cell.
#include <vector>

#include "tourgen/layout/grid.h"

namespace tourgen {

struct MapPoint {
  double u_m, v_m;
};

/// One 4-connected blocked region: its outer boundary counter-clockwise, its holes
/// (free pockets inside it) clockwise.
struct MapPolygon {
  std::vector<MapPoint> outer;
  std::vector<std::vector<MapPoint>> holes;
};

/// Traces the blocked regions of `grid`. max_error_m [m]: every corner of the cell outline
/// stays within this L∞ (grid-axis) distance of the simplified outline; <= 0: the cell
/// outline as traced (only collinear corners go).
std::vector<MapPolygon> obstaclePolygons(const OccupancyGrid& grid, double max_error_m);

/// The cell outlines before simplification (exactly the blocked cells' boundary).
std::vector<MapPolygon> traceBlockedRegions(const OccupancyGrid& grid);

}  // namespace tourgen
