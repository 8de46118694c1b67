#pragma once
// Layout: the 2D workspace of the planners (paper §3.1), sliced from the 3D model.
// Two grids come out of one model: the walk layout (what stops the guide's body) and
// the sight layout (what blocks a line of sight between camera and guide).
#include <optional>
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/layout/free_space.h"
#include "tourgen/layout/grid.h"
#include "tourgen/layout/polygons.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

/// A height band above the floor [m]; geometry with any point in [lo, hi] is an obstacle.
/// [Limit: lo_m < hi_m, both finite] (buildLayout, and a tour file's reader).
struct Band {
  double lo_m = 0, hi_m = 0;
};

/// How a model is sliced into the two layouts. buildLayout checks the bands and the cell
/// before it allocates, with one error naming the option; a tour file's reader (layout:)
/// checks the narrower limits marked "tour file" when it reads them.
struct LayoutOptions {
  /// World height of the floor [m]; nullopt ("auto"): found in the model (findFloor)
  /// [Limit: finite (tour file, --floor)].
  std::optional<double> floor_y_m;
  /// What stops the guide's body [m above the floor] [Limit: as Band].
  Band walk{0.10, 2.0};
  /// What blocks a line of sight [m above the floor]: camera 1.7 m and look-at 1.3 m,
  /// padded by 0.05 m [Limit: as Band].
  Band sight{1.25, 1.75};
  /// The grid's cell edge [m] [Limit: > 0, finite; the grid at most kMaxGridCells a side and
  /// within the memory budget at kLayoutBytesPerCell; tour file: 0.01..2].
  double cell_m = 0.10;
  /// Free border around the model's footprint [m] [Limit: tour file: 0..100].
  double margin_m = 1.0;
  /// Where the options came from, for messages about them: the command line by default
  /// (--cell, --floor), or a tour file (its path, and the lines of layout.cell and
  /// layout.floor, 1-based, 0 when not given there).
  std::string options_file;
  int cell_line = 0, floor_line = 0;
};

constexpr int kMaxGridCells = 16384;  ///< a grid's cells per side, at most
/// Memory a grid cell costs through slicing and the guide's search [bytes]: the two
/// layouts, components, clearance, the guide's costs (a generous sum); the grid must fit
/// the memory budget (tourgen/base/limits.h) at this rate.
constexpr double kLayoutBytesPerCell = 48;

/// Where an object of the model stands on the map (from its part inside the walk or
/// sight band), for labels.
struct ObjectFootprint {
  std::string name;
  double min_u_m, min_v_m, max_u_m, max_v_m;
};

struct Layout {
  double floor_y_m = 0;
  bool floor_auto = true;
  double floor_area_m2 = 0;  ///< upward-facing area found at the floor height (auto)
  Band walk, sight;          ///< relative to the floor
  OccupancyGrid walk_grid, sight_grid;
  FreeSpace walk_free;       ///< connected components of the walk layout's free cells
  std::vector<MapPolygon> walk_polygons, sight_polygons;
  std::vector<ObjectFootprint> footprints;
  std::size_t walk_filled_cells = 0, sight_filled_cells = 0;  ///< solid interiors filled
  double slice_s = 0, polygons_s = 0, components_s = 0;  ///< stage wall times
};

/// Finds the floor: the lowest upward-facing horizontal area that covers at least
/// kFloorMinShare of the model's footprint. nullopt when there is none.
struct FloorEstimate {
  double y_m;
  double area_m2;
};
constexpr double kFloorMinShare = 0.10;
std::optional<FloorEstimate> findFloor(const Scene& scene);

/// Slices `scene` into both layouts. Bad options or a model with nothing in the bands
/// give nullopt with one error in `diag` naming the option or the model.
std::optional<Layout> buildLayout(const Scene& scene, const LayoutOptions& options, Diagnostics& diag);

/// Rasterises the part of every triangle inside world heights [y_lo, y_hi] [m] into `grid`
/// (already sized): every cell the projected, clipped part touches is blocked — also
/// vertical faces and zero-thickness walls. O(triangles + touched cells).
void rasterizeBand(const Scene& scene, double y_lo, double y_hi, OccupancyGrid& grid);

/// Blocks the free pockets of `grid` that lie inside a closed object of `scene` at world
/// height y_mid [m] (see solid_fill.cpp). Returns the number of cells filled.
std::size_t fillSolidInteriors(const Scene& scene, double y_mid, OccupancyGrid& grid);

}  // namespace tourgen
