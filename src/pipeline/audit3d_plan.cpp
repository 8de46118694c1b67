// The exact 3D audit of a plan with camera heights (see audit3d_plan.h).
#include "tourgen/pipeline/audit3d_plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "tourgen/base/timing.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {
namespace {

/// The finest bisection depth of a move's cover: 2^16 sub-cylinders at most.
constexpr int kMaxSweepDepth = 16;

/// Pad [m] on every sub-cylinder's radius and half-height: a sub-centre is computed in
/// doubles, off the true point of the segment by a few ulps (far below this), and the cover
/// must contain the sweep despite it.
constexpr double kRoundingPad_m = 1e-9;

bool finite3(const WorldPoint& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

/// True when the camera's body about `eye` (radius r, from eye.y − r to eye.y + r) meets no
/// triangle. Non-finite input: false (cylinderClear's "cannot know").
bool bodyClear(const TriangleAudit& audit, const WorldPoint& eye, double r) {
  return audit.cylinderClear(eye.x, eye.z, r, eye.y - r, eye.y + r);
}

/// The cover of a move's sweep. The body at parameter t of the segment a + t (b − a) is the
/// cylinder of radius r about (x(t), z(t)) from y(t) − r to y(t) + r. Split [0, 1] into n
/// equal intervals; on one with centre point c every point of the segment lies within
/// s/2 of c horizontally and dy/2 vertically (s, dy: the horizontal and vertical lengths
/// of the move divided by n). So each body of that interval lies inside the cylinder about
/// c of radius r + s/2 from c.y − r − dy/2 to c.y + r + dy/2, and the n such cylinders'
/// union contains the swept body: when all n are clear, no triangle meets the sweep.
/// n = 2^d, with d the least depth giving s/2 and dy/2 <= margin. The cover is searched by
/// bisection from n = 1: a child interval's cylinder lies inside its parent's (its centre
/// is within s/4 of the parent's, its enlargement half the parent's), so a clear parent
/// certifies all its leaves and the verdict is that of the uniform cover of 2^d cylinders,
/// reached with far fewer queries on free moves. `queries` counts cylinder queries.
bool sweepClear(const TriangleAudit& audit, const WorldPoint& a, const WorldPoint& b, double r, double margin_m,
                std::size_t& queries) {
  if (!finite3(a) || !finite3(b) || !(margin_m > 0)) return false;
  const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  const double horizontal_m = std::hypot(dx, dz), vertical_m = std::fabs(dy);
  int depth = 0;
  while (depth < kMaxSweepDepth && std::max(horizontal_m, vertical_m) / std::ldexp(2.0, depth) > margin_m) ++depth;
  struct Span {
    double t0, t1;
    int depth;
  };
  Span stack[2 * kMaxSweepDepth + 2];
  int top = 0;
  stack[top++] = {0, 1, 0};
  while (top > 0) {
    const Span sp = stack[--top];
    const double tc = 0.5 * (sp.t0 + sp.t1), half = 0.5 * (sp.t1 - sp.t0);
    const double hs = horizontal_m * half + kRoundingPad_m, hv = vertical_m * half + kRoundingPad_m;
    const double cx = a.x + tc * dx, cy = a.y + tc * dy, cz = a.z + tc * dz;
    ++queries;
    if (audit.cylinderClear(cx, cz, r + hs, cy - r - hv, cy + r + hv)) continue;
    if (sp.depth >= depth) return false;
    stack[top++] = {tc, sp.t1, sp.depth + 1};
    stack[top++] = {sp.t0, tc, sp.depth + 1};
  }
  return true;
}

}  // namespace

Audit3dParams audit3dParamsOf(const PlannedTour& t) {
  const Tour& tour = *t.tour;
  Audit3dParams p;
  p.floor_y_m = t.layout->floor_y_m, p.camera_radius_m = tour.camera.radius_m;
  p.chest_m = tour.camera.look_at_height_m, p.head_m = tour.guide.height_m - 0.05;
  p.sweep_margin_m = 0.001;
  return p;
}

bool seesGuide3d(const TriangleAudit& audit, const WorldPoint& eye, double guide_u_m, double guide_v_m,
                 const Audit3dParams& p) {
  const WorldPoint chest{guide_u_m, p.floor_y_m + p.chest_m, -guide_v_m};
  const WorldPoint head{guide_u_m, p.floor_y_m + p.head_m, -guide_v_m};
  return audit.segmentClear(eye, chest) && audit.segmentClear(eye, head);
}

bool frameSeesGuide3d(const TriangleAudit& audit, const FramePose& frame, const Audit3dParams& p) {
  const WorldPoint eye{frame.camera.eye[0], frame.camera.eye[1], frame.camera.eye[2]};
  return seesGuide3d(audit, eye, frame.guide_u_m, frame.guide_v_m, p);
}

Audit3dFigures auditPlan3d(const TriangleAudit& audit, const CameraPlan& cam, const std::vector<TargetState>& target,
                           const Audit3dParams& p) {
  const auto t0 = std::chrono::steady_clock::now();
  Audit3dFigures f;
  f.ran = true;
  f.triangles = audit.triangleCount();
  f.degenerate = audit.degenerateCount();
  f.build_s = audit.build_s;
  f.sweep_margin_m = p.sweep_margin_m;
  const double r = p.camera_radius_m;
  std::vector<WorldPoint> eyes;
  eyes.reserve(cam.steps.size());
  for (const CameraStep& s : cam.steps) eyes.push_back({s.u_m, p.floor_y_m + s.h_m, -s.v_m});
  f.steps = static_cast<int>(eyes.size());
  for (std::size_t k = 0; k < eyes.size(); ++k) {
    // segmentClear and cylinderClear answer false for a non-finite eye: a NaN height is never clear.
    const bool sees = k < target.size() && seesGuide3d(audit, eyes[k], target[k].u_m, target[k].v_m, p);
    if (!sees) ++f.occluded_steps;
    if (!bodyClear(audit, eyes[k], r)) ++f.body_collisions;
  }
  for (std::size_t k = 0; k + 1 < eyes.size(); ++k) {
    ++f.moves;
    if (!sweepClear(audit, eyes[k], eyes[k + 1], r, p.sweep_margin_m, f.sweep_cylinders)) ++f.move_collisions;
  }
  f.audit_s = secondsSince(t0);
  return f;
}

void auditFrames3d(const TriangleAudit& audit, const std::vector<FramePose>& frames, const Audit3dParams& p,
                   Audit3dFigures& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.frames = static_cast<int>(frames.size());
  out.frame_occluded = out.frame_collisions = 0;
  for (const FramePose& fp : frames) {
    if (!frameSeesGuide3d(audit, fp, p)) ++out.frame_occluded;
    if (!bodyClear(audit, {fp.camera.eye[0], fp.camera.eye[1], fp.camera.eye[2]}, p.camera_radius_m)) ++out.frame_collisions;
  }
  out.audit_s += secondsSince(t0);
}

nlohmann::json audit3dJson(const Audit3dFigures& f) {
  return {{"ran", f.ran},
          {"triangles", f.triangles},
          {"degenerate", f.degenerate},
          {"steps", f.steps},
          {"occluded_steps", f.occluded_steps},
          {"body_collisions", f.body_collisions},
          {"moves", f.moves},
          {"move_collisions", f.move_collisions},
          {"frames", f.frames},
          {"frame_occluded", f.frame_occluded},
          {"frame_collisions", f.frame_collisions},
          {"sweep_margin_m", f.sweep_margin_m},
          {"sweep_cylinders", f.sweep_cylinders},
          {"build_s", f.build_s},
          {"audit_s", f.audit_s}};
}

}  // namespace tourgen
