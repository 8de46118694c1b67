#pragma once
// The exact 3D audit of a plan with camera heights (report.json's "audit3d"): every planned
// step, every move between steps and every rendered frame pose against the model's own
// triangles (TriangleAudit, layout/audit3d.h), not against the height columns the planners
// used. The planners' columns are conservative, so a plan they made should pass with 0; a
// count above 0 is a bug the command reports.
#include <cstddef>
#include <vector>

#include "tourgen/layout/audit3d.h"
#include "tourgen/observer/observer.h"

namespace tourgen {

struct FramePose;  // tourgen/pipeline/frame_poses.h

/// What the audit checks a camera against, heights above the floor [m].
struct Audit3dParams {
  double floor_y_m = 0;
  double camera_radius_m = 0.2;       ///< the body: a vertical cylinder from h − r to h + r
  double chest_m = 1.3, head_m = 1.7;  ///< the guide's two points every line of sight must reach
};

/// The audit's counts (report.json "audit3d"; ran false: no plan with heights).
struct Audit3dFigures {
  bool ran = false;
  std::size_t triangles = 0, degenerate = 0;  ///< what the audit holds
  int steps = 0, occluded_steps = 0, body_collisions = 0;
  int moves = 0, move_collisions = 0;
  int frames = 0, frame_occluded = 0, frame_collisions = 0;
  double build_s = 0, audit_s = 0;
};

}  // namespace tourgen
