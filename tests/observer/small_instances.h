#pragma once
// Small sight layouts and camera parameters shared by the observer's tests.
#include <cmath>
#include <cstddef>

#include "tourgen/layout/grid.h"
#include "tourgen/observer/observer.h"

namespace tourgen::test {

/// A grid of `w` x `h` cells of 0.1 m with a wall round the edge.
inline OccupancyGrid room(int w, int h) {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = w, g.height = h;
  g.blocked.assign(static_cast<std::size_t>(w) * h, 0);
  for (int i = 0; i < w; ++i) g.blocked[i] = g.blocked[static_cast<std::size_t>(h - 1) * w + i] = 1;
  for (int j = 0; j < h; ++j) g.blocked[static_cast<std::size_t>(j) * w] = g.blocked[static_cast<std::size_t>(j) * w + w - 1] = 1;
  return g;
}

/// Blocks the cells [i0, i1] x [j0, j1].
inline void block(OccupancyGrid& g, int i0, int j0, int i1, int j1) {
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) g.blocked[static_cast<std::size_t>(j) * g.width + i] = 1;
}

/// l 1..4 m in 0.1 m, alpha ±110° in 10° steps, v_max 2 m/s, dt 0.1 s.
inline ObserverParams smallParams() {
  ObserverParams p;
  p.l_min_m = 1.0, p.l_max_m = 4.0, p.l_step_m = 0.1;
  p.alpha_range_rad = 110 * M_PI / 180, p.alpha_step_rad = 10 * M_PI / 180;
  p.v_max_mps = 2.0, p.dt_s = 0.1, p.camera_radius_m = 0.2;
  p.start_l_m = 2.0, p.start_alpha_rad = 0;
  return p;
}

}  // namespace tourgen::test
