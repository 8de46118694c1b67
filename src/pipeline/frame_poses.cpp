// Frame poses between planner steps (see frame_poses.h).
#include "tourgen/pipeline/frame_poses.h"

#include "tourgen/observer/smoothing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tourgen {

std::string cameraHeightsError(const CameraPlan& camera) {
  for (std::size_t k = 0; k < camera.steps.size(); ++k) {
    if (std::isfinite(camera.steps[k].h_m)) continue;
    char b[200];
    std::snprintf(b, sizeof b,
                  "internal error: camera step %zu of %zu has no planned height (h_m is not a number): "
                  "the plan holds a step no planner made",
                  k, camera.steps.size());
    return b;
  }
  return "";
}

int frameCount(const GuidePlan& walk, double fps) {
  if (walk.samples.empty() || fps <= 0) return 0;
  return static_cast<int>(std::floor(walk.samples.back().t_s * fps + 1e-9)) + 1;
}

std::vector<FramePose> framePoses(const GuidePlan& walk, const CameraPlan& camera, const SightIndex& sight,
                                  const FramePoseParams& p, int first, int last) {
  std::vector<FramePose> out;
  const int n = static_cast<int>(walk.samples.size());
  if (n == 0 || static_cast<int>(camera.steps.size()) != n || !cameraHeightsError(camera).empty()) return out;
  first = std::max(first, 0), last = std::min(last, frameCount(walk, p.fps));
  // Distance walked up to each sample, for the walk cycle.
  std::vector<double> walked(n, 0.0);
  for (int k = 1; k < n; ++k)
    walked[k] = walked[k - 1] + std::hypot(walk.samples[k].u_m - walk.samples[k - 1].u_m,
                                           walk.samples[k].v_m - walk.samples[k - 1].v_m);
  const double t0 = walk.samples.front().t_s;
  const double dt = n > 1 ? (walk.samples.back().t_s - t0) / (n - 1) : 1.0;
  auto lerp = [](double a, double b, double f) { return a + (b - a) * f; };
  auto lerpAngle = [](double a, double b, double f) { return a + std::remainder(b - a, 2 * M_PI) * f; };
  for (int frame = first; frame < last; ++frame) {
    FramePose fp;
    fp.t_s = frame / p.fps;
    const double s = std::clamp((fp.t_s - t0) / dt, 0.0, n - 1.0);
    const int k = std::min(static_cast<int>(std::floor(s)), n - 2 < 0 ? 0 : n - 2);
    const int k1 = std::min(k + 1, n - 1);
    const double f = n > 1 ? s - k : 0.0;
    const GuideSample &g0 = walk.samples[k], &g1 = walk.samples[k1];
    const CameraStep &c0 = camera.steps[k], &c1 = camera.steps[k1];
    // The guide between samples; the camera in the guide's frame between steps (as the
    // smoother checks it: cameraBetween).
    const double heading = lerpAngle(g0.heading_rad, g1.heading_rad, f);
    const double beta = lerp(c0.beta_rad, c1.beta_rad, f);
    double cu, cv, gu, gv;
    cameraBetween({g0.u_m, g0.v_m, g0.heading_rad}, {g1.u_m, g1.v_m, g1.heading_rad}, c0, c1, f, cu, cv, gu, gv);
    double b = beta, ch = lerp(c0.h_m, c1.h_m, f);
    // As the planners check a step: in the height columns when the index has them.
    const bool in3d = sight.columns() != nullptr;
    auto legal = [&](double u, double v, double h) {
      return in3d ? sight.bodyFree3d(u, v, h) && sight.sight3d(u, v, h, gu, gv)
                  : sight.cameraFree(u, v) && sight.lineOfSight(u, v, gu, gv);
    };
    if (p.keep_given_poses && !legal(cu, cv, ch)) {
      fp.illegal = true;
    } else if (!legal(cu, cv, ch)) {
      // Not legal between two legal steps (a corner cut). In turn: the nearer step's
      // (l, alpha) in the guide's frame now, the other step's; the nearer step's
      // position, the other's; the nearer step's direction from the guide, pulled in
      // towards it. Each at its step's height, checked like the planned steps; when none
      // is legal the nearer step's position and height are kept and the frame flagged.
      fp.snapped = true;
      const CameraStep& near = f < 0.5 ? c0 : c1;
      const CameraStep& other = f < 0.5 ? c1 : c0;
      bool done = false;
      auto take = [&](double u, double v, double h, double beta_rad) {
        if (done || !legal(u, v, h)) return;
        cu = u, cv = v, ch = h, b = beta_rad, done = true;
      };
      for (const CameraStep* c : {&near, &other})
        take(gu + c->l_m * std::cos(heading + M_PI + c->alpha_rad), gv + c->l_m * std::sin(heading + M_PI + c->alpha_rad),
             c->h_m, c->beta_rad);
      take(near.u_m, near.v_m, near.h_m, near.beta_rad);
      take(other.u_m, other.v_m, other.h_m, other.beta_rad);
      const double du = std::cos(heading + M_PI + near.alpha_rad), dv = std::sin(heading + M_PI + near.alpha_rad);
      const double l_min = sight.cameraRadius() + sight.grid().cell_m;
      for (double l = near.l_m - 0.05; !done && l >= l_min; l -= 0.05)
        take(gu + l * du, gv + l * dv, near.h_m, near.beta_rad);
      if (!done) cu = near.u_m, cv = near.v_m, ch = near.h_m, b = near.beta_rad, fp.illegal = true;
    }
    fp.camera_u_m = cu, fp.camera_v_m = cv, fp.guide_u_m = gu, fp.guide_v_m = gv, fp.camera_h_m = ch;
    // World: x = u, z = -v; the eye at its height, the look point at the look-at height, as
    // camera.csv's (the pitch follows).
    double lu, lv;
    lookPoint(cu, cv, gu, gv, b, lu, lv, 0.1);
    RenderCamera& rc = fp.camera;
    rc.eye[0] = cu, rc.eye[1] = p.floor_y_m + ch, rc.eye[2] = -cv;
    rc.target[0] = lu, rc.target[1] = p.floor_y_m + p.look_at_height_m, rc.target[2] = -lv;
    rc.fov_y_rad = p.fov_y_rad;
    rc.far_m = p.far_m;
    // The avatar: feet on the floor, the walk cycle from the distance walked.
    const double speed = lerp(g0.speed_mps, g1.speed_mps, f);
    fp.guide.x_m = gu, fp.guide.y_m = p.floor_y_m, fp.guide.z_m = -gv;
    fp.guide.heading_rad = heading;
    fp.guide.phase_rad = M_PI * lerp(walked[k], walked[k1], f) / p.step_length_m;
    fp.guide.stride = std::clamp(speed / p.walk_speed_mps, 0.0, 1.0);
    out.push_back(fp);
  }
  return out;
}

}  // namespace tourgen
