// The plan's files: the layouts, guide.csv, camera.csv (and camera_raw.csv, camera_planned.csv,
// online.csv), tour.wrl/x3d, camera_keyframes.json, map.svg/png and its tiles (see pipeline.h).
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "tourgen/base/stage_timer.h"
#include "tourgen/base/units.h"
#include "tourgen/export/layout_files.h"
#include "tourgen/export/map_image.h"
#include "tourgen/export/tour_export.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/online_run.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/plan_csv.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// The tour files' moving parts at every step of `steps` (tour time k · dt, world time +
/// offset), decimated like the paths: each mover, its body's centre and heading; with an
/// embedded model, each of its animated nodes that moves triangles, its delta.
std::vector<TourMovingPart> movingPartsOf(const PlannedTour& t, std::size_t steps, const Scene* embedded) {
  std::vector<TourMovingPart> parts;
  const Tour& tour = *t.tour;
  const double dt = tour.time_step_s, offset = tour.world.time_offset_s, floor = t.layout->floor_y_m;
  KeyframeTolerance tol;
  tol.position_m = 0.005;
  for (const MoverSpec& m : tour.world.movers) {
    TourMovingPart p;
    p.name = m.label, p.mover = true, p.cylinder = m.shape == MoverSpec::Shape::Cylinder;
    p.size_m = {m.size_m[0], m.size_m[1], m.size_m[2]};
    if (m.has_colour) p.rgb = {m.colour[0], m.colour[1], m.colour[2]};
    std::vector<Keyframe> keys;
    for (std::size_t k = 0; k < steps; ++k) {
      const MoverPose q = moverPose(m, k * dt + offset);
      keys.push_back({k * dt, {q.x_m, floor + 0.5 * m.size_m[1], q.z_m}, yawRotation(q.heading_rad)});
    }
    p.keys = decimateKeyframes(keys, tol);
    parts.push_back(std::move(p));
  }
  if (!embedded || embedded->animation.nodes.empty()) return parts;
  const AnimationSet& a = embedded->animation;
  std::vector<std::vector<uint32_t>> by_node(a.nodes.size());
  for (std::size_t tri = 0; tri < embedded->triangleCount(); ++tri) {
    const uint32_t object = embedded->object_ids[tri];
    const int n = object < a.object_node.size() ? a.object_node[object] : -1;
    if (n >= 0) by_node[static_cast<std::size_t>(n)].push_back(static_cast<uint32_t>(tri));
  }
  std::vector<std::vector<Keyframe>> keys(a.nodes.size());
  AnimPose pose;
  for (std::size_t k = 0; k < steps; ++k) {
    evaluateAt(a, k * dt + offset, pose);
    for (std::size_t n = 0; n < a.nodes.size(); ++n)
      if (!by_node[n].empty()) keys[n].push_back(rigidKeyframe(k * dt, pose.node_delta[n].m));
  }
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    if (by_node[n].empty()) continue;
    TourMovingPart p;
    p.name = a.nodes[n].name;
    p.triangles = std::move(by_node[n]);
    p.keys = decimateKeyframes(keys[n], tol);
    parts.push_back(std::move(p));
  }
  return parts;
}

/// tour.wrl, tour.x3d and camera_keyframes.json: the planned poses per step, decimated;
/// what they hold in t.exported.
bool writeTourFiles(PlannedTour& t, const std::string& dir, std::string& why) {
  const GuidePlan& walk = t.walk;
  const CameraPlan& cam = t.camera_as_executed;
  const CameraSpec& cs = t.tour->camera;
  const double floor = t.layout->floor_y_m;
  std::vector<TourPoseSample> samples;
  for (std::size_t k = 0; k < cam.steps.size() && k < walk.samples.size(); ++k) {
    const CameraStep& s = cam.steps[k];
    const GuideSample& g = walk.samples[k];
    double lu, lv;  // as camera.csv
    lookPoint(s.u_m, s.v_m, g.u_m, g.v_m, s.beta_rad, lu, lv, 0.1);
    TourPoseSample p;
    p.t_s = g.t_s;
    p.camera = {s.u_m, floor + s.h_m, -s.v_m};  // at its planned height: the keys' y
    p.look = {lu, floor + cs.look_at_height_m, -lv};
    p.guide = {g.u_m, floor, -g.v_m};
    p.guide_yaw_rad = g.heading_rad;
    samples.push_back(p);
  }
  std::vector<std::string> labels;
  std::vector<double> times;
  for (std::size_t k = 0; k < walk.stops.size(); ++k) {
    labels.push_back(walk.stops[k].label.empty() ? "stop " + std::to_string(k + 1) : walk.stops[k].label);
    times.push_back(0.5 * (walk.arrival_s[k] + walk.departure_s[k]));
  }
  // The model by a URL relative to the output folder (its staging folder is a sibling of
  // the final one, so the same relative path holds there), else an absolute file: URL.
  std::error_code ec;
  const fs::path model = fs::absolute(t.tour->model, ec);
  std::string url = fs::relative(model, fs::absolute(dir, ec), ec).generic_string();
  std::string note;
  if (ec || url.empty()) {
    url = "file://" + model.generic_string();
    note = "the model cannot be reached by a relative URL from the output folder; tour.wrl uses " + url;
  }
  // A URL, not a file name: "m%20x.wrl" must stay that file for browsers and our loader.
  url = urlOfPath(url);
  TourExport e = makeTourExport(samples, labels, times, radians(cs.fov_deg), url, t.tour->name);
  e.has_background = t.scene->has_background;
  e.background_rgb = {t.scene->background_color.x, t.scene->background_color.y, t.scene->background_color.z};
  e.headlight = t.scene->headlight;
  // VRML/X3D browsers inline VRML97 (and X3D), not glTF, OBJ and the rest: those models go
  // into the files as triangles, like any model with --embed-model.
  const bool vrml = t.scene->format == "VRML97";
  if (t.embed_model || !vrml) {
    e.embed = &*t.scene;
    url.clear();
  }
  // Movers, and an embedded model's moving parts, on the tour's clock (an Inlined model's own
  // clocks run on the browser's: said in report.json).
  const AnimationSet& anim = t.scene->animation;
  if (!e.embed || animationProblems(anim, t.scene->objects.size(), t.scene->materials.size()).empty())
    e.moving_parts = movingPartsOf(t, std::min(cam.steps.size(), walk.samples.size()), e.embed);
  PlannedTour::ExportFigures& x = t.exported;
  x.model_url = url, x.warning = note, x.model_embedded = e.embed != nullptr;
  x.moving_parts = e.moving_parts.size();
  x.model_animation = anim.empty() ? "" : e.embed ? "tour clock" : "browser clock";
  x.camera_keys = e.camera.size(), x.camera_steps = e.camera_steps, x.guide_keys = e.guide.size();
  x.position_tolerance_m = e.tol.position_m, x.angle_tolerance_rad = e.tol.angle_rad;
  return writeTourVrml(e, dir + "/tour.wrl", why) && writeTourX3d(e, dir + "/tour.x3d", why) &&
         writeCameraKeyframesJson(e, dir + "/camera_keyframes.json", why);
}

/// map.svg/png's picture: the title, both paths (and the plan under on-line commands), the
/// lines of sight every 4 s, the boxes that appear and the stops.
MapPicture mapPictureOf(const PlannedTour& t) {
  const GuidePlan& plan = t.walk;
  const CameraPlan& cam = t.camera_as_executed;
  char buf[512];
  MapPicture pic;
  for (const GuideSample& s : plan.samples) pic.guide_path.push_back({s.u_m, s.v_m});
  for (const CameraStep& s : cam.steps) pic.camera_path.push_back({s.u_m, s.v_m}), pic.camera_heights_m.push_back(s.h_m);
  const bool by_height = mapShowsHeights(pic);
  std::snprintf(buf, sizeof buf, "%s: the guide (red, %.0f m in %.0f s, %zu stops) and the %s camera (%s, lines of sight every 4 s)",
                t.tour_path.c_str(), plan.length_m, plan.duration_s, plan.stops.size(), t.planner.c_str(),
                by_height ? "coloured by height" : "green");
  pic.title = buf;
  if (!t.online_mode.empty()) {
    for (const CameraStep& s : t.camera_as_planned.steps) pic.planned_camera_path.push_back({s.u_m, s.v_m});
    pic.title += "; as executed under on-line commands (" + t.online_mode + "), the plan dashed in " + (by_height ? "grey" : "blue");
  }
  for (std::size_t k = 0; k < cam.steps.size(); k += static_cast<std::size_t>(std::max(1.0, 4.0 / t.op.dt_s)))
    pic.sight_lines.push_back({{cam.steps[k].u_m, cam.steps[k].v_m}, {plan.samples[k].u_m, plan.samples[k].v_m}});
  for (const PlannedTour::AppearingBox& b : t.edits) {
    std::snprintf(buf, sizeof buf, "%s from %.1f s", b.label.c_str(), b.at_s);
    pic.boxes.push_back({b.u0_m, b.v0_m, b.u1_m, b.v1_m, buf});
  }
  pic.stops.push_back({plan.start_u_m, plan.start_v_m, "", 0});
  for (std::size_t k = 0; k < plan.stops.size(); ++k)
    pic.stops.push_back({plan.stops[k].u_m, plan.stops[k].v_m, plan.stops[k].label, static_cast<int>(k + 1)});
  for (const MoverSpec& m : t.tour->world.movers) {  // world x, z to the map's u = x, v = -z
    MapLane lane;
    for (const auto& [x, z] : m.path_xz_m) lane.path.push_back({x, -z});
    if (m.loop) lane.path.push_back(lane.path.front());
    lane.half_width_m = m.shape == MoverSpec::Shape::Cylinder ? m.size_m[0] : 0.5 * m.size_m[2];
    lane.label = m.label;
    pic.lanes.push_back(std::move(lane));
  }
  for (const GuideWait& w : plan.waits) {
    if (w.duration_s > 0) std::snprintf(buf, sizeof buf, "waited %.1f s for %s", w.duration_s, w.reason.c_str());
    else std::snprintf(buf, sizeof buf, "stopped for %s", w.reason.c_str());
    pic.waits.push_back({w.u_m, w.v_m, buf});
  }
  return pic;
}

/// Every file but the map's (stage "files"), each writer's own reason for a failure in `why`.
bool writeDataFiles(PlannedTour& t, const std::string& dir, std::string& why) {
  const ScopedStageTimer timer(t.stage_times, "files");
  const Layout& layout = *t.layout;
  const GuidePlan& plan = t.walk;
  const CameraSpec& cs = t.tour->camera;
  // Never an errno left by an earlier call: the layout files' writers are stdio ones, so
  // errno is cleared just before them and read just after; the others return theirs in `why`.
  errno = 0;
  const bool layout_ok = writeLayoutFiles(layout, t.tour->model, dir);
  if (!layout_ok && errno != 0) why = std::strerror(errno);  // e.g. "No space left on device"
  auto writeCamera = [&](const CameraPlan& cam, const char* name) {
    return writeCameraCsv(cam, plan, layout.floor_y_m, cs.look_at_height_m, dir + "/" + name, why);
  };
  return layout_ok && writeGuideCsv(plan, layout.floor_y_m, dir + "/guide.csv", why) &&
         writeCamera(t.camera_as_executed, "camera.csv") &&
         (!t.smoothed || writeCamera(t.camera_before_smoothing, "camera_raw.csv")) &&
         (t.online_mode.empty() ||
          (writeCamera(t.camera_as_planned, "camera_planned.csv") && writeOnlineCsv(t, dir + "/online.csv", why))) &&
         writeTourFiles(t, dir, why);
}

/// map.svg, map.png and a large map's tiles (stage "map"), the tiles in t.map_tiles.
bool writeMapFiles(PlannedTour& t, const std::string& dir, std::string& why) {
  const MapPicture pic = mapPictureOf(t);
  const ScopedStageTimer timer(t.stage_times, "map");
  std::vector<MapTile> tiles;
  const bool ok = writeMapPictures(*t.layout, pic, dir + "/map.svg", dir + "/map.png", why, dir + "/map_tiles", &tiles);
  t.map_tiles.clear(), t.map_tile_areas.clear();
  for (const MapTile& m : tiles) {
    t.map_tiles.push_back(m.name);
    t.map_tile_areas.push_back({m.u0_m, m.v0_m, m.u1_m, m.v1_m});
  }
  return ok;
}

}  // namespace

std::string planHeightsError(const PlannedTour& t) {
  std::string why = cameraHeightsError(t.camera_as_executed);
  if (why.empty() && t.smoothed) why = cameraHeightsError(t.camera_before_smoothing);
  if (why.empty() && !t.online_mode.empty()) why = cameraHeightsError(t.camera_as_planned);
  return why;
}

bool writePlanFiles(PlannedTour& t, const std::string& dir, const std::string& shown_as) {
  // Every camera the files show has its planned heights, or no file is written.
  std::string why = planHeightsError(t);
  const bool ok = why.empty() && writeDataFiles(t, dir, why) && writeMapFiles(t, dir, why);
  if (!ok)
    t.diag.error(shown_as.empty() ? dir : shown_as, 0, "cannot write the plan's files" + (why.empty() ? std::string() : " (" + why + ")"));
  return ok;
}

}  // namespace tourgen
