// world.movers for the camera: conservative bodies per step for the planners, an exact audit.
#include "tourgen/pipeline/camera_movers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/base/limits.h"
#include "tourgen/pipeline/movers.h"

namespace tourgen {
namespace {

/// Mover m's body at world time t exactly (its footprint, from the floor to its height).
MovingBody exactBody(const MoverSpec& m, double world_t) {
  const MoverPose p = moverPose(m, world_t);
  MovingBody b;
  b.u_m = p.x_m, b.v_m = -p.z_m;  // map frame: u = x, v = -z
  b.cos_h = std::cos(p.heading_rad), b.sin_h = std::sin(p.heading_rad);
  b.top_m = m.size_m[1];
  b.round = m.shape == MoverSpec::Shape::Cylinder;
  b.half_length_m = b.round ? m.size_m[0] : 0.5 * m.size_m[0];
  b.half_width_m = b.round ? m.size_m[0] : 0.5 * m.size_m[2];
  return b;
}

/// Checks of the heading across a step's window [t - dt/2, t + dt/2]: a change at any of them
/// makes the step's body round.
constexpr int kHeadingChecks = 9;

/// Step k's body of mover m (observer.h MovingBody), or false when it lies farther than reach
/// from the guide.
bool bodyAt(const MoverSpec& m, const TargetState& g, double world_t, double dt, double reach, MovingBody& b) {
  b = exactBody(m, world_t);
  const double grow = 0.5 * m.speed_mps * dt;
  bool turns = false;
  for (int c = 0; c < kHeadingChecks && !turns && !b.round; ++c) {
    const MoverPose q = moverPose(m, world_t - 0.5 * dt + c * dt / (kHeadingChecks - 1));
    turns = std::fabs(std::remainder(q.heading_rad - std::atan2(b.sin_h, b.cos_h), 2 * M_PI)) > 1e-9;
  }
  if (b.round) {
    b.half_length_m += grow, b.half_width_m += grow;
  } else if (turns) {  // a corner in the window: the footprint's circumscribed disk, grown
    b.round = true;
    b.half_length_m = b.half_width_m = moverReach_m(m) + grow;
  } else {  // along its heading only
    b.half_length_m += grow;
  }
  const double extent = b.round ? b.half_length_m : std::hypot(b.half_length_m, b.half_width_m);
  return std::hypot(b.u_m - g.u_m, b.v_m - g.v_m) <= reach + extent;
}

}  // namespace

bool movingObstaclesOf(const std::vector<MoverSpec>& movers, const std::vector<TargetState>& target, double dt_s,
                       double time_offset_s, double reach, MovingObstacles& out, std::string& why) {
  // Bounded work, estimated first: each mover's pose at a step costs its path's points, and a
  // step's body asks for kHeadingChecks + 1 poses, twice (counted, then filled).
  double points = 0;
  for (const MoverSpec& m : movers) points += static_cast<double>(m.path_xz_m.size());
  const double work = 2.0 * (kHeadingChecks + 1) * points * static_cast<double>(target.size());
  if (work > kMaxMovingObstacleWork) {
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "placing them at the camera's %zu steps (%.0f path points) takes more than %.3g path-point "
                  "evaluations; use fewer path points or movers, or a shorter tour",
                  target.size(), points, kMaxMovingObstacleWork);
    why = buf;
    return false;
  }
  std::size_t count = 0;
  MovingBody b;
  for (std::size_t k = 0; k < target.size(); ++k)
    for (const MoverSpec& m : movers) count += bodyAt(m, target[k], k * dt_s + time_offset_s, dt_s, reach, b);
  const double bytes = static_cast<double>(count) * sizeof(MovingBody) + (target.size() + 1.0) * sizeof(std::size_t);
  if (!fitsMemoryBudget(bytes, why)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the movers near the guide at its %zu steps (%zu bodies): ", target.size(), count);
    why = buf + why;
    return false;
  }
  out.first.assign(1, 0);
  out.first.reserve(target.size() + 1);
  out.bodies.clear();
  out.bodies.reserve(count);
  for (std::size_t k = 0; k < target.size(); ++k) {
    for (const MoverSpec& m : movers)
      if (bodyAt(m, target[k], k * dt_s + time_offset_s, dt_s, reach, b)) out.bodies.push_back(b);
    out.first.push_back(out.bodies.size());
  }
  return true;
}

bool segmentHitsMover(const MoverSpec& m, double world_t_s, double u0, double v0, double y0, double u1, double v1,
                      double y1) {
  return segmentHitsMovingBody(u0, v0, y0, u1, v1, y1, exactBody(m, world_t_s));
}

MoverCameraAudit auditCameraAgainstMovers(const std::vector<MoverSpec>& movers, const std::vector<TargetState>& target,
                                          const std::vector<CameraStep>& steps, double dt_s, double time_offset_s,
                                          double camera_r_m, double one_h_m, double chest_m, double head_m) {
  MoverCameraAudit out;
  for (std::size_t k = 0; k < steps.size() && k < target.size(); ++k) {
    const CameraStep& s = steps[k];
    const double t = k * dt_s + time_offset_s, h = std::isfinite(s.h_m) ? s.h_m : one_h_m;
    bool body = false, sight = false;
    const MoverSpec* which = nullptr;
    for (const MoverSpec& m : movers) {
      const bool b = h - camera_r_m < m.size_m[1] && moverFootprintDistance(m, t, s.u_m, -s.v_m) < camera_r_m;
      const bool v = segmentHitsMover(m, t, s.u_m, s.v_m, h, target[k].u_m, target[k].v_m, chest_m) ||
                     segmentHitsMover(m, t, s.u_m, s.v_m, h, target[k].u_m, target[k].v_m, head_m);
      if ((b || v) && !which) which = &m;
      body |= b, sight |= v;
    }
    out.body_steps += body, out.sight_steps += sight;
    if (which && out.first_step < 0) out.first_step = static_cast<int>(k), out.first_mover = which->label;
  }
  return out;
}

}  // namespace tourgen
