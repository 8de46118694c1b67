// The guide's walk (issue 4): clearance (exact, against the traced obstacle outlines, at
// 10 samples per time step), curvature, speed and acceleration, stops and dwells, and
// the length against an exact visibility-graph reference, on generated layouts and on
// the demo factory.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "guide/reference_path.h"
#include "layout/synthetic.h"
#include "test_paths.h"
#include "tourgen/base/limits.h"
#include "tourgen/guide/guide.h"
#include "tourgen/layout/layout.h"
#include "tourgen/scene/load.h"
#include "tourgen/tour/tour.h"

namespace tourgen {
namespace {

/// Distance from p to the nearest obstacle (edges of the traced outlines; 0 inside).
double polygonClearance(const std::vector<MapPolygon>& polys, double u, double v) {
  double best = 1e300;
  bool inside = false;
  auto ring = [&](const std::vector<MapPoint>& r) {
    bool in = false;
    for (std::size_t k = 0, n = r.size(); k < n; ++k) {
      const MapPoint& a = r[k];
      const MapPoint& b = r[(k + 1) % n];
      const double dx = b.u_m - a.u_m, dy = b.v_m - a.v_m, l2 = dx * dx + dy * dy;
      double t = l2 > 0 ? ((u - a.u_m) * dx + (v - a.v_m) * dy) / l2 : 0;
      t = std::clamp(t, 0.0, 1.0);
      best = std::min(best, std::hypot(u - a.u_m - t * dx, v - a.v_m - t * dy));
      if ((a.v_m > v) != (b.v_m > v) && u < a.u_m + (v - a.v_m) / (b.v_m - a.v_m) * dx) in = !in;
    }
    return in;
  };
  for (const MapPolygon& p : polys) {
    bool in = ring(p.outer);
    for (const auto& h : p.holes) in = in && !ring(h);
    inside |= in;
  }
  return inside ? 0.0 : best;
}

struct Checked {
  double min_clearance = 1e300;
  double length = 0;
};

/// Every property the issue asks of a plan; returns the audited figures.
Checked checkPlan(const GuidePlan& plan, const std::vector<MapPolygon>& outline, const GuideParams& gp,
                  const std::vector<GuideStop>& stops) {
  Checked c;
  EXPECT_EQ(plan.status, GuideStatus::Ok);
  // Geometry: curvature bound, continuity of position and (within a run) heading.
  for (std::size_t k = 0; k < plan.pieces.size(); ++k) {
    const PathPiece& p = plan.pieces[k];
    EXPECT_LE(std::fabs(p.curvature_per_m), 1.0 / gp.turning_radius_m + 1e-9);
    c.length += p.length_m;
    if (k + 1 < plan.pieces.size()) {
      double u, v, h;
      pieceAt(p, p.length_m, u, v, h);
      const PathPiece& q = plan.pieces[k + 1];
      EXPECT_NEAR(u, q.u0_m, 1e-6);
      EXPECT_NEAR(v, q.v0_m, 1e-6);
      double dh = std::remainder(h - q.heading0_rad, 2 * M_PI);
      if (q.leg == p.leg && plan.pivots == 0) {
        EXPECT_NEAR(dh, 0.0, 1e-6) << "heading jumps inside a leg";
      }
    }
  }
  // Clearance: 10 samples per time step of travel at full speed.
  const double ds = gp.speed_mps * gp.time_step_s / 10;
  for (const PathPiece& p : plan.pieces) {
    const int n = std::max(1, static_cast<int>(std::ceil(p.length_m / ds)));
    for (int q = 0; q <= n; ++q) {
      double u, v, h;
      pieceAt(p, p.length_m * q / n, u, v, h);
      c.min_clearance = std::min(c.min_clearance, polygonClearance(outline, u, v));
    }
  }
  EXPECT_GE(c.min_clearance, gp.radius_m - 1e-9);
  // Timing: speed, acceleration, step, stops and dwells.
  const auto& s = plan.samples;
  EXPECT_GE(s.size(), 2u);
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    EXPECT_NEAR(s[k + 1].t_s - s[k].t_s, gp.time_step_s, 1e-9);
    EXPECT_LE(s[k].speed_mps, gp.speed_mps + 1e-9);
    EXPECT_LE(std::fabs(s[k + 1].speed_mps - s[k].speed_mps) / gp.time_step_s, gp.acceleration_mps2 + 1e-6);
    EXPECT_LE(std::hypot(s[k + 1].u_m - s[k].u_m, s[k + 1].v_m - s[k].v_m), gp.speed_mps * gp.time_step_s + 1e-6);
  }
  for (std::size_t k = 0; k < stops.size(); ++k) {
    double nearest = 1e300;
    for (const GuideSample& x : s) nearest = std::min(nearest, std::hypot(x.u_m - plan.stops[k].u_m, x.v_m - plan.stops[k].v_m));
    EXPECT_LE(nearest, 0.05) << "stop " << k;
    EXPECT_GE(plan.departure_s[k] - plan.arrival_s[k], stops[k].dwell_s - 1e-9) << "stop " << k;
    for (const GuideSample& x : s)
      if (x.t_s >= plan.arrival_s[k] + 1e-9 && x.t_s <= plan.departure_s[k] - 1e-9) {
        EXPECT_NEAR(x.u_m, plan.stops[k].u_m, 1e-6);
        EXPECT_NEAR(x.v_m, plan.stops[k].v_m, 1e-6);
      }
  }
  return c;
}

/// A 30 x 20 m room with walls and `boxes` random cell-aligned boxes.
Scene generatedRoom(std::mt19937& rng, int boxes) {
  Scene s;
  s.source_path = "generated";
  test::addFloor(s, 0, 0, 30, 20);
  test::addBox(s, "WallS", {0, 0, 0}, {30, 3, 0.3f});
  test::addBox(s, "WallN", {0, 0, 19.7f}, {30, 3, 20});
  test::addBox(s, "WallW", {0, 0, 0}, {0.3f, 3, 20});
  test::addBox(s, "WallE", {29.7f, 0, 0}, {30, 3, 20});
  std::uniform_int_distribution<int> x(10, 260), z(10, 170), w(8, 40);
  for (int b = 0; b < boxes; ++b) {
    const float x0 = x(rng) / 10.0f + 0.05f, z0 = z(rng) / 10.0f + 0.05f;
    const float x1 = x0 + w(rng) / 10.0f, z1 = z0 + w(rng) / 10.0f;
    test::addBox(s, "Box", {x0, 0, z0}, {std::min(x1, 29.6f), 2.5f, std::min(z1, 19.6f)});
  }
  return s;
}

TEST(Guide, FiftyRandomStopSetsInGeneratedLayouts) {
  std::mt19937 rng(4242);
  GuideParams gp;
  double worst_ratio = 0, sum_ratio = 0;
  std::string worst_case;
  int plans = 0, pivots = 0;
  for (int layout_no = 0; layout_no < 10; ++layout_no) {
    Scene s = generatedRoom(rng, 8);
    Diagnostics diag;
    auto L = buildLayout(s, {}, diag);
    ASSERT_TRUE(L);
    const auto outline = traceBlockedRegions(L->walk_grid);
    const test::ReferencePlanner ref(outline, gp.radius_m, M_PI / 18);
    const ClearanceMap cm(L->walk_grid);
    int made = 0;
    for (int attempt = 0; attempt < 200 && made < 5; ++attempt) {
      // A start and 3 stops at random free places well away from obstacles.
      std::uniform_real_distribution<double> U(1.0, 29.0), V(-19.0, -1.0);
      std::vector<std::pair<double, double>> pts;
      while (pts.size() < 4) {
        const double u = U(rng), v = V(rng);
        if (cm.exactClearance(u, v, 2) >= gp.radius_m + 0.3) pts.push_back({u, v});
      }
      std::vector<GuideStop> stops;
      for (std::size_t k = 1; k < pts.size(); ++k) stops.push_back({pts[k].first, pts[k].second, 1.0 + k, std::nullopt, "s"});
      const GuidePlan plan = planGuide(L->walk_grid, gp, pts[0].first, pts[0].second, 0.3, stops);
      if (plan.status == GuideStatus::StopUnreachable) continue;  // a box wall cut the room
      SCOPED_TRACE("layout " + std::to_string(layout_no) + " attempt " + std::to_string(attempt));
      const Checked c = checkPlan(plan, outline, gp, stops);
      double reference = 0;
      for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
        const double d = ref.shortest({pts[k].first, pts[k].second}, {pts[k + 1].first, pts[k + 1].second});
        ASSERT_GT(d, 0) << "the reference found no way where the planner did";
        reference += d;
      }
      const double ratio = c.length / reference;
      EXPECT_LE(ratio, 1.15) << "length " << c.length << " vs shortest " << reference;
      if (ratio > worst_ratio) {
        char w[256];
        std::snprintf(w, sizeof w, "layout %d, points (%.2f, %.2f) (%.2f, %.2f) (%.2f, %.2f) (%.2f, %.2f)", layout_no,
                      pts[0].first, pts[0].second, pts[1].first, pts[1].second, pts[2].first, pts[2].second,
                      pts[3].first, pts[3].second);
        worst_case = w;
      }
      worst_ratio = std::max(worst_ratio, ratio);
      sum_ratio += ratio;
      pivots += plan.pivots;
      ++plans, ++made;
    }
  }
  EXPECT_GE(plans, 50);
  std::printf("guide on %d random stop sets: length / exact shortest = %.3f mean, %.3f worst (%s); %d pivots\n", plans,
              sum_ratio / plans, worst_ratio, worst_case.c_str(), pivots);
}

TEST(Guide, TheDemoTour) {
  Diagnostics diag;
  auto tour = readTourFile(test::sourcePath("tours/factory-demo.yaml"), diag);
  ASSERT_TRUE(tour);
  auto scene = loadScene(tour->model, {}, diag);
  ASSERT_TRUE(scene);
  auto L = buildLayout(*scene, {}, diag);
  ASSERT_TRUE(L);
  GuideParams gp;
  gp.radius_m = tour->guide.radius_m;
  gp.speed_mps = tour->guide.speed_mps;
  gp.acceleration_mps2 = tour->guide.acceleration_mps2;
  gp.turning_radius_m = tour->guide.turning_radius_m;
  gp.turn_rate_radps = tour->guide.turn_rate_degps * M_PI / 180;
  gp.time_step_s = tour->time_step_s;
  std::vector<GuideStop> stops;
  for (const TourStop& s : tour->guide.stops) {
    GuideStop g{s.x_m, -s.z_m, s.dwell_s, std::nullopt, s.label};
    if (s.face_xz_m) g.face_uv_m = std::make_pair(s.face_xz_m->first, -s.face_xz_m->second);
    stops.push_back(g);
  }
  const GuidePlan plan = planGuide(L->walk_grid, gp, tour->guide.start_x_m, -tour->guide.start_z_m,
                                   tour->guide.start_heading_deg * M_PI / 180, stops);
  ASSERT_EQ(plan.status, GuideStatus::Ok);
  EXPECT_EQ(plan.pivots, 0);
  EXPECT_TRUE(plan.warnings.empty());
  const auto outline = traceBlockedRegions(L->walk_grid);
  const Checked c = checkPlan(plan, outline, gp, stops);
  EXPECT_GE(plan.duration_s, 60.0);
  EXPECT_LE(plan.duration_s, 120.0);
  // The reference on the simplified outlines (fewer corners), with the clearance lowered
  // by their largest deviation (half a cell in L-infinity: 0.05 * sqrt(2) m), so that it
  // stays a lower bound of the shortest path.
  const auto t0 = std::chrono::steady_clock::now();
  const test::ReferencePlanner ref(L->walk_polygons, gp.radius_m - 0.05 * std::sqrt(2.0), M_PI / 9);
  double reference = 0;
  std::vector<std::pair<double, double>> pts{{tour->guide.start_x_m, -tour->guide.start_z_m}};
  for (const GuideStop& s : stops) pts.push_back({s.u_m, s.v_m});
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const double d = ref.shortest({pts[k].first, pts[k].second}, {pts[k + 1].first, pts[k + 1].second});
    ASSERT_GT(d, 0);
    reference += d;
  }
  const double ref_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("demo tour: %.1f m (exact shortest %.1f m, ratio %.3f), %.1f s, min clearance %.3f m; reference %zu nodes, %.2f s\n",
              c.length, reference, c.length / reference, plan.duration_s, c.min_clearance, ref.nodeCount(), ref_s);
  EXPECT_LE(c.length, 1.15 * reference);

  // The legs are planned side by side only while each extra search state fits the memory
  // budget; on one worker (a budget that holds the layout's estimate and no more) the walk
  // is the same.
  const double cells = static_cast<double>(L->walk_grid.width) * L->walk_grid.height;
  setMemoryBudgetBytes(static_cast<std::uint64_t>(cells * (kLayoutBytesPerCell + 1)));
  const GuidePlan alone = planGuide(L->walk_grid, gp, tour->guide.start_x_m, -tour->guide.start_z_m,
                                    tour->guide.start_heading_deg * M_PI / 180, stops);
  setMemoryBudgetBytes(0);
  ASSERT_EQ(alone.status, GuideStatus::Ok);
  ASSERT_EQ(alone.pieces.size(), plan.pieces.size());
  for (std::size_t k = 0; k < plan.pieces.size(); ++k) {
    EXPECT_EQ(alone.pieces[k].u0_m, plan.pieces[k].u0_m) << "piece " << k;
    EXPECT_EQ(alone.pieces[k].v0_m, plan.pieces[k].v0_m) << "piece " << k;
    EXPECT_EQ(alone.pieces[k].length_m, plan.pieces[k].length_m) << "piece " << k;
  }
  ASSERT_EQ(alone.samples.size(), plan.samples.size());
}

TEST(Guide, StopsInObstaclesUnreachableOrNearWalls) {
  Scene s;
  s.source_path = "two-rooms";
  test::addFloor(s, 0, 0, 20, 10);
  test::addBox(s, "WallS", {0, 0, 0}, {20, 3, 0.3f});
  test::addBox(s, "WallN", {0, 0, 9.7f}, {20, 3, 10});
  test::addBox(s, "WallW", {0, 0, 0}, {0.3f, 3, 10});
  test::addBox(s, "WallE", {19.7f, 0, 0}, {20, 3, 10});
  test::addBox(s, "Divider", {9.85f, 0, 0}, {10.15f, 3, 10});  // two closed rooms
  test::addBox(s, "Crate", {4.05f, 0, 4.05f}, {5.95f, 1, 5.95f});
  Diagnostics diag;
  auto L = buildLayout(s, {}, diag);
  ASSERT_TRUE(L);
  GuideParams gp;
  const double su = 2, sv = -2;
  auto plan = planGuide(L->walk_grid, gp, su, sv, 0, {{5, -5, 1, std::nullopt, "in the crate"}});
  EXPECT_EQ(plan.status, GuideStatus::StopInObstacle);
  EXPECT_EQ(plan.failed_stop, 0);
  EXPECT_GT(std::hypot(plan.nearest_free_u_m - 5, plan.nearest_free_v_m + 5), 0.9);  // outside the crate
  plan = planGuide(L->walk_grid, gp, su, sv, 0, {{3, -3, 1, std::nullopt, "a"}, {15, -5, 1, std::nullopt, "next room"}});
  EXPECT_EQ(plan.status, GuideStatus::StopUnreachable);
  EXPECT_EQ(plan.failed_stop, 1);
  EXPECT_LT(plan.nearest_free_u_m, 10.0);  // the nearest point the guide can reach is on its side
  plan = planGuide(L->walk_grid, gp, su, sv, 0, {{8, -0.45, 1, std::nullopt, "at the wall"}});
  ASSERT_EQ(plan.status, GuideStatus::Ok);
  ASSERT_EQ(plan.warnings.size(), 1u);
  EXPECT_NE(plan.warnings[0].find("moved"), std::string::npos);
  const ClearanceMap cm(L->walk_grid);
  EXPECT_GE(cm.exactClearance(plan.stops[0].u_m, plan.stops[0].v_m, 1), gp.radius_m);
  EXPECT_LT(std::hypot(plan.stops[0].u_m - 8, plan.stops[0].v_m + 0.45), 0.6);
}

/// A 10 m x 6 m room (walls one cell thick) and, west of it, a 6 m corridor exactly
/// `corridor_cells` cells wide (0.1 m cells).
OccupancyGrid roomAndCorridor(int corridor_cells) {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 170, g.height = 62;
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 1);
  auto open = [&](int i0, int i1, int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = i0; i < i1; ++i) g.blocked[static_cast<std::size_t>(j) * g.width + i] = 0;
  };
  open(69, 169, 1, 61);                                           // the room
  open(1, 69, 31 - corridor_cells / 2, 31 - corridor_cells / 2 + corridor_cells);  // the corridor
  return g;
}

TEST(Guide, AStartWithNoWayOutIsSaidToBeSoNotInsideAnObstacle) {
  GuideParams gp;
  gp.radius_m = 0.295;
  // The corridor is 0.6 m wide: its middle keeps 0.3 m, more than the radius but less
  // than the r + 1 cm a point the guide walks from must keep: it fits, it cannot walk.
  const OccupancyGrid g = roomAndCorridor(6);
  const std::vector<GuideStop> stops{{12, 3, 1, std::nullopt, "room"}};
  GuidePlan plan = planGuide(g, gp, 1.5, 3.1, 0, stops);
  EXPECT_EQ(plan.status, GuideStatus::StartTooNarrow);
  EXPECT_EQ(plan.failed_stop, -1);
  // The roomier point offered is in the room, not (0, 0).
  EXPECT_GT(plan.nearest_free_u_m, 6.9);
  EXPECT_NEAR(plan.nearest_free_v_m, 3.1, 0.5);
  // A wider corridor is walked.
  plan = planGuide(roomAndCorridor(10), gp, 1.5, 3.1, 0, stops);
  EXPECT_EQ(plan.status, GuideStatus::Ok);
  // A guide wider than every free place: no room anywhere.
  gp.radius_m = 3.5;
  plan = planGuide(g, gp, 10, 3.1, 0, stops);
  EXPECT_EQ(plan.status, GuideStatus::NoRoom);
}

}  // namespace
}  // namespace tourgen
