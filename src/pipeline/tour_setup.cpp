// From a Tour to each stage's parameters (see tour_setup.h).
#include "tourgen/pipeline/tour_setup.h"

#include <cmath>
#include <cstdio>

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
  return op;
}

std::vector<ViewPreference> preferencesOf(const Tour& t) {
  std::vector<ViewPreference> prefs;
  for (const PreferenceWindow& w : t.preferences) {
    ViewPreference vp;
    vp.from_s = w.from_s, vp.to_s = w.to_s, vp.l0_m = w.l0_m, vp.alpha0_rad = radians(w.alpha0_deg);
    for (int q = 0; q < 4; ++q) vp.w[q] = w.w[q];
    prefs.push_back(vp);
  }
  return prefs;
}

std::vector<TargetState> targetOf(const GuidePlan& walk) {
  std::vector<TargetState> target;
  for (const GuideSample& s : walk.samples) target.push_back({s.u_m, s.v_m, s.heading_rad});
  return target;
}

}  // namespace tourgen
