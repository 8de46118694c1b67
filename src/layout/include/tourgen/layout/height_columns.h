#pragma once
// Height columns: the 3D sight model. Per cell of a layout's grid, which height levels
// between the floor and a ceiling hold geometry, so a line of sight or a camera body at
// any height can be tested (the sight layout answers only for one band: 1.25-1.75 m).
//
// Occupancy is conservative, as the bands' rasterisation: level k of a cell is occupied
// when any part of any triangle inside the closed slab y in [floor + k*level,
// floor + (k+1)*level] touches the cell's square (rasterize_parts.h: every cell the
// clipped, projected part touches; vertical faces and zero-thickness walls included).
// A triangle on a slab boundary occupies both slabs.
//
// Storage: a bit column per cell, one uint64 word for up to 64 levels, two for up to 128
// (kMaxHeightLevels), flat and row-major like OccupancyGrid (cell (i, j) at
// bits[(j * width + i) * words]). Chosen over intervals per cell: fixed size (the memory
// is known before anything is allocated, 8 or 16 bytes a cell), no per-cell allocation,
// and a query asks whether a height range meets an occupied level with one mask per word.
// At 0.1 m levels 128 levels reach 12.8 m, above the default ceiling bound of 8 m.
//
// The planners use them with camera height levels (observer.h: SightIndex::setColumns).
#include <cstdint>
#include <optional>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/layout/grid.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

constexpr int kMaxHeightLevels = 128;  ///< levels per column, at most (two words)

/// How the columns are built. buildHeightColumns checks them and names a bad one.
struct HeightColumnsOptions {
  /// Vertical resolution [m] [Limit: > 0, finite; ceiling / level <= kMaxHeightLevels].
  double level_m = 0.10;
  /// Top of the columns [m above the floor]; nullopt: the model's top, at most
  /// max_ceiling_m (and at least one level, for a model with nothing above the floor)
  /// [Limit: > 0, finite].
  std::optional<double> ceiling_m;
  /// Bound of the default ceiling [m above the floor] [Limit: > 0, finite].
  double max_ceiling_m = 8.0;
};

struct HeightColumns {
  OccupancyGrid frame;        ///< the grid's origin, cell and size (its `blocked` is empty)
  double floor_y_m = 0;       ///< world height of level 0's bottom
  double level_m = 0.1;       ///< a level's height [m]
  int levels = 0;             ///< levels per column (top = floor + levels * level_m)
  int words = 1;              ///< uint64 words per column: 1 (<= 64 levels) or 2
  /// True when no triangle of the model lies above the top: a segment above the columns
  /// is then free; else (the ceiling cut the model) it counts as blocked.
  bool open_above = true;
  std::vector<std::uint64_t> bits;  ///< bit k of cell (i, j): level k is occupied
  double build_s = 0;               ///< wall time of the build

  double topY() const { return floor_y_m + levels * level_m; }
  std::size_t memoryBytes() const { return bits.size() * sizeof(std::uint64_t); }
  bool occupied(int i, int j, int k) const {
    return (bits[cellWord(i, j) + (k >> 6)] >> (k & 63)) & 1u;
  }
  /// Whether any level in [k0, k1] of cell (i, j) is occupied (0 <= k0, k1 < levels).
  bool anyOccupied(int i, int j, int k0, int k1) const;
  /// Occupied (cell, level) pairs, for reports and tests.
  std::size_t occupiedCount() const;
  std::size_t cellWord(int i, int j) const {
    return (static_cast<std::size_t>(j) * frame.width + i) * static_cast<std::size_t>(words);
  }
};

/// Memory the columns of `frame` take at `levels` levels [bytes] (what
/// buildHeightColumns checks against the budget before it allocates).
double heightColumnsBytes(const OccupancyGrid& frame, int levels);

/// Builds the columns of `scene` (world triangles, +Y up, metres) over `frame` (a layout's
/// grid: origin, cell and size; u = x, v = -z) from world height floor_y_m up. Bad
/// options, a bad frame, or columns over the memory budget (estimated first, nothing
/// allocated then) give nullopt with one error in `diag` naming the option or the figure.
/// O(sum over triangles of the slabs each spans x the cells each slab's part touches).
std::optional<HeightColumns> buildHeightColumns(const Scene& scene, const OccupancyGrid& frame, double floor_y_m,
                                                const HeightColumnsOptions& options, Diagnostics& diag);

/// Whether the world height range [y_lo_m, y_hi_m], widened by the columns' rounding slack,
/// meets an occupied level of cell (i, j) (closed slabs: touching a level meets it), or
/// lies where the columns cannot tell (below the floor, above the top when !open_above).
/// The one rule sightLineClear, bodyFree and the planners' sight profiles apply per cell.
bool heightRangeBlocked(const HeightColumns& columns, int i, int j, double y_lo_m, double y_hi_m);

/// heightRangeBlocked's rule as data: Blocked (below the floor, above a cut-off top: whatever
/// the cells hold), Free (above an open top, or no level), or Levels with `mask` (2 words) the
/// levels a cell must not hold for the range to be clear.
enum class HeightRange { Blocked, Free, Levels };
HeightRange heightRangeLevels(const HeightColumns& columns, double y_lo_m, double y_hi_m, std::uint64_t mask[2]);
/// heightRangeBlocked for `levels` (2 words) gathered from one or more cells' columns.
bool levelsBlocked(const HeightColumns& columns, const std::uint64_t levels[2], double y_lo_m, double y_hi_m);
/// The occupied levels (2 words) of every cell bodyFree counts near the vertical axis at world
/// (x, z): closer than radius_m, or holding the axis. False (levels 0) when the disk leaves the grid.
bool levelsNear(const HeightColumns& columns, double x_m, double z_m, double radius_m, std::uint64_t levels[2]);

/// A world point [m], +Y up.
struct WorldPoint {
  double x = 0, y = 0, z = 0;
};

/// Line of sight through the columns: true when the segment from `from` to `to` meets no
/// occupied level. Walks every cell whose closed square the segment's map projection
/// touches (as the 2D sight test) and, in each, tests the segment's height range inside
/// that square against the cell's levels (closed: touching a level blocks).
/// Conservative guarantee: when it returns true, the segment meets no triangle of the
/// model that lies between floor_y_m and topY() — given that the columns were built from
/// that model over this frame, up to the floating-point rounding of the clipping (as the
/// 2D layouts). It returns false (blocked) where it cannot know: a segment leaving the
/// grid, dipping below the floor, or rising above the top when !open_above.
bool sightLineClear(const HeightColumns& columns, const WorldPoint& from, const WorldPoint& to);

/// The camera's body, a vertical cylinder of radius_m about the world point (x, z) from
/// world height y_lo_m to y_hi_m: true when no cell square closer than radius_m to the
/// axis (as SightIndex::cameraFree: a body exactly touching counts as free) has an
/// occupied level in [y_lo_m, y_hi_m], and the disk stays inside the grid. The same
/// guarantee and the same cases counted as blocked as sightLineClear (below the floor,
/// above the top when !open_above). [Limit: radius_m >= 0, y_lo_m <= y_hi_m.]
bool bodyFree(const HeightColumns& columns, double x_m, double z_m, double radius_m, double y_lo_m, double y_hi_m);

}  // namespace tourgen
