// world.movers for the camera: conservative disks per step for the planners, an exact audit.
#include "tourgen/pipeline/camera_movers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/base/limits.h"
#include "tourgen/pipeline/movers.h"

namespace tourgen {
namespace {

/// The farthest a point of mover m's footprint lies from its centre [m].
double reach_m(const MoverSpec& m) {
  if (m.shape == MoverSpec::Shape::Cylinder) return m.size_m[0];
  return std::hypot(0.5 * m.size_m[0], 0.5 * m.size_m[2]);
}

/// Step k's disk of mover m, or false when it lies farther than reach from the guide.
bool diskAt(const MoverSpec& m, const TargetState& g, double world_t, double dt, double reach, MovingDisk& d) {
  const MoverPose p = moverPose(m, world_t);
  d.u_m = p.x_m, d.v_m = -p.z_m;  // map frame: u = x, v = -z
  d.radius_m = reach_m(m) + 0.5 * m.speed_mps * dt;
  d.top_m = m.size_m[1];
  return std::hypot(d.u_m - g.u_m, d.v_m - g.v_m) <= reach + d.radius_m;
}

/// Whether the segment from a to b (3D: along, across, up) meets the box |x| <= hx, |y| <= hy, 0 <= z <= hz:
/// the slab test, exact.
bool segmentHitsBox(const double a[3], const double b[3], const double lo[3], const double hi[3]) {
  double t0 = 0, t1 = 1;
  for (int c = 0; c < 3; ++c) {
    const double d = b[c] - a[c];
    if (std::fabs(d) < 1e-15) {
      if (a[c] < lo[c] || a[c] > hi[c]) return false;
      continue;
    }
    double ta = (lo[c] - a[c]) / d, tb = (hi[c] - a[c]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

bool movingObstaclesOf(const std::vector<MoverSpec>& movers, const std::vector<TargetState>& target, double dt_s,
                       double time_offset_s, double reach, MovingObstacles& out, std::string& why) {
  std::size_t count = 0;
  MovingDisk d;
  for (std::size_t k = 0; k < target.size(); ++k)
    for (const MoverSpec& m : movers) count += diskAt(m, target[k], k * dt_s + time_offset_s, dt_s, reach, d);
  const double bytes = static_cast<double>(count) * sizeof(MovingDisk) + (target.size() + 1.0) * sizeof(std::size_t);
  if (!fitsMemoryBudget(bytes, why)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the movers near the guide at its %zu steps (%zu disks): ", target.size(), count);
    why = buf + why;
    return false;
  }
  out.first.assign(1, 0);
  out.first.reserve(target.size() + 1);
  out.disks.clear();
  out.disks.reserve(count);
  for (std::size_t k = 0; k < target.size(); ++k) {
    for (const MoverSpec& m : movers)
      if (diskAt(m, target[k], k * dt_s + time_offset_s, dt_s, reach, d)) out.disks.push_back(d);
    out.first.push_back(out.disks.size());
  }
  return true;
}

bool segmentHitsMover(const MoverSpec& m, double world_t_s, double u0, double v0, double y0, double u1, double v1,
                      double y1) {
  const MoverPose p = moverPose(m, world_t_s);
  const double cu = p.x_m, cv = -p.z_m;
  if (m.shape == MoverSpec::Shape::Cylinder) {
    const MovingDisk d{cu, cv, m.size_m[0], m.size_m[1]};
    return segmentHitsMovingDisk(u0, v0, y0, u1, v1, y1, d);
  }
  // The box's own frame: along its heading (counter-clockwise from +u in the map frame), across, up.
  const double fu = std::cos(p.heading_rad), fv = std::sin(p.heading_rad);
  const double a[3] = {(u0 - cu) * fu + (v0 - cv) * fv, -(u0 - cu) * fv + (v0 - cv) * fu, y0};
  const double b[3] = {(u1 - cu) * fu + (v1 - cv) * fv, -(u1 - cu) * fv + (v1 - cv) * fu, y1};
  const double lo[3] = {-0.5 * m.size_m[0], -0.5 * m.size_m[2], 0}, hi[3] = {0.5 * m.size_m[0], 0.5 * m.size_m[2], m.size_m[1]};
  return segmentHitsBox(a, b, lo, hi);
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
