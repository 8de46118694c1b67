// The exact 3D audit of a plan with heights (audit3d_plan.h): hand-built camera plans and
// frame poses in a hand-built scene of a low box, an overhead beam and a thin wall, checked
// against the model's triangles: lines of sight over the box, bodies in the beam, moves
// swept through the wall, and the boundaries (touching is a hit, NaN is never clear).
// Coordinates on a boundary are binary fractions, so "exactly touching" is exact.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "layout/synthetic.h"
#include "tourgen/pipeline/audit3d_plan.h"
#include "tourgen/pipeline/frame_poses.h"

namespace tourgen {
namespace {

using test::addBox;
using test::addFloor;
using test::addObject;
using test::addQuad;

constexpr double kHair = 1.0 / (1 << 20);  // about 1e-6, exact in binary
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The scene, its floor at world height fy (map u = x, v = -z):
///  a low box x in [1, 2], z in [-1, 1], 1.5 m high (the guide stands at the origin, the
///  camera behind the box at x = 3); an overhead beam x in [5, 7], z in [-0.25, 0.25],
///  from 3 to 3.25 m; a zero-thickness wall x = 10, z in [-1, 1], 3 m high.
Scene lowBoxBeamWall(float fy = 0) {
  Scene s;
  s.source_path = "low-box-beam-wall";
  addFloor(s, -4, -4, 14, 4, fy);
  addBox(s, "LowBox", {1, fy, -1}, {2, fy + 1.5f, 1});
  addBox(s, "Beam", {5, fy + 3, -0.25f}, {7, fy + 3.25f, 0.25f});
  const uint32_t w = addObject(s, "Wall");
  addQuad(s, w, {10, fy, -1}, {10, fy, 1}, {10, fy + 3, 1}, {10, fy + 3, -1});
  return s;
}

TriangleAudit audit(const Scene& s) {
  Diagnostics diag;
  auto a = buildTriangleAudit(s, {}, diag);
  EXPECT_TRUE(a) << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "");
  if (!a) std::abort();
  return std::move(*a);
}

CameraStep step(double u, double v, double h) {
  CameraStep s;
  s.u_m = u, s.v_m = v, s.h_m = h;
  return s;
}

TargetState guideAt(double u, double v) { return {u, v, 0}; }

/// One plan of the given steps, each watching the guide at its own target.
Audit3dFigures run(const TriangleAudit& a, const std::vector<CameraStep>& steps, const std::vector<TargetState>& target,
                   Audit3dParams p = {}) {
  CameraPlan cam;
  cam.steps = steps;
  return auditPlan3d(a, cam, target, p);
}

TEST(Audit3dPlan, ARaisedCameraSeesOverTheLowBoxAOneMetreCameraDoesNot) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  // 4 m up at x = 3: the lines to the chest (1.3 m) and the head (1.7 m) pass 2.2 m and
  // more above the floor where they cross the box.
  Audit3dFigures f = run(a, {step(3, 0, 4.0)}, {guideAt(0, 0)});
  EXPECT_TRUE(f.ran);
  EXPECT_EQ(f.triangles, 2u + 12 + 12 + 2);
  EXPECT_EQ(f.degenerate, 0u);
  EXPECT_EQ(f.steps, 1);
  EXPECT_EQ(f.occluded_steps, 0);
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.moves, 0);
  // 1.0 m up the box hides both points; at today's 1.7 m the chest is still hidden.
  EXPECT_EQ(run(a, {step(3, 0, 1.0)}, {guideAt(0, 0)}).occluded_steps, 1);
  EXPECT_EQ(run(a, {step(3, 0, 1.7)}, {guideAt(0, 0)}).occluded_steps, 1);
  // The plan rising from 1.0 m to 4 m: one occluded step, no body or move collision.
  f = run(a, {step(3, 0, 1.0), step(3, 0, 2.5), step(3, 0, 4.0)}, {guideAt(0, 0), guideAt(0, 0), guideAt(0, 0)});
  EXPECT_EQ(f.steps, 3);
  EXPECT_EQ(f.occluded_steps, 1);
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.moves, 2);
  EXPECT_EQ(f.move_collisions, 0);
  EXPECT_GE(f.audit_s, 0);
}

TEST(Audit3dPlan, HeightsAreAboveTheFloor) {
  // The same scene raised by 0.5 m, audited with floor_y_m = 0.5: the same answers.
  const TriangleAudit a = audit(lowBoxBeamWall(0.5f));
  Audit3dParams p;
  p.floor_y_m = 0.5;
  EXPECT_EQ(run(a, {step(3, 0, 4.0)}, {guideAt(0, 0)}, p).occluded_steps, 0);
  EXPECT_EQ(run(a, {step(3, 0, 2.5)}, {guideAt(0, 0)}, p).occluded_steps, 0);
  EXPECT_EQ(run(a, {step(3, 0, 1.0)}, {guideAt(0, 0)}, p).occluded_steps, 1);
  // Measured from the wrong floor (0), the 2.5 m eye and the chest sit 0.5 m lower against
  // the box (top at 2 m): the chest line crosses its near edge at 1.7 m.
  p.floor_y_m = 0;
  EXPECT_EQ(run(a, {step(3, 0, 2.5)}, {guideAt(0, 0)}, p).occluded_steps, 1);
  p.floor_y_m = 0.5;
  // A body 0.25 m above the floor's own height reaches it only when the floor is where it is.
  p.camera_radius_m = 0.25;
  EXPECT_EQ(run(a, {step(3, 0, 0.25)}, {guideAt(0, 0)}, p).body_collisions, 1);
  EXPECT_EQ(run(a, {step(3, 0, 0.25 + kHair)}, {guideAt(0, 0)}, p).body_collisions, 0);
}

TEST(Audit3dPlan, ABodyInTheBeamCollides) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  // The guide beside the beam, seen along z from in front of it (the lines pass under the beam).
  const TargetState g = guideAt(6, -3);
  Audit3dFigures f = run(a, {step(6, 0, 3.125)}, {g});  // the body's slab holds the beam's faces
  EXPECT_EQ(f.body_collisions, 1);
  EXPECT_EQ(run(a, {step(6, 0, 2.5)}, {g}).body_collisions, 0);  // under it: 2.3 to 2.7 m
  EXPECT_EQ(run(a, {step(6, 0, 3.75)}, {g}).body_collisions, 0);  // over it: 3.55 to 3.95 m
  // Beside it: the axis 0.25 m from its side (r = 0.2).
  EXPECT_EQ(run(a, {step(6, -0.5, 3.125)}, {g}).body_collisions, 0);
  // From under the beam to over it, straight up through it: each step is clear, the move not.
  f = run(a, {step(6, 0, 2.5), step(6, 0, 3.75)}, {g, g});
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.move_collisions, 1);
}

TEST(Audit3dPlan, AMoveThroughAThinWallIsAMoveCollisionWhileBothStepsAreClear) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  // Each step 1 m from the wall's two sides, watching a guide 2 m to its side (lines along z).
  const std::vector<TargetState> g = {guideAt(9, -2), guideAt(11, -2)};
  Audit3dFigures f = run(a, {step(9, 0, 1.7), step(11, 0, 1.7)}, g);
  EXPECT_EQ(f.occluded_steps, 0);
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.moves, 1);
  EXPECT_EQ(f.move_collisions, 1);
  // Over the wall (3 m): body from 3.3 m, clear; from 2.9 m, through its top.
  EXPECT_EQ(run(a, {step(9, 0, 3.5), step(11, 0, 3.5)}, g).move_collisions, 0);
  EXPECT_EQ(run(a, {step(9, 0, 3.1), step(11, 0, 3.1)}, g).move_collisions, 1);
  // Climbing over it: the centre is 3.6 m up when the body's edge reaches x = 10, so the
  // sweep clears the top (3 m) by 0.4 m and more.
  EXPECT_EQ(run(a, {step(9, 0, 2.0), step(11, 0, 6.0)}, g).move_collisions, 0);
  // Climbing too slowly: the sweep clips the wall's top corner although both ends are clear.
  f = run(a, {step(9, 0, 2.0), step(11, 0, 4.6)}, g);
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.move_collisions, 1);
  // Beside it, parallel, 1 m away: certified.
  EXPECT_EQ(run(a, {step(9, 0, 1.7), step(9, -2, 1.7)}, {guideAt(9, -3), guideAt(9, -3)}).move_collisions, 0);
}

TEST(Audit3dPlan, TheSweepCoverIsEnlargedByAtMostTheMargin) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  // A 2 m move parallel to the wall, its body 1/128 m from it. A margin of 0.02 m takes
  // 64 sub-cylinders, enlarged by 1/64 m (> 1/128): not certified (the cover is
  // conservative); a margin of 1/256 m takes 256, enlarged by 1/256 m: certified.
  Audit3dParams p;
  p.camera_radius_m = 0.25;
  const double u = 10 - 0.25 - 1.0 / 128;
  const std::vector<CameraStep> s = {step(u, 0.5, 1.0), step(u, -1.5, 1.0)};
  const std::vector<TargetState> g = {guideAt(u, -3), guideAt(u, -3)};
  p.sweep_margin_m = 0.02;
  Audit3dFigures f = run(a, s, g, p);
  EXPECT_EQ(f.body_collisions, 0);
  EXPECT_EQ(f.move_collisions, 1);
  EXPECT_DOUBLE_EQ(f.sweep_margin_m, 0.02);
  p.sweep_margin_m = 1.0 / 256;
  f = run(a, s, g, p);
  EXPECT_EQ(f.move_collisions, 0);
  EXPECT_GT(f.sweep_cylinders, 64u) << "the cover went below the coarser one's leaves";
  EXPECT_LE(f.sweep_cylinders, 511u) << "bisection never queries more than the 511 nodes of the depth-8 tree";
  // A free move far from everything: certified by its first cylinder.
  p.sweep_margin_m = 0.02;
  f = run(a, {step(3, 0, 4.0), step(3, 0.5, 4.0)}, {guideAt(0, 0), guideAt(0, 0)}, p);
  EXPECT_EQ(f.move_collisions, 0);
  EXPECT_EQ(f.sweep_cylinders, 1u);
  // Not a positive margin: nothing certified.
  p.sweep_margin_m = 0;
  EXPECT_EQ(run(a, {step(3, 0, 4.0), step(3, 0.5, 4.0)}, {guideAt(0, 0), guideAt(0, 0)}, p).move_collisions, 1);
}

TEST(Audit3dPlan, TouchingCountsAsAHit) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  Audit3dParams p;
  p.camera_radius_m = 0.25;
  const TargetState g = guideAt(1.5, -3);
  // On the box's top: the body's bottom exactly at 1.5 m touches it; a hair higher is clear.
  EXPECT_EQ(run(a, {step(1.5, 0, 1.75)}, {g}, p).body_collisions, 1);
  EXPECT_EQ(run(a, {step(1.5, 0, 1.75 + kHair)}, {g}, p).body_collisions, 0);
  // Against the wall's side: the axis exactly r from it; a hair farther.
  EXPECT_EQ(run(a, {step(10.25, 0, 1.0)}, {guideAt(10.25, -3)}, p).body_collisions, 1);
  EXPECT_EQ(run(a, {step(10.25 + kHair, 0, 1.0)}, {guideAt(10.25, -3)}, p).body_collisions, 0);
  // Lines of sight in the box top's plane: the guide's chest and head at 1.5 m, seen from
  // 1.5 m across the box: the lines lie in the top face, across it; a hair higher, clear.
  p.chest_m = p.head_m = 1.5;
  EXPECT_EQ(run(a, {step(3, 0, 1.5)}, {guideAt(0, 0)}, p).occluded_steps, 1);
  p.chest_m = p.head_m = 1.5 + kHair;
  EXPECT_EQ(run(a, {step(3, 0, 1.5 + kHair)}, {guideAt(0, 0)}, p).occluded_steps, 0);
}

TEST(Audit3dPlan, NaNHeightOrAMissingTargetIsNeverClear) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  const TargetState g = guideAt(0, 0);
  // A step no planner set (h_m NaN by default) between two clear ones: occluded, colliding,
  // and both its moves uncertified.
  CameraStep unset;
  unset.u_m = 3, unset.v_m = 0;
  Audit3dFigures f = run(a, {step(3, 0, 4.0), unset, step(3, 0, 4.0)}, {g, g, g});
  EXPECT_EQ(f.steps, 3);
  EXPECT_EQ(f.occluded_steps, 1);
  EXPECT_EQ(f.body_collisions, 1);
  EXPECT_EQ(f.moves, 2);
  EXPECT_EQ(f.move_collisions, 2);
  f = run(a, {step(kNaN, 0, 4.0)}, {g});
  EXPECT_EQ(f.occluded_steps, 1);
  EXPECT_EQ(f.body_collisions, 1);
  // A guide that is not finite, or no target at all for a step: occluded.
  EXPECT_EQ(run(a, {step(3, 0, 4.0)}, {guideAt(kNaN, 0)}).occluded_steps, 1);
  f = run(a, {step(3, 0, 4.0), step(3, 0, 4.0)}, {g});
  EXPECT_EQ(f.occluded_steps, 1);
  EXPECT_EQ(f.body_collisions, 0);
  // An empty plan: ran, nothing counted.
  f = run(a, {}, {});
  EXPECT_TRUE(f.ran);
  EXPECT_EQ(f.steps + f.moves + f.occluded_steps + f.move_collisions, 0);
}

FramePose frame(double x, double y, double z, double guide_u, double guide_v) {
  FramePose f;
  f.camera.eye[0] = x, f.camera.eye[1] = y, f.camera.eye[2] = z;
  f.guide_u_m = guide_u, f.guide_v_m = guide_v;
  f.camera_u_m = x, f.camera_v_m = -z;
  return f;
}

TEST(Audit3dPlan, FramesAreCheckedLikeTheSteps) {
  const TriangleAudit a = audit(lowBoxBeamWall());
  Audit3dFigures f = run(a, {step(3, 0, 4.0)}, {guideAt(0, 0)});
  const double audit_s = f.audit_s;
  const std::vector<FramePose> frames = {
      frame(3, 4.0, 0, 0, 0),     // over the box: sees, free
      frame(3, 1.0, 0, 0, 0),     // behind the box: occluded
      frame(6, 3.125, 0, 6, -3),  // in the beam: colliding, and every line out of it crosses a face
      frame(3, kNaN, 0, 0, 0),    // not finite: occluded and colliding
      frame(3, 1.0, -3, 0, 3),    // world z = -v: the guide at v = 3 stands at z = -3, beside the box
  };
  auditFrames3d(a, frames, {}, f);
  EXPECT_EQ(f.frames, 5);
  EXPECT_EQ(f.frame_occluded, 3);
  EXPECT_EQ(f.frame_collisions, 2);
  EXPECT_GE(f.audit_s, audit_s);
  EXPECT_EQ(f.steps, 1) << "the plan's counts are kept";
  // The guide at v = -3, z = +3: the line from (3, 1, -3) crosses the box (x in [1, 2],
  // z in [-1, 1]) at 1.1 to 1.2 m: occluded.
  auditFrames3d(a, {frame(3, 1.0, -3, 0, -3)}, {}, f);
  EXPECT_EQ(f.frames, 1);
  EXPECT_EQ(f.frame_occluded, 1);
}

TEST(Audit3dPlan, TheJsonNamesEveryField) {
  Audit3dFigures f;
  f.ran = true, f.triangles = 7, f.degenerate = 1, f.steps = 10, f.occluded_steps = 2, f.body_collisions = 3;
  f.moves = 9, f.move_collisions = 4, f.frames = 30, f.frame_occluded = 5, f.frame_collisions = 6;
  f.sweep_margin_m = 0.02, f.sweep_cylinders = 99, f.build_s = 0.5, f.audit_s = 0.25;
  const nlohmann::json j = audit3dJson(f);
  EXPECT_EQ(j.size(), 15u);
  EXPECT_EQ(j["ran"], true);
  EXPECT_EQ(j["triangles"], 7);
  EXPECT_EQ(j["degenerate"], 1);
  EXPECT_EQ(j["steps"], 10);
  EXPECT_EQ(j["occluded_steps"], 2);
  EXPECT_EQ(j["body_collisions"], 3);
  EXPECT_EQ(j["moves"], 9);
  EXPECT_EQ(j["move_collisions"], 4);
  EXPECT_EQ(j["frames"], 30);
  EXPECT_EQ(j["frame_occluded"], 5);
  EXPECT_EQ(j["frame_collisions"], 6);
  EXPECT_EQ(j["sweep_margin_m"], 0.02);
  EXPECT_EQ(j["sweep_cylinders"], 99);
  EXPECT_EQ(j["build_s"], 0.5);
  EXPECT_EQ(j["audit_s"], 0.25);
  EXPECT_EQ(audit3dJson(Audit3dFigures{})["ran"], false);
}

}  // namespace
}  // namespace tourgen
