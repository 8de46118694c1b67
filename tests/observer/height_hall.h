#pragma once
// The hall the height tests share (test_heights, test_receding, test_smoothing,
// test_executor_heights): 24 x 16 m (x −12..12, z −8..8; map v = −z), a low wall 1.8 m high
// along x at z = 0 (x −6..6, 0.4 m thick), and an overhead beam (y 2.8..3.2 by default) over
// z −3..−2 (v 2..3) on the wall's far side, from x = −7 to x1. The guide walks along v = −2
// (z = 2) at 1 m/s in 0.2 s steps; a camera preferring α0 = −90° and l0 = 4.5 m stands at
// v = 2.5: behind the wall, under the beam.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "layout/synthetic.h"
#include "observer/small_instances.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/observer.h"

namespace tourgen::test {

struct HeightHall {
  Scene scene;
  OccupancyGrid sight;  ///< the 2D sight layout of the band 1.25..1.75 m, by hand
  HeightColumns columns;
  std::vector<TargetState> target;
  /// The guide from u = u0_m for `steps` steps; the beam from y0 to y1 up to x = beam_x1.
  explicit HeightHall(double u0_m = -5.0, int steps = 51, float beam_y0 = 2.8f, float beam_y1 = 3.2f,
                      float beam_x1 = 7) {
    addFloor(scene, -12, -8, 12, 8);
    addBox(scene, "LowWall", {-6, 0, -0.2f}, {6, 1.8f, 0.2f});
    addBox(scene, "Beam", {-7, beam_y0, -3}, {beam_x1, beam_y1, -2});
    sight.origin_u_m = -12, sight.origin_v_m = -8, sight.cell_m = 0.1, sight.width = 240, sight.height = 160;
    sight.blocked.assign(static_cast<std::size_t>(sight.width) * sight.height, 0);
    block(sight, 60, 78, 179, 81);  // the wall in the band: u −6..6, v −0.2..0.2
    Diagnostics diag;
    auto c = buildHeightColumns(scene, sight, 0.0, HeightColumnsOptions{}, diag);
    EXPECT_TRUE(c);
    if (c) columns = std::move(*c);
    for (int k = 0; k < steps; ++k) target.push_back({u0_m + 0.2 * k, -2.0, 0.0});
  }
};

/// The camera the hall's tests plan: l 1..6 m in 0.1 m, α ±110° in 3°, v_max 3 m/s, dt 0.2 s,
/// radius 0.2 m, starting at l 4.5 m, α −90°, 1.7 m; one height of 1.7 m, or eight levels
/// 1.3..4.1 m 0.4 m apart (vz_max · dt = 2 m/s · 0.2 s: exactly one level a step).
inline ObserverParams heightHallParams(bool levels) {
  constexpr double kDeg = M_PI / 180;
  ObserverParams p;
  p.l_min_m = 1.0, p.l_max_m = 6.0, p.l_step_m = 0.1;
  p.alpha_range_rad = 110 * kDeg, p.alpha_step_rad = 3 * kDeg;
  p.v_max_mps = 3.0, p.dt_s = 0.2, p.camera_radius_m = 0.2;
  p.start_l_m = 4.5, p.start_alpha_rad = -90 * kDeg;
  p.h_min_m = p.h_max_m = p.start_h_m = 1.7;
  p.h_step_m = 0.4, p.vz_max_mps = 2.0;
  if (levels) p.h_min_m = 1.3, p.h_max_m = 4.1;
  return p;
}

}  // namespace tourgen::test
