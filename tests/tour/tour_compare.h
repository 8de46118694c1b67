#pragma once
// Two Tours compared field by field, the `line` members and `file` aside (test_tour_write.cpp
// and tools/fuzz/fuzz_tour_roundtrip.cpp: what tourYaml writes must read back equal).
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tourgen/tour/tour.h"

namespace tourgen::test {

namespace fs = std::filesystem;

/// Compares two Tours field by field, the `line` members and `file` aside: the names of the
/// fields that differ, and how many were compared.
struct TourDiff {
  int fields = 0;
  std::vector<std::string> differ, same;

  void record(const std::string& name, bool equal) {
    ++fields;
    (equal ? same : differ).push_back(name);
  }
  void num(const std::string& name, double a, double b) {
    record(name, (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b)));
  }
  template <class T>
  void eq(const std::string& name, const T& a, const T& b) {
    record(name, a == b);
  }
  /// Two paths as the file system resolves them name the same existing file.
  void file(const std::string& name, const fs::path& a, const fs::path& b) {
    std::error_code ec;
    record(name, fs::equivalent(a, b, ec) && !ec);
  }
  std::string list() const {
    std::string s;
    for (const std::string& d : differ) s += " " + d;
    return s;
  }
};

/// render.avatar as the renderer opens it (relative to the tour file's folder).
inline fs::path avatarFile(const Tour& t) {
  const fs::path p(t.render.avatar);
  return p.is_relative() ? fs::path(t.file).parent_path() / p : p;
}

inline TourDiff compareTours(const Tour& a, const Tour& b) {
  TourDiff d;
  d.eq("name", a.name, b.name);
  d.file("model", a.model, b.model);
  d.num("units", a.units_m, b.units_m);
  d.eq("up", a.up, b.up);
  d.num("time_step", a.time_step_s, b.time_step_s);
  d.eq("layout.floor given", a.floor_y_m.has_value(), b.floor_y_m.has_value());
  if (a.floor_y_m && b.floor_y_m) d.num("layout.floor", *a.floor_y_m, *b.floor_y_m);
  d.num("layout.cell", a.cell_m, b.cell_m);
  d.num("layout.margin", a.margin_m, b.margin_m);
  for (int i = 0; i < 2; ++i) {
    d.num("layout.walk_band[" + std::to_string(i) + "]", a.walk_band_m[i], b.walk_band_m[i]);
    d.num("layout.sight_band[" + std::to_string(i) + "]", a.sight_band_m[i], b.sight_band_m[i]);
  }
  const GuideSpec &ga = a.guide, &gb = b.guide;
  d.num("guide.radius", ga.radius_m, gb.radius_m);
  d.num("guide.height", ga.height_m, gb.height_m);
  d.num("guide.speed", ga.speed_mps, gb.speed_mps);
  d.num("guide.acceleration", ga.acceleration_mps2, gb.acceleration_mps2);
  d.num("guide.turning_radius", ga.turning_radius_m, gb.turning_radius_m);
  d.num("guide.turn_rate", ga.turn_rate_degps, gb.turn_rate_degps);
  d.num("guide.start.x", ga.start_x_m, gb.start_x_m);
  d.num("guide.start.z", ga.start_z_m, gb.start_z_m);
  d.num("guide.start.heading", ga.start_heading_deg, gb.start_heading_deg);
  d.eq("guide.stops.size", ga.stops.size(), gb.stops.size());
  for (std::size_t k = 0; k < std::min(ga.stops.size(), gb.stops.size()); ++k) {
    const std::string w = "guide.stops[" + std::to_string(k) + "]";
    const TourStop &sa = ga.stops[k], &sb = gb.stops[k];
    d.num(w + ".x", sa.x_m, sb.x_m);
    d.num(w + ".z", sa.z_m, sb.z_m);
    d.num(w + ".dwell", sa.dwell_s, sb.dwell_s);
    d.eq(w + ".label", sa.label, sb.label);
    d.eq(w + ".face given", sa.face_xz_m.has_value(), sb.face_xz_m.has_value());
    if (sa.face_xz_m && sb.face_xz_m) {
      d.num(w + ".face.x", sa.face_xz_m->first, sb.face_xz_m->first);
      d.num(w + ".face.z", sa.face_xz_m->second, sb.face_xz_m->second);
    }
  }
  const GuidePerturbSpec &pa = ga.perturb, &pb = gb.perturb;
  d.eq("guide.perturb given", pa.line != 0, pb.line != 0);  // the pipeline's "perturbed" (report.json, --guide)
  d.eq("guide.perturb.seed", pa.seed, pb.seed);
  d.num("guide.perturb.speed", pa.speed, pb.speed);
  d.num("guide.perturb.every", pa.every_s, pb.every_s);
  d.eq("guide.perturb.pauses", pa.pauses, pb.pauses);
  d.num("guide.perturb.pause", pa.pause_s, pb.pause_s);
  d.eq("guide.perturb.detour", pa.detour, pb.detour);
  d.num("guide.perturb.detour.via.x", pa.via_x_m, pb.via_x_m);
  d.num("guide.perturb.detour.via.z", pa.via_z_m, pb.via_z_m);
  d.eq("guide.perturb.detour.before_stop", pa.before_stop, pb.before_stop);
  const CameraSpec &ca = a.camera, &cb = b.camera;
  d.num("camera.height", ca.height_m, cb.height_m);
  d.num("camera.look_at_height", ca.look_at_height_m, cb.look_at_height_m);
  d.num("camera.fov", ca.fov_deg, cb.fov_deg);
  d.num("camera.framing", ca.framing_deg, cb.framing_deg);
  d.num("camera.radius", ca.radius_m, cb.radius_m);
  d.num("camera.v_max", ca.v_max_mps, cb.v_max_mps);
  d.num("camera.distance.min", ca.l_min_m, cb.l_min_m);
  d.num("camera.distance.neutral", ca.l_neutral_m, cb.l_neutral_m);
  d.num("camera.distance.max", ca.l_max_m, cb.l_max_m);
  d.num("camera.angle.range", ca.angle_range_deg, cb.angle_range_deg);
  d.num("camera.angle.step", ca.angle_step_deg, cb.angle_step_deg);
  d.num("camera.start.distance", ca.start_l_m, cb.start_l_m);
  d.num("camera.start.angle", ca.start_alpha_deg, cb.start_alpha_deg);
  d.eq("camera.f4", ca.f4, cb.f4);
  d.eq("camera.smoothing", ca.smoothing, cb.smoothing);
  d.num("camera.smoothing.max_accel", ca.smooth_max_accel_mps2, cb.smooth_max_accel_mps2);
  d.num("camera.smoothing.max_jerk", ca.smooth_max_jerk_mps3, cb.smooth_max_jerk_mps3);
  d.num("camera.smoothing.time_scale", ca.smooth_time_scale_s, cb.smooth_time_scale_s);
  d.eq("camera.window", ca.window, cb.window);
  d.num("camera.budget_us", ca.budget_us, cb.budget_us);
  d.eq("preferences.size", a.preferences.size(), b.preferences.size());
  for (std::size_t k = 0; k < std::min(a.preferences.size(), b.preferences.size()); ++k) {
    const std::string w = "preferences[" + std::to_string(k) + "]";
    const PreferenceWindow &wa = a.preferences[k], &wb = b.preferences[k];
    d.num(w + ".from", wa.from_s, wb.from_s);
    d.num(w + ".to", wa.to_s, wb.to_s);
    d.num(w + ".l0", wa.l0_m, wb.l0_m);
    d.num(w + ".alpha0", wa.alpha0_deg, wb.alpha0_deg);
    for (int i = 0; i < 4; ++i) d.num(w + ".w[" + std::to_string(i) + "]", wa.w[i], wb.w[i]);
  }
  d.eq("planner", a.planner, b.planner);
  d.eq("online.mode", a.online_mode, b.online_mode);
  d.eq("online.edits.size", a.online_edits.size(), b.online_edits.size());
  for (std::size_t k = 0; k < std::min(a.online_edits.size(), b.online_edits.size()); ++k) {
    const std::string w = "online.edits[" + std::to_string(k) + "]";
    const OnlineEdit &ea = a.online_edits[k], &eb = b.online_edits[k];
    d.num(w + ".at", ea.at_s, eb.at_s);
    d.num(w + ".box.min_x", ea.min_x_m, eb.min_x_m);
    d.num(w + ".box.min_z", ea.min_z_m, eb.min_z_m);
    d.num(w + ".box.max_x", ea.max_x_m, eb.max_x_m);
    d.num(w + ".box.max_z", ea.max_z_m, eb.max_z_m);
    d.num(w + ".height", ea.height_m, eb.height_m);
    d.eq(w + ".label", ea.label, eb.label);
  }
  d.eq("online.commands.size", a.online_commands.size(), b.online_commands.size());
  for (std::size_t k = 0; k < std::min(a.online_commands.size(), b.online_commands.size()); ++k) {
    const std::string w = "online.commands[" + std::to_string(k) + "]";
    const OnlineCommandWindow &wa = a.online_commands[k], &wb = b.online_commands[k];
    d.num(w + ".from", wa.from_s, wb.from_s);
    d.num(w + ".to", wa.to_s, wb.to_s);
    d.num(w + ".distance", wa.dl_m, wb.dl_m);
    d.num(w + ".angle", wa.dalpha_deg, wb.dalpha_deg);
    d.num(w + ".height", wa.dh_m, wb.dh_m);
  }
  d.eq("render.width", a.render.width_px, b.render.width_px);
  d.eq("render.height", a.render.height_px, b.render.height_px);
  d.num("render.fps", a.render.fps, b.render.fps);
  d.num("world.time_offset", a.world.time_offset_s, b.world.time_offset_s);
  d.eq("world.movers.size", a.world.movers.size(), b.world.movers.size());
  for (std::size_t k = 0; k < std::min(a.world.movers.size(), b.world.movers.size()); ++k) {
    const std::string w = "world.movers[" + std::to_string(k) + "]";
    const MoverSpec &ma = a.world.movers[k], &mb = b.world.movers[k];
    d.eq(w + ".label", ma.label, mb.label);
    d.eq(w + ".shape", ma.shape, mb.shape);
    const int dims = ma.shape == MoverSpec::Shape::Box ? 3 : 2;  // a cylinder's third is unused
    for (int i = 0; i < dims; ++i) d.num(w + ".size[" + std::to_string(i) + "]", ma.size_m[i], mb.size_m[i]);
    d.eq(w + ".path.size", ma.path_xz_m.size(), mb.path_xz_m.size());
    for (std::size_t i = 0; i < std::min(ma.path_xz_m.size(), mb.path_xz_m.size()); ++i) {
      d.num(w + ".path[" + std::to_string(i) + "].x", ma.path_xz_m[i].first, mb.path_xz_m[i].first);
      d.num(w + ".path[" + std::to_string(i) + "].z", ma.path_xz_m[i].second, mb.path_xz_m[i].second);
    }
    d.num(w + ".speed", ma.speed_mps, mb.speed_mps);
    d.eq(w + ".loop", ma.loop, mb.loop);
    d.num(w + ".start", ma.start_s, mb.start_s);
    d.eq(w + ".colour given", ma.has_colour, mb.has_colour);
    for (int i = 0; i < 3; ++i) d.num(w + ".colour[" + std::to_string(i) + "]", ma.colour[i], mb.colour[i]);
  }
  d.eq("render.samples", a.render.samples, b.render.samples);
  if (a.render.avatar == "builtin" || b.render.avatar == "builtin") d.eq("render.avatar", a.render.avatar, b.render.avatar);
  else d.file("render.avatar", avatarFile(a), avatarFile(b));
  return d;
}

}  // namespace tourgen::test
