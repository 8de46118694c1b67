// report.json's figures of a planned tour (see plan_report.h).
#include "tourgen/pipeline/plan_report.h"

#include <algorithm>

#include "tourgen/base/timing.h"
#include "tourgen/base/units.h"
#include "tourgen/observer/receding.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/online_run.h"

namespace tourgen {
namespace {

using Json = nlohmann::json;

/// "guide": the walk's figures, its stops and how the guide moved along it.
Json guideReport(const PlannedTour& t) {
  const GuidePlan& plan = t.walk;
  Json stops_json = Json::array();
  for (std::size_t k = 0; k < plan.stops.size(); ++k)
    stops_json.push_back({{"label", plan.stops[k].label},
                          {"position_xz_m", {plan.stops[k].u_m, -plan.stops[k].v_m}},
                          {"arrival_s", plan.arrival_s[k]},
                          {"departure_s", plan.departure_s[k]}});
  Json guide = {{"length_m", plan.length_m},       {"duration_s", plan.duration_s},
                {"min_clearance_m", plan.min_clearance_m}, {"radius_m", t.gp.radius_m},
                {"pivots", plan.pivots},            {"pieces", plan.pieces.size()},
                {"samples", plan.samples.size()},   {"stops", stops_json},
                {"warnings", plan.warnings}};
  // The waits for world.movers (guide_waits.h): where, when, how long and for which mover.
  Json waits = Json::array();
  for (const GuideWait& w : plan.waits)
    waits.push_back({{"for", w.reason}, {"t_s", w.t_s}, {"duration_s", w.duration_s},
                     {"at", {w.u_m, -w.v_m}}, {"path_s_m", w.path_s_m}});
  guide["waits"] = waits;
  const GuidePerturbSpec& q = t.tour->guide.perturb;
  guide["motion"] = !t.recorded_guide.empty() ? Json{{"recorded", t.recorded_guide}}
                    : q.line ? Json{{"perturbed", {{"seed", q.seed}, {"speed", q.speed}, {"every_s", q.every_s},
                                                   {"pauses", q.pauses}, {"pause_s", q.pause_s}, {"detour", q.detour}}}}
                             : Json("as planned");
  return guide;
}

/// "camera"'s figures of the search: the planner, CT'''s size and the work done, the lines of
/// sight, the cost (equation 1), the audit and the view distances.
Json cameraSearchReport(const PlannedTour& t) {
  const CameraPlan& cam = t.camera_as_executed;
  const ObserverParams& op = t.op;
  const DistanceMap* dm = t.dm.get();
  double l_sum = 0, l_min_seen = 1e300;
  for (const CameraStep& s : cam.steps) l_sum += s.l_m, l_min_seen = std::min(l_min_seen, s.l_m);
  return {{"planner", t.planner},
          {"status", toString(cam.status)},
          {"f4", op.f4 == F4Mode::World ? "world" : "paper"},
          {"ct_cells", static_cast<double>(cam.steps.size()) * makeCTSpace(1, op).n_l * makeCTSpace(1, op).n_alpha},
          {"cells_visited", cam.cells_visited},
          {"legality_checks", cam.legality_checks},
          {"exact_segment_tests", cam.exact_los_tests},
          {"distance_map_build_s", dm ? dm->buildSeconds() : 0.0},
          {"distance_map_bins", dm ? dm->bins() : 0},
          {"lines_of_sight", dm ? "distance map, then exact rays"
                                : t.sight->exactRays() ? "exact rays (no distance map at this size)"
                                                       : "exact segment tests"},
          {"sight_index_build_s", t.sight->buildSeconds()},
          {"plan_s", cam.plan_s},
          {"cost", {{"w2_f2", cam.cost.f2}, {"w3_f3", cam.cost.f3}, {"w4_f4", cam.cost.f4}, {"total", cam.cost.total}}},
          {"occluded_steps", cam.occluded_steps},
          {"vmax_violations", cam.vmax_violations},
          {"view_distance_m", {{"min", l_min_seen}, {"mean", cam.steps.empty() ? 0.0 : l_sum / cam.steps.size()}}}};
}

/// "camera" "receding": the window, budget and predictor, and how well it kept the guide.
Json recedingReport(const PlannedTour& t) {
  const CameraPlan& cam = t.camera_as_executed;
  const CameraSpec& cs = t.tour->camera;
  const RecedingStats& rs = t.receding;
  const StepTimes st = summarizeStepTimes(rs.step_us);
  return {{"window", cs.window == 0 ? Json("whole") : Json(cs.window)},
          {"budget_us", cs.budget_us},
          {"predictor", "constant speed and turn rate"},
          {"steps_in_view_share", cam.steps.empty() ? 0.0 : 1.0 - double(cam.occluded_steps) / cam.steps.size()},
          {"longest_occlusion_s", rs.longest_occlusion_steps * t.op.dt_s},
          {"steps_without_legal_start", rs.fallback_steps},
          {"step_us", {{"mean", st.mean_us}, {"p99", st.p99_us}, {"max", st.max_us}}}};
}

Json motionReport(const CameraMotion& m) {
  return Json{{"accel_rms_mps2", m.accel_rms_mps2}, {"accel_max_mps2", m.accel_max_mps2},
              {"jerk_max_mps3", m.jerk_max_mps3},   {"speed_max_mps", m.speed_max_mps},
              {"reversals", m.reversals},           {"yaw_rate_max_degps", m.yaw_rate_max_dps},
              {"yaw_accel_max_degps2", m.yaw_accel_max_dps2}};
}

/// "camera" "smoothing": whether it ran, what it did, and the raw path's cost.
Json smoothingReport(const PlannedTour& t) {
  const SmoothingReport& s = t.smoothing;
  Json pinned_at = Json::array();
  for (int k : s.pinned) pinned_at.push_back(k * t.op.dt_s);
  return {{"on", t.smoothed},
          {"message", s.message},
          {"rounds", s.rounds},
          {"pulled_steps", s.pulled_steps},
          {"pinned_steps", s.pinned_steps},
          {"exact_pinned_steps", s.exact_pinned},
          {"harder_steps", s.harder_steps},
          {"pinned_at_s", pinned_at},
          {"seconds", s.seconds},
          {"raw_cost", t.smoothed ? t.camera_before_smoothing.cost.total : t.camera_as_executed.cost.total}};
}

/// "camera" "heights": the levels planned, the height term, and the heights the plan took.
Json heightsReport(const PlannedTour& t) {
  const CameraPlan& cam = t.camera_as_executed;
  const CTSpace ct = makeCTSpace(1, t.op);
  double lo = 0, hi = 0, sum = 0;
  for (std::size_t k = 0; k < cam.steps.size(); ++k) {
    const double h = cam.steps[k].h_m;
    lo = k ? std::min(lo, h) : h, hi = k ? std::max(hi, h) : h, sum += h;
  }
  Json columns = Json::object();
  if (t.columns)
    columns = {{"level_m", t.columns->level_m}, {"levels", t.columns->levels},
               {"top_m", t.columns->topY() - t.layout->floor_y_m}, {"open_above", t.columns->open_above},
               {"memory_bytes", t.columns->memoryBytes()}, {"build_s", t.columns->build_s}};
  return {{"levels", ct.n_h}, {"min_m", t.op.h_min_m}, {"max_m", t.op.h_max_m}, {"step_m", t.op.h_step_m},
          {"vertical_speed_mps", t.op.vz_max_mps}, {"w5_f5", cam.cost.f5},
          {"planned_m", {{"min", lo}, {"mean", cam.steps.empty() ? 0.0 : sum / cam.steps.size()}, {"max", hi}}},
          {"columns", columns}};
}

Json cameraReport(const PlannedTour& t) {
  Json camera = cameraSearchReport(t);
  if (t.tour->camera.height_levels) camera["heights"] = heightsReport(t);
  if (t.camera_as_executed.kind == PlannerKind::Receding) camera["receding"] = recedingReport(t);
  camera["motion"] = {{"raw", motionReport(t.motion_before_smoothing)}, {"as_written", motionReport(t.motion)},
                      {"reversal_speed_mps", kReversalSpeedMps}};
  camera["smoothing"] = smoothingReport(t);
  if (t.tour->camera.height_levels) {  // the vertical motion, with height levels only
    for (auto [key, m] : {std::pair{"raw", &t.motion_before_smoothing}, std::pair{"as_written", &t.motion}}) {
      camera["motion"][key]["vertical_speed_max_mps"] = m->vertical_speed_max_mps;
      camera["motion"][key]["vertical_accel_max_mps2"] = m->vertical_accel_max_mps2;
    }
    camera["smoothing"]["vertical_over_steps"] = t.smoothing.vertical_over_steps;
  }
  return camera;
}

/// "online_edits": the boxes that appear, in world coordinates, and the re-planning's times.
Json editsReport(const PlannedTour& t) {
  Json edits = Json::array();
  for (const PlannedTour::AppearingBox& b : t.edits)
    edits.push_back({{"label", b.label},
                     {"at_s", b.at_s},
                     {"step", b.step},
                     {"box_xz_m", {mapU(b.u0_m), -b.v1_m, mapU(b.u1_m), -b.v0_m}},
                     {"height_m", b.height_m},
                     {"blocks_sight", b.blocks_sight}});
  const double guide_s = t.stage_times.seconds("replan_guide"), camera_s = t.stage_times.seconds("replan_camera");
  return {{"boxes", edits}, {"replan_guide_s", guide_s}, {"replan_camera_s", camera_s}, {"replan_total_s", guide_s + camera_s}};
}

/// "export": what tour.wrl/x3d and camera_keyframes.json hold.
Json exportReport(const PlannedTour::ExportFigures& x) {
  Json e = {{"model_url", x.model_url}, {"model_embedded", x.model_embedded}, {"camera_keys", x.camera_keys},
            {"camera_steps", x.camera_steps}, {"guide_keys", x.guide_keys}, {"position_tolerance_m", x.position_tolerance_m},
            {"angle_tolerance_deg", degrees(x.angle_tolerance_rad)}, {"moving_parts", x.moving_parts}};
  if (!x.model_animation.empty()) e["model_animation"] = x.model_animation;
  if (!x.warning.empty()) e["warning"] = x.warning;
  return e;
}

/// "map_tiles": a large map's tiles, each with its file and its extent in world metres.
Json mapTilesReport(const PlannedTour& t) {
  Json tiles = Json::array();
  for (std::size_t k = 0; k < t.map_tiles.size() && k < t.map_tile_areas.size(); ++k) {
    const PlannedTour::MapTileArea& m = t.map_tile_areas[k];
    tiles.push_back({{"name", t.map_tiles[k]},
                     {"file", "map_tiles/" + t.map_tiles[k] + ".png"},
                     {"x_m", {m.u0_m, m.u1_m}},
                     {"z_m", {-m.v1_m, -m.v0_m}}});
  }
  return tiles;
}

}  // namespace

/// world.movers: each one's closest approach to the guide and to the camera over the tour (world
/// time = tour time + world.time_offset), the guide's and camera's radii counted, on the floor
/// plan (a negative clearance is an overlap there; the camera passes over a mover lower than its
/// body, which `under_camera` says); and the camera's exact audit against them at its steps.
Json moversReport(const PlannedTour& t) {
  Json out = Json::array();
  const double offset_s = t.tour->world.time_offset_s, dt_s = t.op.dt_s;
  std::vector<TimedPoint> guide, camera;
  for (std::size_t k = 0; k < t.target.size(); ++k)
    guide.push_back({offset_s + k * dt_s, t.target[k].u_m, -t.target[k].v_m});
  for (std::size_t k = 0; k < t.camera_as_executed.steps.size(); ++k)
    camera.push_back({offset_s + k * dt_s, t.camera_as_executed.steps[k].u_m, -t.camera_as_executed.steps[k].v_m});
  const auto approach = [](const MoverApproach& a) {
    return Json{{"clearance_m", a.clearance_m}, {"t_s", a.t_s}, {"at", {a.x_m, a.z_m}}, {"within_m", a.within_m}};
  };
  for (const MoverSpec& m : t.tour->world.movers)
    out.push_back({{"label", m.label},
                   {"closest_to_guide", approach(closestApproach(m, guide, t.gp.radius_m))},
                   {"closest_to_camera", approach(closestApproach(m, camera, t.op.camera_radius_m))},
                   {"under_camera", m.size_m[1] <= t.op.h_min_m - t.op.camera_radius_m},
                   {"camera_steps_in_it_or_sight_cut", t.mover_audit.first_mover == m.label
                                                           ? t.mover_audit.body_steps + t.mover_audit.sight_steps
                                                           : 0}});
  return out;
}

Json planReport(const PlannedTour& t) {
  const OccupancyGrid& g = t.layout->walk_grid;
  Json report;
  report["export"] = exportReport(t.exported);
  report["map_tiles"] = mapTilesReport(t);
  report["tour"] = t.tour_path;
  report["model"] = t.tour->model;
  // The stages in the order they run; "total" (the command's) also holds reading the tour.
  Json& times = report["stage_times_s"];
  for (const char* stage : kPlanStages) times[stage] = t.stage_times.seconds(stage);
  report["grid"] = {{"width", g.width}, {"height", g.height}, {"cell_m", g.cell_m}};
  report["guide"] = guideReport(t);
  report["camera"] = cameraReport(t);
  if (!t.edits.empty()) report["online_edits"] = editsReport(t);
  if (!t.online_mode.empty()) report["online"] = onlineReport(t);
  if (t.audit3d.ran) report["audit3d"] = audit3dJson(t.audit3d);
  if (!t.tour->world.movers.empty()) report["movers"] = moversReport(t);
  if (t.rest_walk_grid) {  // the model's moving parts: the area they sweep, blocked in the layouts
    const auto sweep = [](const SweepResult& s) {
      return Json{{"cells_blocked", s.cells_blocked}, {"samples", s.samples}, {"chord_m", s.chord_m},
                  {"moving_objects", s.moving_objects}};
    };
    report["moving_parts"] = {{"window_s", {t.sweep_t0_s, t.sweep_t1_s}},
                              {"walk", sweep(t.walk_sweep)},
                              {"sight", sweep(t.sight_sweep)}};
  }
  return report;
}

void addRenderStageTimes(const PlannedTour& t, Json& report) {
  Json& times = report["stage_times_s"];
  for (const char* stage : kRenderStages) times[stage] = t.stage_times.seconds(stage);
  times["total"] = secondsSince(t.t_all);
}

}  // namespace tourgen
