// Obstacles that appear during the tour (see world_edits.h).
#include "tourgen/pipeline/world_edits.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "tourgen/base/timing.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/speed_limit.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

/// (x, z) of a map point, for messages.
/// A map point as world (x, z) to the centimetre; a value that rounds to zero is shown as 0.00,
/// never -0.00.
std::string xz(double u, double v) {
  auto cm = [](double a) { return std::fabs(a) < 0.005 ? 0.0 : a; };
  return fmt("(%.2f, %.2f)", cm(mapU(u)), cm(-v));
}

/// The distance from (u, v) to the box [m] (0 inside).
double toBox(const PlannedTour::AppearingBox& b, double u, double v) {
  const double du = std::max({b.u0_m - u, 0.0, u - b.u1_m}), dv = std::max({b.v0_m - v, 0.0, v - b.v1_m});
  return std::hypot(du, dv);
}

/// Blocks every cell of `g` whose square meets the box's interior.
void blockBox(OccupancyGrid& g, const PlannedTour::AppearingBox& b) {
  const double c = g.cell_m;
  const int i0 = std::max(0, static_cast<int>(std::floor((b.u0_m - g.origin_u_m) / c)));
  const int i1 = std::min(g.width - 1, static_cast<int>(std::ceil((b.u1_m - g.origin_u_m) / c)) - 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((b.v0_m - g.origin_v_m) / c)));
  const int j1 = std::min(g.height - 1, static_cast<int>(std::ceil((b.v1_m - g.origin_v_m) / c)) - 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) g.blocked[static_cast<std::size_t>(j) * g.width + i] = 1;
}

double pathLength(const std::vector<GuideSample>& s) {
  double len = 0;
  for (std::size_t k = 1; k < s.size(); ++k) len += std::hypot(s[k].u_m - s[k - 1].u_m, s[k].v_m - s[k - 1].v_m);
  return len;
}

}  // namespace

PipelineStatus applyWorldEdits(PlannedTour& t) {
  const Tour& tour = *t.tour;
  Diagnostics& diag = t.diag;
  if (tour.online_edits.empty()) return PipelineStatus::Ok;
  if (!t.recorded_guide.empty()) {
    diag.error(tour.file, tour.online_edits[0].line,
               "online.edits re-plan the guide's walk round the box; a recorded walk (--guide) cannot be re-planned: "
               "give one or the other");
    return PipelineStatus::BadInput;
  }
  const Layout& layout = *t.layout;
  const double dt = tour.time_step_s;
  std::vector<std::size_t> order(tour.online_edits.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return tour.online_edits[a].at_s < tour.online_edits[b].at_s; });
  OccupancyGrid walk = layout.walk_grid, sight = layout.sight_grid;
  const double U0 = walk.origin_u_m, U1 = U0 + walk.width * walk.cell_m, V0 = walk.origin_v_m, V1 = V0 + walk.height * walk.cell_m;
  t.known_targets.assign(1, targetOf(t.walk));
  for (std::size_t n : order) {
    const OnlineEdit& e = tour.online_edits[n];
    const std::string where = "online.edits[" + std::to_string(n) + "]";
    PlannedTour::AppearingBox b;
    b.at_s = e.at_s, b.u0_m = mapU(e.min_x_m), b.u1_m = mapU(e.max_x_m), b.v0_m = mapV(e.max_z_m), b.v1_m = mapV(e.min_z_m);
    b.height_m = e.height_m, b.label = e.label, b.line = e.line, b.index = static_cast<int>(n);
    b.blocks_sight = e.height_m >= layout.sight.lo_m;
    if (b.u0_m < U0 || b.u1_m > U1 || b.v0_m < V0 || b.v1_m > V1) {
      diag.error(tour.file, e.line,
                 where + ".box " + fmt("[%g, %g, %g, %g]", e.min_x_m, e.min_z_m, e.max_x_m, e.max_z_m) +
                     " is not inside the model's map " + fmt("(x %.1f .. %.1f, z %.1f .. %.1f)", U0, U1, -V1, -V0));
      return PipelineStatus::BadInput;
    }
    const GuidePlan& now = t.walk;
    if (e.at_s > now.duration_s) {
      diag.error(tour.file, e.line,
                 where + ".at " + fmt("%g s is after the tour's end (%.1f s); make it earlier", e.at_s, now.duration_s));
      return PipelineStatus::BadInput;
    }
    b.step = std::min(static_cast<int>(now.samples.size()) - 1, static_cast<int>(std::ceil(e.at_s / dt - 1e-9)));
    blockBox(walk, b);
    if (b.blocks_sight) blockBox(sight, b);
    const GuideSample gs = now.samples[static_cast<std::size_t>(b.step)];
    const double t_at = b.step * dt;
    if (toBox(b, gs.u_m, gs.v_m) < t.gp.radius_m) {
      diag.error(tour.file, e.line,
                 where + fmt(" appears on the guide: at t = %.1f s the guide stands at ", t_at) + xz(gs.u_m, gs.v_m) +
                     ", within its radius of the box; make the box appear elsewhere or at another time");
      return PipelineStatus::Infeasible;
    }
    const auto t0 = std::chrono::steady_clock::now();
    // The stops not reached yet, in order.
    std::vector<std::size_t> rest;
    for (std::size_t s = 0; s < now.stops.size() && s < now.arrival_s.size(); ++s)
      if (now.arrival_s[s] > e.at_s + 1e-9) rest.push_back(s);
    if (rest.empty()) {
      for (std::size_t k = static_cast<std::size_t>(b.step); k < now.samples.size(); ++k)
        if (toBox(b, now.samples[k].u_m, now.samples[k].v_m) < t.gp.radius_m) {
          diag.error(tour.file, e.line,
                     where + fmt(": the guide has no stop left to walk to from t = %.1f s and its walk crosses the box at t = %.1f s",
                                 t_at, now.samples[k].t_s));
          return PipelineStatus::Infeasible;
        }
    } else {
      std::vector<GuideStop> stops;
      for (std::size_t s : rest) stops.push_back(now.stops[s]);
      GuidePlan np;
      for (;;) {
        if (stops.empty()) {
          diag.error(tour.file, e.line,
                     where + fmt(": from t = %.1f s none of the stops left can be reached round the box; the tour ends there",
                                 t_at));
          return PipelineStatus::Infeasible;
        }
        np = planGuide(walk, t.gp, gs.u_m, gs.v_m, gs.heading_rad, stops);
        if (np.status == GuideStatus::Ok) break;
        const int f = np.failed_stop;
        if ((np.status == GuideStatus::StopInObstacle || np.status == GuideStatus::StopUnreachable) && f >= 0 &&
            f < static_cast<int>(stops.size())) {
          diag.warning(tour.file, e.line,
                       where + ": stop " + quoteUserText(stops[static_cast<std::size_t>(f)].label) + " at " +
                           xz(stops[static_cast<std::size_t>(f)].u_m, stops[static_cast<std::size_t>(f)].v_m) +
                           " cannot be reached once the box is there; the guide skips it");
          stops.erase(stops.begin() + f);
          continue;
        }
        diag.error(tour.file, e.line,
                   where + fmt(": at t = %.1f s the guide at ", t_at) + xz(gs.u_m, gs.v_m) +
                       " cannot walk on round the box (too close to it, or shut in)");
        return PipelineStatus::Infeasible;
      }
      if (np.samples.empty() || std::hypot(np.samples[0].u_m - gs.u_m, np.samples[0].v_m - gs.v_m) > 1e-3) {
        diag.error(tour.file, e.line,
                   where + fmt(": at t = %.1f s the guide at ", t_at) + xz(gs.u_m, gs.v_m) +
                       " stands too close to the box to walk on from there");
        return PipelineStatus::Infeasible;
      }
      // The walk up to the step, then the new one (its first sample is the guide there).
      GuidePlan out = now;
      out.samples.resize(static_cast<std::size_t>(b.step));
      out.sample_path_s_m.clear(), out.waits.clear();  // a walk re-planned round the box
      for (GuideSample s : np.samples) {
        s.t_s += t_at;
        out.samples.push_back(s);
      }
      out.stops.clear(), out.arrival_s.clear(), out.departure_s.clear();
      for (std::size_t s = 0; s < now.stops.size() && s < now.arrival_s.size(); ++s)
        if (std::find(rest.begin(), rest.end(), s) == rest.end())
          out.stops.push_back(now.stops[s]), out.arrival_s.push_back(now.arrival_s[s]), out.departure_s.push_back(now.departure_s[s]);
      for (std::size_t s = 0; s < np.stops.size(); ++s)
        out.stops.push_back(np.stops[s]), out.arrival_s.push_back(np.arrival_s[s] + t_at),
            out.departure_s.push_back(np.departure_s[s] + t_at);
      out.pieces.insert(out.pieces.end(), np.pieces.begin(), np.pieces.end());
      out.warnings.insert(out.warnings.end(), np.warnings.begin(), np.warnings.end());
      out.pivots += np.pivots;
      out.min_clearance_m = std::min(out.min_clearance_m, np.min_clearance_m);
      out.length_m = pathLength(out.samples);
      out.duration_s = out.samples.back().t_s;
      t.walk = std::move(out);
    }
    t.stage_times.add("replan_guide", secondsSince(t0));
    t.edits.push_back(b);
    t.walk_after.push_back(walk);
    t.sight_after.push_back(sight);
    t.known_targets.push_back(targetOf(t.walk));
  }
  return PipelineStatus::Ok;
}

PipelineStatus replanCameraAtEdits(PlannedTour& t, const CameraRequest& base, CameraPlan& cam) {
  const Tour& tour = *t.tour;
  Diagnostics& diag = t.diag;
  const double dt = t.op.dt_s;
  for (std::size_t i = 0; i < t.edits.size(); ++i) {
    const PlannedTour::AppearingBox& b = t.edits[i];
    const auto t0 = std::chrono::steady_clock::now();
    const bool reactive = base.kind == PlannerKind::Reactive;  // it follows the walk as it happens
    const std::vector<TargetState>& known = reactive ? t.target : t.known_targets[i + 1];
    const std::size_t k = static_cast<std::size_t>(b.step);
    if (k >= known.size() || k >= cam.steps.size()) continue;
    const std::vector<TargetState> rest(known.begin() + static_cast<std::ptrdiff_t>(k), known.end());
    const CameraStep c = cam.steps[k];
    CameraRequest req = base;
    req.sight = t.sight_index_after[i].get();
    req.target = &rest;
    req.params.start_l_m = c.l_m, req.params.start_alpha_rad = c.alpha_rad;
    for (ViewPreference& p : req.prefs) p.from_s -= k * dt, p.to_s -= k * dt;  // the rest's clock starts at the step
    CameraPlan next = planCamera(req);
    t.stage_times.add("replan_camera", secondsSince(t0));
    const std::string where = "online.edits[" + std::to_string(b.index) + "] (" + quoteUserText(b.label) + ")";
    if (!next.found) {
      diag.error(tour.file, b.line,
                 where + fmt(": once it appears at t = %.1f s, no camera path keeps the guide in view", b.at_s) +
                     (next.fail_step > 0 ? fmt(" past t = %.1f s", (k + next.fail_step) * dt) : std::string()) +
                     "; make it appear elsewhere or widen camera.distance");
      return PipelineStatus::Infeasible;
    }
    if (!reactive && (next.steps[0].i != c.i || next.steps[0].j != c.j)) {
      diag.error(tour.file, b.line,
                 where + fmt(": at t = %.1f s it takes the camera's view of the guide (the camera at ", b.at_s) +
                     xz(c.u_m, c.v_m) + " has no legal configuration left there)");
      return PipelineStatus::Infeasible;
    }
    cam.cells_visited += next.cells_visited, cam.legality_checks += next.legality_checks;
    cam.exact_los_tests += next.exact_los_tests;
    cam.steps.resize(k);
    cam.steps.insert(cam.steps.end(), next.steps.begin(), next.steps.end());
  }
  sumCameraCost(cam, preferencesOf(tour), t.op);
  return PipelineStatus::Ok;
}

void auditAcrossEdits(const PlannedTour& t, CameraPlan& cam) {
  int occluded = 0, vmax = 0;
  const std::vector<TargetState>& target = t.target;
  std::size_t from = 0;
  for (std::size_t s = 0; s <= t.edits.size(); ++s) {
    const std::size_t to = s < t.edits.size() ? static_cast<std::size_t>(t.edits[s].step) : cam.steps.size();
    if (to > from && from < cam.steps.size()) {
      const OccupancyGrid& g = s == 0 ? t.layout->sight_grid : t.sight_after[s - 1];
      CameraPlan part;
      part.steps.assign(cam.steps.begin() + static_cast<std::ptrdiff_t>(from),
                        cam.steps.begin() + static_cast<std::ptrdiff_t>(std::min(to, cam.steps.size())));
      const std::vector<TargetState> sub(target.begin() + static_cast<std::ptrdiff_t>(from),
                                         target.begin() + static_cast<std::ptrdiff_t>(from + part.steps.size()));
      auditCameraPlan(g, sub, t.op, part);
      occluded += part.occluded_steps, vmax += part.vmax_violations;
      std::copy(part.steps.begin(), part.steps.end(), cam.steps.begin() + static_cast<std::ptrdiff_t>(from));
      if (from > 0) {  // the move into the segment
        const CameraStep &a = cam.steps[from - 1], &b = cam.steps[from];
        if (!moveWithinLimit(b.u_m - a.u_m, b.v_m - a.v_m, stepLimit_m(t.op.v_max_mps, t.op.dt_s))) ++vmax;
      }
    }
    from = std::max(from, to);
  }
  cam.occluded_steps = occluded, cam.vmax_violations = vmax;
}

PipelineStatus reportRecedingEscapes(PlannedTour& t) {
  const Tour& tour = *t.tour;
  Diagnostics& diag = t.diag;
  const RecedingStats& st = t.receding;
  const double dt = t.op.dt_s;
  // The box that appeared at `step` nearest the camera at (u, v) (the one over it); -1 if none appeared then.
  auto boxAt = [&](int step, double u, double v) {
    int found = -1;
    double nearest = 1e300;
    for (std::size_t e = 0; e < t.edits.size(); ++e)
      if (t.edits[e].step == step && t.edits[e].blocks_sight && toBox(t.edits[e], u, v) < nearest)
        nearest = toBox(t.edits[e], u, v), found = static_cast<int>(e);
    return found;
  };
  auto name = [&](const PlannedTour::AppearingBox& b) {
    return "online.edits[" + std::to_string(b.index) + "] (" + quoteUserText(b.label) + ")";
  };
  if (st.caught_step >= 0) {
    const int e = boxAt(st.caught_step, st.caught_u_m, st.caught_v_m);
    const std::string what = e >= 0 ? name(t.edits[static_cast<std::size_t>(e)]) : std::string("a box");
    diag.error(tour.file, e >= 0 ? t.edits[static_cast<std::size_t>(e)].line : 0,
               what + fmt(" appears over the receding camera at t = %.1f s (the camera at ", st.caught_step * dt) +
                   xz(st.caught_u_m, st.caught_v_m) +
                   ") and shuts it in: no free position can be reached from there without crossing a wall; make it "
                   "appear elsewhere or at another time");
    return PipelineStatus::Infeasible;
  }
  const std::vector<CameraStep>& steps = t.camera_as_executed.steps;
  for (std::size_t k = 0; k < st.escaping.size() && k < steps.size(); ++k) {
    if (!st.escaping[k] || (k > 0 && st.escaping[k - 1])) continue;
    std::size_t end = k;
    while (end < st.escaping.size() && st.escaping[end]) ++end;  // steps k .. end - 1 on the way out
    const int e = boxAt(static_cast<int>(k), steps[k].u_m, steps[k].v_m);
    if (e < 0) {
      diag.error(tour.file, 0,
                 fmt("internal error: the receding camera is in an obstacle from t = %.1f s, where no box appears", k * dt));
      return PipelineStatus::Internal;
    }
    const PlannedTour::AppearingBox& b = t.edits[static_cast<std::size_t>(e)];
    std::string out = end < steps.size() ? fmt(", out at t = %.1f s at ", end * dt) + xz(steps[end].u_m, steps[end].v_m)
                                         : std::string(", still inside at the tour's end");
    diag.warning(tour.file, b.line,
                 name(b) + fmt(" appears over the receding camera at t = %.1f s (the camera at ", k * dt) +
                     xz(steps[k].u_m, steps[k].v_m) +
                     fmt("): it leaves the box at v_max in %.0f steps (%.1f s)", double(end - k), (end - k) * dt) +
                     out);
  }
  return PipelineStatus::Ok;
}

Scene sceneWithCrates(const Scene& scene, const std::vector<PlannedTour::AppearingBox>& edits, std::size_t count,
                      double floor_y_m) {
  Scene s = scene;
  if (count == 0) return s;
  Material crate;
  crate.diffuse = {0.80f, 0.52f, 0.18f};
  crate.specular = {0.1f, 0.1f, 0.1f};
  s.materials.push_back(crate);
  const uint32_t m = static_cast<uint32_t>(s.materials.size() - 1);
  for (std::size_t e = 0; e < count && e < edits.size(); ++e) {
    const PlannedTour::AppearingBox& b = edits[e];
    s.objects.push_back({b.label});
    const uint32_t o = static_cast<uint32_t>(s.objects.size() - 1);
    // World: x = u, z = -v; from the floor up to its height.
    const float x0 = static_cast<float>(b.u0_m), x1 = static_cast<float>(b.u1_m);
    const float z0 = static_cast<float>(-b.v1_m), z1 = static_cast<float>(-b.v0_m);
    const float y0 = static_cast<float>(floor_y_m), y1 = static_cast<float>(floor_y_m + b.height_m);
    const float c[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                           {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
    const float normals[6][3] = {{0, 0, -1}, {0, 0, 1}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}};
    for (int f = 0; f < 6; ++f)
      for (int tri = 0; tri < 2; ++tri) {
        const int idx[3] = {faces[f][0], faces[f][tri ? 2 : 1], faces[f][tri ? 3 : 2]};
        for (int v : idx) {
          s.positions.push_back(c[v][0]), s.positions.push_back(c[v][1]), s.positions.push_back(c[v][2]);
          s.normals.push_back(normals[f][0]), s.normals.push_back(normals[f][1]), s.normals.push_back(normals[f][2]);
          if (s.has_uvs) s.uvs.push_back(0), s.uvs.push_back(0);
        }
        s.object_ids.push_back(o);
        s.material_ids.push_back(m);
        if (s.one_sided.size() + 1 == s.object_ids.size()) s.one_sided.push_back(1);
      }
  }
  // Crates are still: objects past the animation's table stay where they are (animation.h).
  if (!s.animation.object_node.empty()) s.animation.object_node.resize(s.objects.size(), -1);
  return s;
}

}  // namespace tourgen
