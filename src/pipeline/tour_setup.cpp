// From a Tour to each stage's parameters (see tour_setup.h).
#include "tourgen/pipeline/tour_setup.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/base/limits.h"

#include "tourgen/base/units.h"

namespace tourgen {

LoadOptions loadOptionsOf(const Tour& t) {
  LoadOptions lo;
  lo.up = t.up == "y" ? UpAxis::Y : t.up == "z" ? UpAxis::Z : UpAxis::Auto;
  lo.metres_per_unit = t.units_m;
  return lo;
}

std::string worldKeyOf(const Tour& t) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "|%s|%.17g|%d|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g", t.up.c_str(), t.units_m,
                t.floor_y_m ? 1 : 0, t.floor_y_m.value_or(0), t.cell_m, t.margin_m, t.walk_band_m[0], t.walk_band_m[1],
                t.sight_band_m[0], t.sight_band_m[1]);
  return t.model + buf;
}

SmoothingParams smoothingParamsOf(const Tour& t, double fps) {
  SmoothingParams sp;
  const CameraSpec& cs = t.camera;
  sp.max_accel_mps2 = cs.smooth_max_accel_mps2, sp.max_jerk_mps3 = cs.smooth_max_jerk_mps3;
  sp.time_scale_s = cs.smooth_time_scale_s;
  sp.samples_per_step = samplesBetweenSteps(fps > 0 ? fps : t.render.fps, t.time_step_s);
  sp.frame_rate_fps = fps > 0 ? fps : t.render.fps;  // and every frame's own time (smoothing.h)
  return sp;
}

LayoutOptions layoutOptionsOf(const Tour& t) {
  LayoutOptions lo;
  lo.floor_y_m = t.floor_y_m;
  lo.cell_m = t.cell_m;
  lo.margin_m = t.margin_m;
  lo.walk = {t.walk_band_m[0], t.walk_band_m[1]};
  lo.sight = {t.sight_band_m[0], t.sight_band_m[1]};
  lo.options_file = t.file, lo.cell_line = t.cell_line, lo.floor_line = t.floor_line;
  return lo;
}

GuideParams guideParamsOf(const Tour& t) {
  GuideParams gp;
  gp.radius_m = t.guide.radius_m;
  gp.speed_mps = t.guide.speed_mps;
  gp.acceleration_mps2 = t.guide.acceleration_mps2;
  gp.turning_radius_m = t.guide.turning_radius_m;
  gp.turn_rate_radps = radians(t.guide.turn_rate_degps);
  gp.time_step_s = t.time_step_s;
  return gp;
}

std::vector<GuideStop> guideStopsOf(const Tour& t) {
  std::vector<GuideStop> stops;
  for (const TourStop& s : t.guide.stops) {
    GuideStop gs;
    gs.u_m = mapU(s.x_m), gs.v_m = mapV(s.z_m);
    gs.dwell_s = s.dwell_s;
    gs.label = s.label;
    if (s.face_xz_m) gs.face_uv_m = std::make_pair(mapU(s.face_xz_m->first), mapV(s.face_xz_m->second));
    stops.push_back(gs);
  }
  return stops;
}

ObserverParams observerParamsOf(const Tour& t) {
  const CameraSpec& cs = t.camera;
  ObserverParams op;
  op.l_min_m = cs.l_min_m, op.l_max_m = cs.l_max_m, op.l_step_m = t.cell_m;
  op.alpha_range_rad = radians(cs.angle_range_deg), op.alpha_step_rad = radians(cs.angle_step_deg);
  op.v_max_mps = cs.v_max_mps, op.dt_s = t.time_step_s, op.camera_radius_m = cs.radius_m;
  op.start_l_m = cs.start_l_m, op.start_alpha_rad = radians(cs.start_alpha_deg);
  op.f4 = cs.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  // One height (camera.height a number): the 2D planner at it. Levels: planned in 3D.
  op.h_min_m = cs.height_levels ? cs.height_min_m : cs.height_m;
  op.h_max_m = cs.height_levels ? cs.height_max_m : cs.height_m;
  op.h_step_m = cs.height_step_m, op.vz_max_mps = cs.vertical_speed_mps;
  op.start_h_m = cs.height_levels ? cs.height_neutral_m : cs.height_m;
  return op;
}

std::vector<ViewPreference> preferencesOf(const Tour& t) {
  std::vector<ViewPreference> prefs;
  for (const PreferenceWindow& w : t.preferences) {
    ViewPreference vp;
    vp.from_s = w.from_s, vp.to_s = w.to_s, vp.l0_m = w.l0_m, vp.alpha0_rad = radians(w.alpha0_deg);
    for (int q = 0; q < 4; ++q) vp.w[q] = w.w[q];
    vp.h0_m = t.camera.height_levels ? w.h0_m : t.camera.height_m, vp.w5 = w.w5;
    prefs.push_back(vp);
  }
  return prefs;
}

std::vector<TargetState> targetOf(const GuidePlan& walk) {
  std::vector<TargetState> target;
  for (const GuideSample& s : walk.samples) target.push_back({s.u_m, s.v_m, s.heading_rad});
  return target;
}

double walkLowerBound_s(const Tour& t) {
  const GuideSpec& g = t.guide;
  double walked_m = 0, dwell_s = 0;
  double x = g.start_x_m, z = g.start_z_m;
  const auto walkTo = [&](double nx, double nz) {
    // Less two cells: a leg planned on the walk grid may end a cell's diagonal short.
    walked_m += std::max(0.0, std::hypot(nx - x, nz - z) - 2 * t.cell_m);
    x = nx, z = nz;
  };
  for (std::size_t k = 0; k < g.stops.size(); ++k) {
    if (g.perturb.detour && static_cast<int>(k) == g.perturb.before_stop) walkTo(g.perturb.via_x_m, g.perturb.via_z_m);
    walkTo(g.stops[k].x_m, g.stops[k].z_m);
    dwell_s += g.stops[k].dwell_s;
  }
  return dwell_s + walked_m / g.speed_mps;
}

bool checkTourWork(const Tour& t, const std::string& planner, bool recorded_guide, Diagnostics& diag) {
  const GuideSpec& g = t.guide;
  double dwell_s = 0;
  for (const TourStop& s : g.stops) dwell_s += s.dwell_s;
  const double lasts_s = walkLowerBound_s(t);
  const double walked_m = (lasts_s - dwell_s) * g.speed_mps;
  const double steps = std::floor(lasts_s / t.time_step_s) + 1;
  char lasts[240];
  std::snprintf(lasts, sizeof lasts, "the tour lasts at least %.4g s (%zu stop%s: %.4g s of dwells and %.4g m of straight lines at %g m/s)",
                lasts_s, g.stops.size(), g.stops.size() == 1 ? "" : "s", dwell_s, walked_m, g.speed_mps);
  // Named at the key that sizes each figure, as the stages that would refuse it later do:
  // the steps at time_step, the CT'' at the stops (its length comes from them).
  const int stops_line = g.stops_line ? g.stops_line : g.start_line;
  char what[400];
  std::snprintf(what, sizeof what, "time_step: %s, %.4g steps of %g s", lasts, steps, t.time_step_s);
  const std::string change = "; make time_step larger, or the dwells shorter or the tour shorter";
  std::string why;
  if (!(steps <= kMaxGuideSteps)) {
    char limit[64];
    std::snprintf(limit, sizeof limit, "%.4g", kMaxGuideSteps);
    diag.error(t.file, t.time_step_line ? t.time_step_line : stops_line, std::string(what) + ", more than the " + limit + " a plan takes" + change);
    return false;
  }
  if (!fitsMemoryBudget(steps * kBytesPerStep, why)) {
    diag.error(t.file, t.time_step_line ? t.time_step_line : stops_line, std::string(what) + "; that " + why + change);
    return false;
  }
  const std::string kind = planner.empty() ? t.planner : planner;
  if (recorded_guide || kind == "reactive" || kind == "receding") return true;  // no CT'' of the tour's own length
  // The perturbed walk may be quicker than the planned one, by at most 1 + guide.perturb.speed.
  const double ct_steps = std::floor(lasts_s / (1 + g.perturb.speed) / t.time_step_s) + 1;
  const ObserverParams op = observerParamsOf(t);
  const double n_l = std::floor((op.l_max_m - op.l_min_m) / op.l_step_m + 1e-9) + 1;
  const double n_alpha = 2 * std::floor(op.alpha_range_rad / op.alpha_step_rad + 1e-9) + 1;
  const double n_h = static_cast<double>(makeCTSpace(1, op).n_h);  // camera.height's levels (at most 64, checked)
  const double cells = ct_steps * n_l * n_alpha * n_h;
  char ct[240];
  std::snprintf(ct, sizeof ct,
                "the camera cannot be planned with these settings (CT'' would have at least %.4g cells (%.4g steps of %.0f x "
                "%.0f%s)",
                cells, ct_steps, n_l, n_alpha, n_h > 1 ? (" x " + std::to_string(static_cast<int>(n_h)) + " heights").c_str() : "");
  const std::string ct_change = "; " + std::string(lasts) +
                                "); make the dwells shorter, the tour shorter or time_step larger, or camera.distance's range, "
                                "camera.angle.range or layout.cell coarser";
  if (cells > static_cast<double>(kMaxCTCells)) {
    char limit[64];
    std::snprintf(limit, sizeof limit, "%.4g", static_cast<double>(kMaxCTCells));
    diag.error(t.file, stops_line, std::string(ct) + ", more than the " + limit + " the planners take" + ct_change);
    return false;
  }
  if (!fitsMemoryBudget(cells, why)) {  // a byte per cell (planners.cpp)
    diag.error(t.file, stops_line, std::string(ct) + ", which " + why + ct_change);
    return false;
  }
  return true;
}

}  // namespace tourgen
