#pragma once
// The exact 3D audit of a plan with camera heights (report.json's "audit3d"): every planned
// step, every move between steps and every rendered frame pose against the model's own
// triangles (TriangleAudit, layout/audit3d.h), not against the height columns the planners
// used. The planners' columns are conservative, so a plan they made should pass with 0; a
// count above 0 is a bug the command reports.
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "tourgen/layout/audit3d.h"
#include "tourgen/observer/observer.h"

namespace tourgen {

struct FramePose;    // tourgen/pipeline/frame_poses.h
struct PlannedTour;  // tourgen/pipeline/pipeline.h

/// What the audit checks a camera against, heights above the floor [m].
struct Audit3dParams {
  double floor_y_m = 0;
  double camera_radius_m = 0.2;       ///< the body: a vertical cylinder from h − r to h + r
  double chest_m = 1.3, head_m = 1.7;  ///< the guide's two points every line of sight must reach
  /// A move's sweep is certified with sub-cylinders enlarged by at most this [m] (the
  /// cover in audit3d_plan.cpp). [Limit: > 0; at most 2^16 sub-cylinders a move, so a
  /// move longer than 2^17 times this is covered more coarsely, still soundly.]
  double sweep_margin_m = 0.02;
};

/// The audit's parameters for a planned tour: its floor (t.layout), the camera's radius, the
/// guide's chest (camera.look_at_height) and head (guide.height − 0.05 m), moves certified
/// to 1 mm. The sight index's two points with height levels (SightIndex::setColumns) are these.
Audit3dParams audit3dParamsOf(const PlannedTour& t);

/// The rule every exact check of a line of sight states (the plan's steps, its frames, and
/// frames.csv's sight_exact): true when both closed segments from `eye` (world) to the guide's
/// chest and head above the map point (guide_u_m, guide_v_m) meet no triangle
/// (TriangleAudit::segmentClear; a non-finite eye, or one outside a ranged audit, is not clear).
bool seesGuide3d(const TriangleAudit& audit, const WorldPoint& eye, double guide_u_m, double guide_v_m,
                 const Audit3dParams& p);

/// seesGuide3d for a frame pose: the eye at camera.eye, the guide at guide_u_m, guide_v_m.
bool frameSeesGuide3d(const TriangleAudit& audit, const FramePose& frame, const Audit3dParams& p);

/// The audit's counts (report.json "audit3d"; ran false: no plan with heights).
struct Audit3dFigures {
  bool ran = false;
  std::size_t triangles = 0, degenerate = 0;  ///< what the audit holds
  int steps = 0, occluded_steps = 0, body_collisions = 0;
  int moves = 0, move_collisions = 0;
  int frames = 0, frame_occluded = 0, frame_collisions = 0;
  double sweep_margin_m = 0;        ///< the params' sweep_margin_m the moves were certified with
  std::size_t sweep_cylinders = 0;  ///< cylinder queries the moves' covers took
  double build_s = 0, audit_s = 0;  ///< the TriangleAudit's build; the checks (steps, moves, frames)
};

/// Audits the plan's steps and the moves between them (fills all but the frames' counts).
/// Step k: the eye at world (u_m, floor + h_m, −v_m) must see the guide's chest and head
/// above target[k] (occluded_steps counts a step with either line blocked) and its body
/// must meet no triangle (body_collisions). Move k → k+1: the body swept along the straight
/// 3D segment between the eyes must be certified free by the cover (move_collisions counts
/// the moves that are not). Touching counts as meeting. A step whose position or height is
/// not finite (h_m NaN: no planner set it) is occluded and colliding, and so are its moves;
/// a step with no target (target shorter than the plan) is occluded. Sets ran = true.
/// O(steps · (log n + nearby triangles) · sub-cylinders per move).
Audit3dFigures auditPlan3d(const TriangleAudit& audit, const CameraPlan& cam, const std::vector<TargetState>& target,
                           const Audit3dParams& p);

/// Audits the rendered frame poses like the steps (camera.eye is the world eye; the guide
/// stands at guide_u_m, guide_v_m on the floor): sets out.frames, frame_occluded,
/// frame_collisions and adds its time to out.audit_s. Only the poses are checked, not the
/// motion between them (frames are interpolated in the guide's frame, not along the moves).
void auditFrames3d(const TriangleAudit& audit, const std::vector<FramePose>& frames, const Audit3dParams& p,
                   Audit3dFigures& out);

/// report.json's "audit3d": every field of the figures under its own name.
nlohmann::json audit3dJson(const Audit3dFigures& f);

}  // namespace tourgen
