#pragma once
// The distance map DM(x, y, θ) of the paper's §4.2: for every cell of the sight layout
// and every direction bin, a free distance along the ray. It is conservative: every
// segment that starts anywhere in the cell, points anywhere into the bin and is no
// longer than DM is clear of the blocked cells (so "DM-visible" implies visible).
//
// Built by conservative sphere tracing along each bin's centre ray: the rays from the
// cell within the bin stay inside a tube of radius cell/sqrt(2) + t·tan(half bin) around
// the centre ray, and the tube is known free while a lower bound of the clearance (the
// distance transform) exceeds its radius; the clearance being 1-Lipschitz, each step may
// advance by (clearance − radius) / (1 + tan(half bin)). (The paper builds DM from
// Lozano-Pérez C-obstacles of a segment for descending lengths; this is the faster
// alternative the issue asks to keep beside the exact per-query test.)
#include <cstdint>
#include <vector>

#include "tourgen/guide/clearance.h"
#include "tourgen/layout/grid.h"

namespace tourgen {

class DistanceMap {
 public:
  /// How to build it.
  ///  SphereTracing — the default (see above).
  ///  CObstacles — the paper's way: for every direction bin and every length L from the
  ///   range down to one cell, the C-obstacle of a segment robot (Lozano-Pérez) around each
  ///   convex part of the obstacles (maximal rectangles of blocked cells), grown so that it
  ///   holds every start point in a cell and every direction in the bin: the part ⊕ the
  ///   cell square ⊕ a triangle holding the reflected sector of the bin. Filled with
  ///   L − cell in descending L, so each cell keeps the free length of the first C-obstacle
  ///   that covers its centre. Slower; kept for the comparison the issue asks for.
  enum class Build { SphereTracing, CObstacles };
  /// bins: directions per cell [Limit: >= 8]; max_range_m: distances beyond are cut
  /// (the camera's l_max is enough) [Limit: <= 255 cells].
  DistanceMap(const OccupancyGrid& sight, int bins, double max_range_m, Build how = Build::SphereTracing);
  int bins() const { return bins_; }
  double buildSeconds() const { return build_s_; }
  std::size_t bytes() const { return dm_.size(); }
  /// The conservative free distance from the cell of (u, v) in direction `angle_rad` [m];
  /// 0 for blocked cells and points outside the grid.
  double freeDistance(double u_m, double v_m, double angle_rad) const;
  /// True when the segment (u0, v0) -> (u1, v1) is certainly clear.
  bool certainlyClear(double u0, double v0, double u1, double v1) const;

 private:
  const OccupancyGrid& g_;
  int bins_;
  double build_s_ = 0;
  void buildSphereTracing(double max_range_m);
  void buildCObstacles(double max_range_m);
  std::vector<uint8_t> dm_;  // [cell * bins + bin], in whole cells, rounded down
};

}  // namespace tourgen
