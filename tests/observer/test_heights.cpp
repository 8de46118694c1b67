// The camera's height as a planned dimension, CT''(t, l, α, h): legality in the height
// columns, the planners over levels, their request checks at the boundary, and one level
// giving the paper's CT''(t, l, α) unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "observer/height_hall.h"
#include "observer/small_instances.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/observer/observer.h"

namespace tourgen {
namespace {

constexpr double kDeg = M_PI / 180;

/// The shared hall (height_hall.h), the guide from u = −5 for 51 steps.
struct Hall : test::HeightHall {
  Hall() : HeightHall(-5.0, 51) {}
};

ObserverParams hallParams() { return test::heightHallParams(false); }

ObserverParams withLevels(ObserverParams p) {
  p.h_min_m = 1.3, p.h_max_m = 4.1, p.h_step_m = 0.4;  // 8 levels
  return p;
}

std::vector<ViewPreference> hallPrefs() {
  ViewPreference w;
  w.l0_m = 4.5, w.alpha0_rad = -90 * kDeg, w.h0_m = 1.7, w.w5 = 0.2;
  return {w};
}

CameraPlan plan(PlannerKind kind, const SightIndex& s, const std::vector<TargetState>& t, const ObserverParams& p,
                int threads = 0) {
  CameraRequest r;
  r.kind = kind, r.sight = &s, r.target = &t, r.params = p, r.prefs = hallPrefs(), r.threads = threads;
  return planCamera(r);
}

double meanAlphaGap(const CameraPlan& c) {
  double sum = 0;
  for (const CameraStep& s : c.steps) sum += std::fabs(s.alpha_rad + 90 * kDeg);
  return sum / c.steps.size();
}

TEST(Heights, CTSpaceCountsLevelsAsRows) {
  ObserverParams p = withLevels(hallParams());
  const CTSpace ct = makeCTSpace(3, p);
  EXPECT_EQ(ct.n_h, 8);
  EXPECT_EQ(ct.rows(), 8 * ct.n_l);
  EXPECT_DOUBLE_EQ(ct.hOf(7), 1.3 + 7 * 0.4);
  EXPECT_EQ(ct.size(), static_cast<std::size_t>(3) * 8 * ct.n_l * ct.n_alpha);
  p.h_max_m = p.h_min_m;  // one level: the paper's CT''
  EXPECT_EQ(makeCTSpace(3, p).n_h, 1);
  EXPECT_EQ(makeCTSpace(3, p).rows(), makeCTSpace(3, p).n_l);
}

TEST(Heights, LegalityInTheColumnsSeesOverTheLowWall) {
  const Hall hall;
  ObserverParams p = withLevels(hallParams());
  SightIndex s(hall.sight, p.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  // The guide at (0, −2); a camera at v = 1.5, between the wall and the beam.
  EXPECT_FALSE(s.sight3d(0, 1.5, 1.7, 0, -2));  // eye height: the 1.8 m wall is in the way
  EXPECT_TRUE(s.sight3d(0, 1.5, 4.1, 0, -2));   // over it
  EXPECT_FALSE(s.sight3d(0, 4, 4.1, 0, -2));    // from beyond the beam: through it (3.17 m at its edge)
  EXPECT_TRUE(s.bodyFree3d(0, 4, 3.0));         // beside the beam
  EXPECT_FALSE(s.bodyFree3d(0, 2.5, 3.0));      // in the beam
  // Under and over it, at the columns' 0.1 m resolution: a body reaching the level that
  // holds the beam's face (2.7..2.8 below, 3.2..3.3 above) counts as touching it.
  EXPECT_TRUE(s.bodyFree3d(0, 2.5, 2.45));   // top 2.65
  EXPECT_FALSE(s.bodyFree3d(0, 2.5, 2.5));   // top 2.7: the level 2.7..2.8
  EXPECT_TRUE(s.bodyFree3d(0, 2.5, 3.55));   // bottom 3.35
  EXPECT_FALSE(s.bodyFree3d(0, 2.5, 3.45));  // bottom 3.25: the level 3.2..3.3
  EXPECT_FALSE(s.bodyFree3d(0, 0, 2.0));     // bottom 1.8 on the wall's top
  EXPECT_TRUE(s.bodyFree3d(0, 0, 2.15));     // bottom 1.95
}

TEST(Heights, LegalityNeverCallsClearWhatTheColumnsCallBlocked) {
  // The planners' lines of sight (one profile of cells per step and angle) and body masks
  // against the columns' own tests, over CT'' cells of a few steps: legal implies the body
  // is free (at the camera radius and at the move radius) and both segments clear; and
  // nearly all of what the columns call clear with the move radius is legal (the profiles
  // are not much coarser than a segment's own cell walk).
  const Hall hall;
  const ObserverParams p = withLevels(hallParams());
  SightIndex s(hall.sight, p.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  const std::vector<TargetState> target = {{0, -2, 0.3}, {-3.3, -1.1, 1.2}, {4.0, -2.5, -2.0}};
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  const Legality L(s, target, ct);
  const double move_radius = std::hypot(p.camera_radius_m, 0.5 * p.v_max_mps * p.dt_s);
  std::size_t legal = 0, clear = 0;
  for (int k = 0; k < ct.steps; ++k)
    for (int h = 0; h < ct.n_h; ++h)
      for (int i = 0; i < ct.n_l; i += 3)
        for (int j = 0; j < ct.n_alpha; ++j) {
          double u, v;
          L.observerAt(k, i, j, u, v);
          const double y = ct.hOf(h), r = p.camera_radius_m;
          const bool seen = s.sight3d(u, v, y, target[k].u_m, target[k].v_m);
          const bool exact = s.bodyFree3d(u, v, y) && seen;
          // The planners test the body with the move radius (Legality::bodyAt).
          const bool exact_move = bodyFree(hall.columns, u, -v, move_radius, y - r, y + r) && seen;
          const bool planned = L.legal(k, i, j, h);
          if (planned) {
            EXPECT_TRUE(exact && exact_move) << k << " " << i << " " << j << " " << h;
          }
          legal += planned, clear += exact_move;
        }
  EXPECT_GT(clear, 1000u);
  EXPECT_GE(legal, clear * 99 / 100);
}

TEST(Heights, PreparedSlicesAnswerAsTheCellWalk) {
  // prepare() decides a slice's lines of sight by the sweep over slopes; a Legality that
  // is not prepared walks each cell's lines. Both must agree on every cell.
  const Hall hall;
  const ObserverParams p = withLevels(hallParams());
  SightIndex s(hall.sight, p.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  const std::vector<TargetState> target = {{0, -2, 0.3}, {-3.3, -1.1, 1.2}, {4.0, -2.5, -2.0}, {-11.5, 7.5, 0.7}};
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), p);
  const Legality walked(s, target, ct), swept(s, target, ct);
  std::size_t legal = 0, differ = 0;
  for (int k = 0; k < ct.steps; ++k) {
    swept.prepare(k, 0, ct.n_alpha - 1);
    for (int h = 0; h < ct.n_h; ++h)
      for (int i = 0; i < ct.n_l; ++i)
        for (int j = 0; j < ct.n_alpha; ++j) {
          const bool a = walked.legal(k, i, j, h), b = swept.legal(k, i, j, h);
          differ += a != b, legal += a;
        }
  }
  EXPECT_GT(legal, 10000u);
  EXPECT_EQ(differ, 0u);
}

TEST(Heights, OneLevelPlansAsThePaperPlannerDoes) {
  // h_min = h_max: n_h = 1, and the plan is the 2D planner's, step for step, whatever the
  // (unused) level step and vertical speed say.
  OccupancyGrid g = test::room(100, 100);
  test::block(g, 60, 20, 61, 80);
  std::vector<TargetState> target;
  for (int k = 0; k < 40; ++k) target.push_back({2.0 + 0.1 * k, 5.0, 0.0});
  ObserverParams a = test::smallParams();
  ObserverParams b = a;
  b.h_min_m = b.h_max_m = b.start_h_m = 2.3, b.h_step_m = 7, b.vz_max_mps = 0.01;
  const SightIndex s(g, a.camera_radius_m);
  for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
    CameraRequest ra, rb;
    ra.kind = rb.kind = kind, ra.sight = rb.sight = &s, ra.target = rb.target = &target;
    ra.params = a, rb.params = b;
    const CameraPlan pa = planCamera(ra), pb = planCamera(rb);
    ASSERT_TRUE(pa.found && pb.found);
    ASSERT_EQ(pa.steps.size(), pb.steps.size());
    EXPECT_EQ(pa.cells_visited, pb.cells_visited);
    EXPECT_EQ(pa.cost.total, pb.cost.total);
    EXPECT_EQ(pb.cost.f5, 0.0);
    for (std::size_t k = 0; k < pa.steps.size(); ++k) {
      EXPECT_EQ(pa.steps[k].i, pb.steps[k].i);
      EXPECT_EQ(pa.steps[k].j, pb.steps[k].j);
      EXPECT_EQ(pb.steps[k].h, 0);
      EXPECT_EQ(pa.steps[k].h_m, 1.7);
      EXPECT_EQ(pb.steps[k].h_m, 2.3);
    }
  }
}

TEST(Heights, LevelsRiseOverTheLowWallAndStayOutOfTheBeam) {
  const Hall hall;
  const ObserverParams flat = hallParams(), levels = withLevels(flat);
  SightIndex s(hall.sight, flat.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  for (PlannerKind kind : {PlannerKind::BestFirst, PlannerKind::Optimal}) {
    const CameraPlan one = plan(kind, s, hall.target, flat);
    const CameraPlan many = plan(kind, s, hall.target, levels);
    ASSERT_TRUE(many.found) << toString(many.status) << " " << many.message;
    ASSERT_EQ(many.steps.size(), hall.target.size());
    // Nearer the preferred side than the camera held at 1.7 m, which must go round.
    if (one.found) {
      EXPECT_LT(meanAlphaGap(many), 0.5 * meanAlphaGap(one)) << (kind == PlannerKind::Optimal ? "optimal" : "best-first");
    }
    bool rose = false;
    for (std::size_t k = 0; k < many.steps.size(); ++k) {
      const CameraStep& c = many.steps[k];
      EXPECT_DOUBLE_EQ(c.h_m, levels.h_min_m + c.h * levels.h_step_m);
      rose |= c.h_m > 1.8;
      // Under the beam (v within 2..3 widened by the radius), the body is below or above it.
      if (std::fabs(c.u_m) < 7.2 && c.v_m > 1.8 && c.v_m < 3.2) {
        EXPECT_TRUE(c.h_m + 0.2 < 2.8 || c.h_m - 0.2 > 3.2) << "step " << k << " h " << c.h_m;
      }
      if (k > 0) {
        EXPECT_LE(std::abs(c.h - many.steps[k - 1].h), 1);
      }
    }
    EXPECT_TRUE(rose);
    CameraPlan audited = many;
    auditCameraPlanInColumns(s, hall.target, levels, audited);
    EXPECT_EQ(audited.occluded_steps, 0);
    EXPECT_EQ(audited.vmax_violations, 0);
    EXPECT_GT(many.cost.f5, 0.0);
  }
}

TEST(Heights, OptimalIsNoWorseThanBestFirstAndIndependentOfThreads) {
  const Hall hall;
  const ObserverParams levels = withLevels(hallParams());
  SightIndex s(hall.sight, levels.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  const CameraPlan bf = plan(PlannerKind::BestFirst, s, hall.target, levels);
  const CameraPlan o1 = plan(PlannerKind::Optimal, s, hall.target, levels, 1);
  const CameraPlan o2 = plan(PlannerKind::Optimal, s, hall.target, levels, 2);
  ASSERT_TRUE(bf.found && o1.found && o2.found);
  EXPECT_LE(o1.cost.total, bf.cost.total + 1e-9);
  ASSERT_EQ(o1.steps.size(), o2.steps.size());
  for (std::size_t k = 0; k < o1.steps.size(); ++k) {
    EXPECT_EQ(o1.steps[k].i, o2.steps[k].i);
    EXPECT_EQ(o1.steps[k].j, o2.steps[k].j);
    EXPECT_EQ(o1.steps[k].h, o2.steps[k].h);
  }
}

TEST(Heights, ReactiveHoldsTheLevelNearestH0) {
  const Hall hall;
  const ObserverParams levels = withLevels(hallParams());
  SightIndex s(hall.sight, levels.camera_radius_m);
  s.setColumns(&hall.columns, 1.3, 1.7);
  const CameraPlan r = plan(PlannerKind::Reactive, s, hall.target, levels);
  ASSERT_TRUE(r.found);
  for (const CameraStep& c : r.steps) EXPECT_DOUBLE_EQ(c.h_m, 1.7);  // h0 1.7 is a level
}

TEST(Heights, RequestChecksAtTheBoundary) {
  const Hall hall;
  ObserverParams p = withLevels(hallParams());
  SightIndex s(hall.sight, p.camera_radius_m);
  SightIndex with(hall.sight, p.camera_radius_m);
  with.setColumns(&hall.columns, 1.3, 1.7);
  const std::vector<TargetState> two(hall.target.begin(), hall.target.begin() + 2);
  // Levels need the columns.
  CameraPlan c = plan(PlannerKind::BestFirst, s, two, p);
  EXPECT_EQ(c.status, CameraStatus::BadRequest);
  EXPECT_NE(c.message.find("height columns"), std::string::npos) << c.message;
  // The level step exactly vz_max dt (0.4 m in 0.2 s at 2 m/s): taken; a hair more: refused.
  EXPECT_TRUE(plan(PlannerKind::BestFirst, with, two, p).found);
  p.vz_max_mps = 1.99;
  c = plan(PlannerKind::BestFirst, with, two, p);
  EXPECT_EQ(c.status, CameraStatus::BadRequest);
  EXPECT_NE(c.message.find("never change level"), std::string::npos) << c.message;
  // 64 levels taken, 65 refused before anything is allocated.
  p = withLevels(hallParams());
  p.h_step_m = 0.01, p.h_min_m = 1.0, p.h_max_m = 1.63;  // 64 levels
  EXPECT_EQ(makeCTSpace(1, p).n_h, 64);
  EXPECT_NE(plan(PlannerKind::BestFirst, with, two, p).status, CameraStatus::TooLarge);
  p.h_max_m = 1.64;  // 65
  c = plan(PlannerKind::BestFirst, with, two, p);
  EXPECT_EQ(c.status, CameraStatus::TooLarge);
  EXPECT_NE(c.message.find("65 height levels"), std::string::npos) << c.message;
  // Non-finite or non-positive heights, a zero step.
  p = withLevels(hallParams());
  p.h_step_m = 0;
  EXPECT_EQ(plan(PlannerKind::BestFirst, with, two, p).status, CameraStatus::BadRequest);
  p = withLevels(hallParams());
  p.h_min_m = 0;
  EXPECT_EQ(plan(PlannerKind::BestFirst, with, two, p).status, CameraStatus::BadRequest);
  p = withLevels(hallParams());
  p.h_max_m = std::nan("");
  EXPECT_EQ(plan(PlannerKind::BestFirst, with, two, p).status, CameraStatus::BadRequest);
}

TEST(Heights, F4CountsALevelChangeAsMotion) {
  ObserverParams p = withLevels(hallParams());
  CameraStep a, b;
  a.l_m = b.l_m = 3, a.alpha_rad = b.alpha_rad = 0, a.h_m = 1.7, b.h_m = 2.1;
  EXPECT_NEAR(f4Distance(p, a, b), 0.4, 1e-12);
  b.h_m = 1.7;
  EXPECT_EQ(f4Distance(p, a, b), 0.0);
  // The divisor grows by the level step: the longest move of the grid with a level change.
  ObserverParams flat = p;
  flat.h_max_m = flat.h_min_m;
  EXPECT_NEAR(f4Range(p), std::hypot(f4Range(flat), 0.4), 1e-12);
  p.f4 = flat.f4 = F4Mode::World;
  EXPECT_NEAR(f4Range(p), std::hypot(p.v_max_mps * p.dt_s, 0.4), 1e-12);
  EXPECT_EQ(f4Range(flat), flat.v_max_mps * flat.dt_s);
}

}  // namespace
}  // namespace tourgen
