#pragma once
// Lines of sight in the height columns, many at a time (private to src/observer). Every
// camera of CT'' slice k at angle index j stands on one ray from the guide, so all its
// lines of sight lie in one vertical plane: the cells that ray crosses (its profile), found
// once per (k, j), serve every distance l and height h there, and the guide's chest and
// head alike. A test then walks the profile's cells up to l and asks each, with the rule
// of the columns (heightRangeBlocked), whether the segment's height range inside the
// cell's square meets an occupied level.
//
// Guarantee: clear() is false whenever sightLineClear would be false for the same segment,
// up to the rounding of positions (the cells' ranges along the ray are widened by 1e-6 m
// each way, and a cell whose range begins up to 1e-6 m past l is still asked). So it may
// call a segment blocked that sightLineClear calls clear, never the reverse beyond that.
#include <cstdint>
#include <vector>

#include "tourgen/layout/height_columns.h"

namespace tourgen {

class SightProfiles {
 public:
  /// For `slots` (step, angle) pairs; none is built yet.
  SightProfiles(const HeightColumns& columns, std::size_t slots);
  /// Builds slot q's profile: the ray from the guide at (gu, gv) along the unit vector
  /// (du, dv), up to reach_m. Not thread-safe; a built slot is kept.
  void build(std::size_t q, double gu_m, double gv_m, double du, double dv, double reach_m);
  bool built(std::size_t q) const { return start_[q] >= 0; }
  /// The segment from the guide's point at height g_m (above the floor) to the camera l_m
  /// along slot q's ray at height h_m meets no occupied level (false also where the ray
  /// left the grid before l). Precondition: built(q). Thread-safe once built.
  bool clear(std::size_t q, double l_m, double h_m, double g_m) const;
  /// clear() for both of the guide's points (chest and head).
  bool clearBoth(std::size_t q, double l_m, double h_m, double g0_m, double g1_m) const;
  /// Every distance l_i = l0 + i·l_step (i < n_l, ascending) and height h_n = h0 + n·h_step
  /// (n < n_h) of slot q at once: bit n·n_l + i of `bits` (rows of 64) is set when clearBoth
  /// would say clear — the same answer, by a sweep over l: each occupied run of levels in a
  /// cell is a box in the ray's vertical plane, which blocks the slopes (y − g)/s it spans;
  /// a segment is blocked iff its slope lies in the union of the boxes it reaches. Falls
  /// back to clearBoth per cell where a segment may leave the columns' range (then the
  /// rule's "cannot tell" cases apply). Precondition: built(q).
  void clearAll(std::size_t q, double l0_m, double l_step_m, int n_l, double h0_m, double h_step_m, int n_h,
                double g0_m, double g1_m, uint64_t* bits) const;
  std::size_t memoryBytes() const { return cells_.capacity() * sizeof(Cell) + start_.capacity() * 8; }

 private:
  struct Cell {
    float s0, s1;  ///< the ray's range inside the cell's closed square [m], widened outwards
    uint32_t cell; ///< j * width + i
  };
  const HeightColumns& c_;
  std::vector<int64_t> start_;   ///< per slot: its first cell in cells_, -1 until built
  std::vector<uint32_t> count_;  ///< per slot: its cells
  std::vector<float> edge_;      ///< per slot: where the ray leaves the grid [m] (clear only before)
  std::vector<Cell> cells_;
};

}  // namespace tourgen
