#pragma once
// Free-space analysis of a layout: 4-connected components of the free cells.
#include <cstdint>
#include <vector>

#include "tourgen/layout/grid.h"

namespace tourgen {

struct FreeComponent {
  int id;              ///< 0 = largest
  std::size_t cells;
  double area_m2;
  int sample_i, sample_j;  ///< one free cell of it
};

struct FreeSpace {
  std::vector<int32_t> label;  ///< per cell: component id, -1 for blocked cells
  std::vector<FreeComponent> components;  ///< sorted by area, largest first
};

/// Labels the 4-connected free regions of `grid`, largest first.
FreeSpace analyseFreeSpace(const OccupancyGrid& grid);

struct PointQuery {
  bool inside_map = false;
  bool free = false;
  int component = -1;  ///< -1 when blocked or outside
};

/// "Is the map point (u, v) free, and in which component?"
PointQuery queryPoint(const OccupancyGrid& grid, const FreeSpace& fs, double u_m, double v_m);

}  // namespace tourgen
