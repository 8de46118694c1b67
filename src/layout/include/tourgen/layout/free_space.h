#pragma once
// Free-space analysis of a layout: 4-connected components of the free cells.
#include <cstdint>
#include <vector>

#include "tourgen/layout/grid.h"
#include "tourgen/layout/runs.h"

namespace tourgen {

struct FreeComponent {
  int id;              ///< 0 = largest
  std::size_t cells;
  double area_m2;
  int sample_i, sample_j;  ///< one free cell of it
};

/// Kept as the rows' runs of free cells with a component per run (runs.h): its size grows
/// with the obstacles' outlines, not with the map's area (a 700 m plant: 49 M cells).
struct FreeSpace {
  RowRuns runs;                      ///< the free cells, row by row
  std::vector<int32_t> run_label;    ///< per run: its component's id
  std::vector<FreeComponent> components;  ///< sorted by area, largest first
  /// The component of cell (i, j); -1 for blocked cells and cells outside the grid.
  int32_t labelAt(int i, int j) const {
    const long r = runs.find(i, j);
    return r < 0 ? -1 : run_label[static_cast<std::size_t>(r)];
  }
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
