// buildLayout(): floor, grid size, both bands rasterised, free space and polygons.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "tourgen/base/limits.h"
#include "tourgen/base/threads.h"
#include "tourgen/base/timing.h"
#include "tourgen/layout/layout.h"

namespace tourgen {
namespace {

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g m", v);
  return buf;
}

bool checkBand(const Band& b, const char* option, const std::string& file, Diagnostics& diag) {
  if (!(std::isfinite(b.lo_m) && std::isfinite(b.hi_m)) || b.lo_m >= b.hi_m) {
    diag.error(file, 0, std::string(option) + " must have LO < HI (got " + metres(b.lo_m) + " : " +
                            metres(b.hi_m) + "); e.g. 0.1:2.0");
    return false;
  }
  return true;
}

/// Object footprints: the map box of each named object's triangles inside either band. A
/// moving part (scene.animation) has none: its rest pose is not where it stands (the still
/// object it belongs to, a robot cell or a conveyor, keeps its own).
std::vector<ObjectFootprint> footprints(const Scene& scene, double y_lo, double y_hi) {
  struct Box {
    double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  };
  std::vector<Box> boxes(scene.objects.size());
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const float* q = &scene.positions[9 * t];
    const float lo = std::min({q[1], q[4], q[7]}), hi = std::max({q[1], q[4], q[7]});
    if (hi < y_lo || lo > y_hi) continue;
    Box& b = boxes[scene.object_ids[t]];
    for (int k = 0; k < 3; ++k) {
      const double u = mapU(q[3 * k]), v = mapV(q[3 * k + 2]);
      b.u0 = std::min(b.u0, u), b.u1 = std::max(b.u1, u), b.v0 = std::min(b.v0, v), b.v1 = std::max(b.v1, v);
    }
  }
  std::vector<ObjectFootprint> out;
  for (std::size_t o = 0; o < boxes.size(); ++o) {
    const Box& b = boxes[o];
    const bool moving = o < scene.animation.object_node.size() && scene.animation.object_node[o] >= 0;
    if (b.u0 > b.u1 || moving) continue;
    out.push_back({scene.objects[o].name, b.u0, b.v0, b.u1, b.v1});
  }
  return out;
}

}  // namespace

std::optional<Layout> buildLayout(const Scene& scene, const LayoutOptions& o, Diagnostics& diag) {
  const std::string& file = scene.source_path;
  if (!checkBand(o.walk, "the walk band", file, diag) || !checkBand(o.sight, "the sight band", file, diag))
    return std::nullopt;
  if (!(o.cell_m > 0) || !std::isfinite(o.cell_m)) {
    diag.error(file, 0, "the cell size must be > 0 m (got " + metres(o.cell_m) + "); the default is 0.1");
    return std::nullopt;
  }
  Layout L;
  L.walk = o.walk;
  L.sight = o.sight;
  if (o.floor_y_m) {
    L.floor_y_m = *o.floor_y_m;
    L.floor_auto = false;
  } else {
    auto f = findFloor(scene);
    if (!f) {
      if (!o.options_file.empty())
        diag.error(o.options_file, o.floor_line,
                   "no floor found in " + file + " (no upward-facing horizontal area covers 10 % of the model's "
                   "footprint); give the floor height, e.g. layout: {floor: 0}");
      else
        diag.error(file, 0, "no floor found (no upward-facing horizontal area covers 10 % of the model's "
                            "footprint); give the floor height, e.g. --floor 0");
      return std::nullopt;
    }
    L.floor_y_m = f->y_m;
    L.floor_area_m2 = f->area_m2;
  }

  // Grid: the model's footprint plus the margin, its origin on a multiple of the cell.
  // The bounds are single precision: an edge within 1e-4 cells of a cell boundary is
  // taken to lie on it (a 12.8 m model on 0.1 m cells is 128 cells, not 129).
  const Bounds3f b = scene.bounds();
  const double snap = 1e-4;
  const double u0 = std::floor((mapU(b.min.x) - o.margin_m) / o.cell_m + snap) * o.cell_m;
  const double v0 = std::floor((mapV(b.max.z) - o.margin_m) / o.cell_m + snap) * o.cell_m;
  const double u1 = mapU(b.max.x) + o.margin_m, v1 = mapV(b.min.z) + o.margin_m;
  const double w = std::max(1.0, std::ceil((u1 - u0) / o.cell_m - snap)), h = std::max(1.0, std::ceil((v1 - v0) / o.cell_m - snap));
  if (w > kMaxGridCells || h > kMaxGridCells) {
    const double need = std::max(u1 - u0, v1 - v0) / kMaxGridCells;
    const std::string grid = "a " + metres(o.cell_m) + " cell makes a " + std::to_string(static_cast<long>(w)) + " x " +
                             std::to_string(static_cast<long>(h)) + " grid, over the limit of " +
                             std::to_string(kMaxGridCells) + " a side";
    if (!o.options_file.empty())
      diag.error(o.options_file, o.cell_line,
                 "layout.cell: for " + file + ", " + grid + "; make layout.cell " + metres(need * 1.01) +
                     " or larger (or check units)");
    else
      diag.error(file, 0, grid + "; use --cell " + metres(need * 1.01) + " or larger (or check --units)");
    return std::nullopt;
  }
  {
    // Memory, before the grids are made: what the layouts, their components and clearance,
    // and the guide's search keep per cell.
    std::string why;
    if (!fitsMemoryBudget(w * h * kLayoutBytesPerCell, why)) {
      const double need = o.cell_m * std::sqrt(w * h * kLayoutBytesPerCell / static_cast<double>(memoryBudgetBytes()));
      const std::string grid = "a " + metres(o.cell_m) + " cell makes a " + std::to_string(static_cast<long>(w)) +
                               " x " + std::to_string(static_cast<long>(h)) + " grid, which " + why;
      if (!o.options_file.empty())
        diag.error(o.options_file, o.cell_line,
                   "layout.cell: for " + file + ", " + grid + "; make layout.cell " + metres(need * 1.01) + " or larger");
      else
        diag.error(file, 0, grid + "; use --cell " + metres(need * 1.01) + " or larger");
      return std::nullopt;
    }
  }
  OccupancyGrid g;
  g.origin_u_m = u0, g.origin_v_m = v0, g.cell_m = o.cell_m;
  g.width = static_cast<int>(w), g.height = static_cast<int>(h);
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  L.walk_grid = g;
  L.sight_grid = g;

  auto t0 = std::chrono::steady_clock::now();
  // The two bands side by side (each its own grid; the same bytes as one after the other).
  auto sliceSight = [&] {
    rasterizeBand(scene, L.floor_y_m + o.sight.lo_m, L.floor_y_m + o.sight.hi_m, L.sight_grid);
    L.sight_filled_cells = fillSolidInteriors(scene, L.floor_y_m + 0.5 * (o.sight.lo_m + o.sight.hi_m), L.sight_grid);
  };
  std::thread sight_thread;
  if (workerThreads(2) > 1) sight_thread = std::thread(sliceSight);
  rasterizeBand(scene, L.floor_y_m + o.walk.lo_m, L.floor_y_m + o.walk.hi_m, L.walk_grid);
  L.walk_filled_cells = fillSolidInteriors(scene, L.floor_y_m + 0.5 * (o.walk.lo_m + o.walk.hi_m), L.walk_grid);
  if (sight_thread.joinable()) sight_thread.join();
  else sliceSight();
  L.slice_s = secondsSince(t0);
  const std::size_t walk_blocked = L.walk_grid.blockedCount(), sight_blocked = L.sight_grid.blockedCount();
  if (walk_blocked == 0 && sight_blocked == 0) {
    diag.error(file, 0, "nothing of the model lies in the walk band (floor + " + metres(o.walk.lo_m) + " … " +
                            metres(o.walk.hi_m) + ") or the sight band (floor + " + metres(o.sight.lo_m) +
                            " … " + metres(o.sight.hi_m) + ") above the floor at y = " + metres(L.floor_y_m) +
                            "; check --floor, the bands, --up and --units");
    return std::nullopt;
  }
  if (walk_blocked == 0) diag.warning(file, 0, "nothing of the model lies in the walk band: the guide may walk anywhere");
  if (sight_blocked == 0) diag.warning(file, 0, "nothing of the model lies in the sight band: no line of sight is ever blocked");

  t0 = std::chrono::steady_clock::now();
  L.walk_free = analyseFreeSpace(L.walk_grid);
  L.components_s = secondsSince(t0);
  t0 = std::chrono::steady_clock::now();
  L.walk_polygons = obstaclePolygons(L.walk_grid, 0.5 * o.cell_m);
  L.sight_polygons = obstaclePolygons(L.sight_grid, 0.5 * o.cell_m);
  L.polygons_s = secondsSince(t0);
  L.footprints = footprints(scene, L.floor_y_m + std::min(o.walk.lo_m, o.sight.lo_m),
                            L.floor_y_m + std::max(o.walk.hi_m, o.sight.hi_m));
  return L;
}

}  // namespace tourgen
