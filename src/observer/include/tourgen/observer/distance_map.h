#pragma once
// The distance map DM(x, y, θ) of the paper's §4.2: for every cell of the sight layout
// and every direction bin, a free distance along the ray. It is conservative: every
// segment that starts anywhere in the cell, points anywhere into the bin and is no
// longer than DM is clear of the blocked cells (so "DM-visible" implies visible).
//
// Two builds (see Build). Stored as one byte per (bin, cell), bin-major, in units of
// max_range / 255, rounded down.
#include <cstdint>
#include <vector>

#include "tourgen/layout/grid.h"

namespace tourgen {

class DistanceMap {
 public:
  /// How to build it.
  ///  Sweep — the default: per direction pair, a raster rotated so the bin's centre
  ///   ray runs along its rows; one sweep per row gives every raster cell its free run,
  ///   and a cell's DM is the longest strip (as wide as the bin's rays spread, plus the
  ///   cell) whose rows are all free that far. O(bins · cells) with small constants.
  ///  CObstacles — the paper's way: for every direction bin and every length L from the
  ///   range down to one cell, the C-obstacle of a segment robot (Lozano-Pérez) around each
  ///   convex part of the obstacles, grown so that it
  ///   holds every start point in a cell and every direction in the bin: the part ⊕ the
  ///   cell square ⊕ a triangle holding the reflected sector of the bin. Filled with
  ///   L − cell in descending L, so each cell keeps the free length of the first C-obstacle
  ///   that covers its centre. The convex parts are rectangles of blocked cells: each row's
  ///   runs of blocked cells, a run joined to the rectangle above when that one ends in the
  ///   row above with exactly the same columns (not maximal rectangles: an L or a run wider
  ///   than the one above starts new rectangles). Slower; kept for the comparison the issue
  ///   asks for.
  enum class Build { Sweep, CObstacles };
  /// bins: directions per cell [Limit: >= 8]; max_range_m: distances beyond are cut
  /// (the camera's l_max is enough; CObstacles: [Limit: <= 255 cells]).
  DistanceMap(const OccupancyGrid& sight, int bins, double max_range_m, Build how = Build::Sweep);
  int bins() const { return bins_; }
  double buildSeconds() const { return build_s_; }
  double unitMetres() const { return unit_m_; }
  std::size_t bytes() const { return dm_.size(); }
  /// The conservative free distance from the cell of (u, v) in direction `angle_rad` [m];
  /// 0 for blocked cells and points outside the grid.
  double freeDistance(double u_m, double v_m, double angle_rad) const;
  /// The stored free distance of cell (j * width + i) along bin b, in unitMetres().
  /// Bin b holds the directions within half a bin of 2 pi b / bins.
  uint8_t freeUnits(std::size_t cell, int bin) const { return dm_[bin * plane_ + cell]; }

 private:
  const OccupancyGrid& g_;
  int bins_;
  double build_s_ = 0;
  void buildSweep(double range_m);
  void buildCObstacles(double max_range_m);
  double unit_m_ = 0;        // one step of the stored distances
  std::size_t plane_ = 0;    // cells per bin
  std::vector<uint8_t> dm_;  // [bin * cells + cell], in unit_m_, rounded down
};

}  // namespace tourgen
