// The second half of planning: the sight index, the camera's search (paper §3–4), its
// audits, the on-line commands, smoothing and the view angles (see pipeline.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "map_point_text.h"
#include "tourgen/base/stage_timer.h"
#include "tourgen/base/units.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/receding.h"
#include "tourgen/pipeline/audit3d_plan.h"
#include "tourgen/pipeline/camera_movers.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/online_run.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/pipeline/world_edits.h"

namespace tourgen {
namespace {

// The smoothed camera's look direction (dampViewAngles): its time scale [s], and the yaw
// acceleration aimed at [deg/s²].
constexpr double kViewTimeScaleS = 0.8, kMaxYawAccelDegps2 = 90;

/// " near \"Rack_R4\"": the named object whose footprint is nearest to the map point,
/// for messages (empty when nothing named is within 5 m).
std::string nearObject(const Layout& layout, double u, double v) {
  double best = 5.0;
  std::string name;
  const OccupancyGrid& g = layout.walk_grid;
  const double map_area = g.width * g.cell_m * g.height * g.cell_m;
  for (const ObjectFootprint& f : layout.footprints) {
    if (f.name.empty() || f.name.find('#') != std::string::npos) continue;
    if ((f.max_u_m - f.min_u_m) * (f.max_v_m - f.min_v_m) > 0.25 * map_area) continue;  // floors, halls
    const double du = std::max({f.min_u_m - u, 0.0, u - f.max_u_m}), dv = std::max({f.min_v_m - v, 0.0, v - f.max_v_m});
    const double d = std::hypot(du, dv);
    if (d < best) best = d, name = f.name;
  }
  return name.empty() ? std::string() : " near " + quoteUserText(name);
}

/// Preference windows: the later one applies where two overlap (preferenceAt), and one that
/// starts after the walk never applies; both are said, as warnings at the window's line.
void warnPreferenceWindows(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const std::vector<PreferenceWindow>& w = tour.preferences;
  const double end_s = t.target.empty() ? 0 : (t.target.size() - 1) * t.op.dt_s;
  char buf[1024];
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i].from_s >= end_s + 1e-9) {
      std::snprintf(buf, sizeof buf, "preferences[%zu] starts at %g s, after the tour ends (%.1f s): it never applies", i,
                    w[i].from_s, end_s);
      t.diag.warning(tour.file, w[i].line, buf);
    }
    for (std::size_t j = 0; j < i; ++j)
      if (w[i].from_s < w[j].to_s - 1e-9 && w[j].from_s < w[i].to_s - 1e-9) {
        std::snprintf(buf, sizeof buf,
                      "preferences[%zu] (%g-%g s) overlaps preferences[%zu] (%g-%g s); where they overlap, "
                      "preferences[%zu] applies",
                      i, w[i].from_s, w[i].to_s, j, w[j].from_s, w[j].to_s, i);
        t.diag.warning(tour.file, w[i].line, buf);
        break;
      }
  }
}

/// A view distance beyond the map's diagonal sees nothing more and only makes CT'' larger
/// (camera.distance.max 1e5 asked for gigabytes and could end in a false "no path"): t.op's
/// is cut to the diagonal, with a warning.
void capViewDistance(PlannedTour& t) {
  const OccupancyGrid& sg = t.layout->sight_grid;
  const double diagonal = std::hypot(sg.width, sg.height) * sg.cell_m;
  if (t.op.l_max_m > diagonal && diagonal >= t.op.l_min_m) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "camera.distance.max %.1f m is longer than the map's diagonal (%.1f m); using %.1f m",
                  t.op.l_max_m, diagonal, diagonal);
    t.diag.warning(t.tour->file, t.tour->camera.distance_line, buf);
    t.op.l_max_m = diagonal;
    t.op.start_l_m = std::min(t.op.start_l_m, diagonal);
  }
}

/// What camera.height's levels cannot be planned with yet, or do not fit in: BadInput
/// naming the tour line. Ok with one height.
PipelineStatus checkHeightLevels(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const CameraSpec& cs = tour.camera;
  if (!cs.height_levels) return PipelineStatus::Ok;
  const auto refuse = [&](int line, const std::string& why) {
    t.diag.error(tour.file, line, why);
    return PipelineStatus::BadInput;
  };
  if (!t.edits.empty())
    return refuse(cs.height_line, "camera.height levels cannot be combined with online.edits yet: give camera.height "
                                  "one number, or remove them");
  char buf[400];
  if (cs.height_step_m > cs.vertical_speed_mps * tour.time_step_s + 1e-9) {
    std::snprintf(buf, sizeof buf,
                  "camera.height.step %.2f m is more than the camera climbs in a time step (camera.vertical_speed %.2f m/s "
                  "x time_step %.2f s = %.2f m): make the step smaller or vertical_speed larger",
                  cs.height_step_m, cs.vertical_speed_mps, tour.time_step_s, cs.vertical_speed_mps * tour.time_step_s);
    return refuse(cs.height_line, buf);
  }
  if (cs.height_step_m > 2 * cs.radius_m + 1e-9) {
    std::snprintf(buf, sizeof buf,
                  "camera.height.step %.2f m is more than the camera's diameter (2 x camera.radius = %.2f m): a level "
                  "change would sweep heights its body tests do not cover; make the step at most %.2f m",
                  cs.height_step_m, 2 * cs.radius_m, 2 * cs.radius_m);
    return refuse(cs.height_line, buf);
  }
  if (cs.height_min_m - cs.radius_m <= 0) {
    std::snprintf(buf, sizeof buf,
                  "camera.height.min %.2f m puts the camera's body (radius %.2f m) at or below the floor: make min more "
                  "than camera.radius",
                  cs.height_min_m, cs.radius_m);
    return refuse(cs.height_line, buf);
  }
  if (tour.ceiling_m && cs.height_max_m + cs.radius_m > *tour.ceiling_m) {
    std::snprintf(buf, sizeof buf,
                  "layout.ceiling %.2f m is below the highest camera (camera.height.max %.2f m + radius %.2f m): raise "
                  "the ceiling or lower camera.height.max",
                  *tour.ceiling_m, cs.height_max_m, cs.radius_m);
    return refuse(tour.ceiling_line, buf);
  }
  return PipelineStatus::Ok;
}

/// With camera.height levels: the height columns over the sight grid and the triangle audit
/// (timed with the sight index, stage "distance_map"). BadInput when either does not fit the
/// memory budget, or the columns' top (the model's, at most 8 m) is below the highest camera
/// while the model reaches above it.
PipelineStatus buildSight3d(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const CameraSpec& cs = tour.camera;
  const Layout& layout = *t.layout;
  HeightColumnsOptions options;
  options.ceiling_m = tour.ceiling_m;
  Diagnostics why;
  const auto first = [&why] { return why.firstError() ? why.firstError()->message : std::string("unknown"); };
  t.columns = buildHeightColumns(*t.scene, layout.sight_grid, layout.floor_y_m, options, why);
  if (!t.columns) {
    t.diag.error(tour.file, tour.ceiling_line ? tour.ceiling_line : cs.height_line,
                 "the 3D sight model for camera.height's levels cannot be built: " + first());
    return PipelineStatus::BadInput;
  }
  const double top_m = t.columns->topY() - layout.floor_y_m;
  if (!t.columns->open_above && cs.height_max_m + cs.radius_m > top_m) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "camera.height.max %.2f m (+ radius %.2f m) is above the 3D sight model's top, %.2f m above the floor "
                  "(the model reaches higher): lower camera.height.max or give layout.ceiling above it",
                  cs.height_max_m, cs.radius_m, top_m);
    t.diag.error(tour.file, cs.height_line, buf);
    return PipelineStatus::BadInput;
  }
  const Audit3dParams points = audit3dParamsOf(t);  // the exact audit's chest and head, planned for
  t.sight->setColumns(&*t.columns, points.chest_m, points.head_m);
  TriangleAuditOptions audit_options;
  t.triangles.reset();
  std::optional<TriangleAudit> audit = buildTriangleAudit(*t.scene, audit_options, why);
  if (!audit) {
    t.diag.error(tour.file, cs.height_line, "the exact 3D audit for camera.height's levels cannot be built: " + first());
    return PipelineStatus::BadInput;
  }
  t.triangles = std::make_unique<TriangleAudit>(std::move(*audit));
  return PipelineStatus::Ok;
}

/// t.dm and t.sight for the sight layout (stage "distance_map"). The distance map: one bin
/// per camera angle step (at most 180), and no more than 512 MB; below 24 bins it would
/// settle too little to pay off, so none is built (the plan is the same, the exact tests
/// decide everything). It is kept when the same bins and reach are asked again (t.dm_key).
void buildSightIndex(const PipelineOptions& req, PlannedTour& t) {
  const ScopedStageTimer timer(t.stage_times, "distance_map");
  const Layout& layout = *t.layout;
  const ObserverParams& op = t.op;
  std::unique_ptr<DistanceMap>& dm = t.dm;
  const double cells = static_cast<double>(layout.sight_grid.width) * layout.sight_grid.height;
  const int dm_bins =
      static_cast<int>(std::min({180.0, std::round(360.0 / t.tour->camera.angle_step_deg), std::floor(512e6 / cells)}));
  // In 3D (camera.height levels) the lines of sight are tested in the height columns: no map.
  if (req.distance_map && t.planner != "reactive" && dm_bins >= 24 && !t.tour->camera.height_levels) {
    char key[128];  // the layout's sweep of moving parts is part of what the map is made from
    std::snprintf(key, sizeof key, "%d %.17g %.17g %.17g", dm_bins, op.l_max_m, t.sweep_t0_s, t.sweep_t1_s);
    if (!dm || t.dm_key != key) {
      dm = std::make_unique<DistanceMap>(layout.sight_grid, dm_bins, op.l_max_m);
      t.dm_key = key;
    }
  } else {
    dm.reset(), t.dm_key.clear();
  }
  t.sight = std::make_unique<SightIndex>(layout.sight_grid, op.camera_radius_m, dm.get());
  // A map too large for the distance map (a plant): exact rays cached per (step, alpha)
  // instead (8 bytes each); --no-distance-map keeps the paper's segment test per cell.
  t.sight->setExactRays(req.distance_map && t.planner != "reactive" && !t.tour->camera.height_levels);
}

/// The layouts after each obstacle that appears (online.edits), indexed like the first;
/// timed as part of the re-planning ("replan_camera"). No distance map: building one again
/// would take longer than the search it speeds up (the plans are the same without it).
void indexLayoutsAfterEdits(PlannedTour& t) {
  t.dm_after.clear(), t.sight_index_after.clear();
  for (const OccupancyGrid& g : t.sight_after) {
    const ScopedStageTimer timer(t.stage_times, "replan_camera");
    t.dm_after.push_back(nullptr);
    t.sight_index_after.push_back(std::make_unique<SightIndex>(g, t.op.camera_radius_m, nullptr));
  }
}

/// t.camera_as_executed searched by t.planner (stage "camera", as the planner timed it):
/// the receding camera on the walk revealed step by step, the others on the walk known in
/// advance, re-planned at each edit. BadInput for on-line commands it cannot take.
PipelineStatus searchCamera(const PipelineOptions& req, PlannedTour& t) {
  const Tour& tour = *t.tour;
  const std::vector<ViewPreference> prefs = preferencesOf(tour);
  const bool edited = !t.edits.empty();
  if (edited && wantsOnline(tour, req)) {
    t.diag.error(tour.file, tour.online_line,
                 "online.mode and commands execute a plan made in advance; with online.edits the plan changes as boxes "
                 "appear: give one or the other");
    return PipelineStatus::BadInput;
  }
  if (t.planner == "receding") {
    // The guide's motion unknown in advance (observer/receding.h): revealed step by step.
    if (wantsOnline(tour, req)) {
      t.diag.error(tour.file, tour.online_line,
                   "online.mode and commands execute a plan made in advance; the receding camera plans on-line itself: "
                   "use planner best-first or optimal with them, or remove them");
      return PipelineStatus::BadInput;
    }
    RecedingParams rp;
    rp.window = tour.camera.window, rp.budget_us = tour.camera.budget_us;
    ConstantTurnPredictor predictor;
    std::vector<SightChange> world{{0, t.sight.get()}};  // it sees each box when it appears
    for (std::size_t i = 0; i < t.edits.size(); ++i) world.push_back({t.edits[i].step, t.sight_index_after[i].get()});
    t.camera_as_executed = planReceding(world, t.target, t.op, prefs, rp, predictor, &t.receding);
    t.stage_times.add("camera", t.camera_as_executed.plan_s);
    // A box over the camera: left (a warning) or it shut the camera in (exit 3, which and when).
    return reportRecedingEscapes(t);
  }
  // With online.edits the camera is planned on the walk known before the first box, and
  // re-planned from its configuration when each appears (world_edits.h).
  CameraRequest creq;
  creq.kind = t.planner == "optimal" ? PlannerKind::Optimal : t.planner == "reactive" ? PlannerKind::Reactive : PlannerKind::BestFirst;
  const bool reactive = creq.kind == PlannerKind::Reactive;  // no look-ahead: the walk as it happens
  creq.sight = t.sight.get(), creq.target = edited && !reactive ? &t.known_targets[0] : &t.target, creq.params = t.op;
  creq.prefs = prefs, creq.max_nodes = req.max_nodes, creq.time_budget_s = req.time_budget_s;
  t.camera_as_executed = planCamera(creq);
  t.stage_times.add("camera", t.camera_as_executed.plan_s);
  if (edited && t.camera_as_executed.found) return replanCameraAtEdits(t, creq, t.camera_as_executed);
  return PipelineStatus::Ok;
}

/// A search that found no path, said for the user: settings that make a CT'' the planners
/// do not take BadInput, a budget used up or no path Infeasible (where, when and why).
PipelineStatus checkFound(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const CameraPlan& cam = t.camera_as_executed;
  const ObserverParams& op = t.op;
  const std::vector<TargetState>& target = t.target;
  char buf[1024];
  if (cam.status == CameraStatus::TooLarge || cam.status == CameraStatus::BadRequest) {
    t.diag.error(tour.file, 0,
                 "the camera cannot be planned with these settings (" + cam.message +
                     "); make the tour shorter or time_step larger, or camera.distance's range, camera.angle.range or "
                     "layout.cell coarser");
    return PipelineStatus::BadInput;
  }
  if (cam.status == CameraStatus::BudgetExhausted) {
    std::snprintf(buf, sizeof buf, "the %s camera planner used up its budget at t = %.1f s without a path; give it more",
                  t.planner.c_str(), std::max(cam.fail_step, 0) * op.dt_s);
    t.diag.error(tour.file, 0, buf);
    return PipelineStatus::Infeasible;
  }
  if (cam.found) return PipelineStatus::Ok;
  const int k = std::clamp(cam.fail_step, 0, static_cast<int>(target.size()) - 1);
  // A guide turning on the spot swings a far camera faster than v_max allows: say so.
  std::string turning;
  if (k > 0 && std::hypot(target[k].u_m - target[k - 1].u_m, target[k].v_m - target[k - 1].v_m) < 1e-6) {
    const double rate = std::fabs(std::remainder(target[k].heading_rad - target[k - 1].heading_rad, 2 * M_PI)) / op.dt_s;
    if (rate > 1e-6) {
      char tb[200];
      std::snprintf(tb, sizeof tb, " (the guide turns on the spot there at %.0f deg/s: a camera %.1f m away must move %.2f m/s)",
                    degrees(rate), op.start_l_m, rate * op.start_l_m);
      turning = tb;
    }
  }
  // A mover near the guide then is likely the cause: name the nearest.
  std::string mover;
  double nearest = 1e300;
  for (const MoverSpec& m : tour.world.movers) {
    const double d = moverFootprintDistance(m, k * op.dt_s + tour.world.time_offset_s, target[k].u_m, -target[k].v_m);
    if (d < nearest && d < op.l_max_m) {
      nearest = d;
      char mb[200];
      std::snprintf(mb, sizeof mb, " (world.movers: %s is %.1f m from the guide then)", quoteUserText(m.label).c_str(), d);
      mover = mb;
    }
  }
  std::snprintf(buf, sizeof buf,
                "no camera path keeps the guide in view (%s): from t = %.1f s, with the guide at %s%s%s%s, no camera "
                "position %.1f-%.1f m away within the speed limit of %.1f m/s sees it; widen camera.distance, "
                "raise camera.v_max or move the stop%s",
                t.planner.c_str(), k * op.dt_s, xzText(target[k].u_m, target[k].v_m).c_str(),
                nearObject(*t.layout, target[k].u_m, target[k].v_m).c_str(), turning.c_str(), mover.c_str(), op.l_min_m,
                op.l_max_m, op.v_max_mps, mover.empty() ? "" : ", or the mover's path or start");
  t.diag.error(tour.file, 0, buf);
  return PipelineStatus::Infeasible;
}

/// What the receding camera guarantees whatever the guide does, audited exactly: no move
/// over v_max, the camera's disk never in an obstacle (occluded steps are its honest record)
/// but while it leaves a box that appeared over it (receding.h; reportRecedingEscapes named
/// each). With height levels in 3D: every step's body at its planned height free in the
/// height columns, every move within v_max and vz_max (auditCameraPlanInColumns; the world
/// does not change then). Internal when it fails.
PipelineStatus auditReceding(PlannedTour& t) {
  CameraPlan& cam = t.camera_as_executed;
  if (t.sight->columns()) {
    auditCameraPlanInColumns(*t.sight, t.target, t.op, cam);
    int inside = 0;
    for (const CameraStep& s : cam.steps) inside += !(std::isfinite(s.h_m) && t.sight->bodyFree3d(s.u_m, s.v_m, s.h_m));
    if (inside || cam.vmax_violations) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "internal error: the receding camera failed its 3D audit (%d steps with its body in the model, %d "
                    "speed violations)",
                    inside, cam.vmax_violations);
      t.diag.error(t.tour->file, 0, buf);
      return PipelineStatus::Internal;
    }
    return PipelineStatus::Ok;
  }
  std::vector<std::unique_ptr<ObstacleAudit>> exact;
  exact.push_back(std::make_unique<ObstacleAudit>(t.layout->sight_grid));
  for (const OccupancyGrid& g : t.sight_after) exact.push_back(std::make_unique<ObstacleAudit>(g));
  int inside = 0;
  std::size_t in_force = 0;
  for (std::size_t k = 0; k < cam.steps.size(); ++k) {
    while (in_force < t.edits.size() && static_cast<std::size_t>(t.edits[in_force].step) <= k) ++in_force;
    const bool leaving = k < t.receding.escaping.size() && t.receding.escaping[k];
    // diskClear tests the obstacles' edges; a disk wholly inside a box standing in a room
    // passes it, so the centre's cell is asked too (a blocked cell is in an obstacle).
    const OccupancyGrid& g = in_force == 0 ? t.layout->sight_grid : t.sight_after[in_force - 1];
    const double u = cam.steps[k].u_m, v = cam.steps[k].v_m;
    const bool centre_blocked = !g.inside(g.cellU(u), g.cellV(v)) || g.isBlocked(g.cellU(u), g.cellV(v));
    inside += !leaving && (centre_blocked || !exact[in_force]->diskClear(u, v, std::max(t.op.camera_radius_m, 1e-9)));
  }
  if (inside || cam.vmax_violations) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "internal error: the receding camera failed its audit (%d steps in an obstacle, %d speed violations)",
                  inside, cam.vmax_violations);
    t.diag.error(t.tour->file, 0, buf);
    return PipelineStatus::Internal;
  }
  return PipelineStatus::Ok;
}

/// The found path's exact audit: a known-motion plan's step by step (against the layout in
/// force at each step when boxes appear), the receding camera's guarantee.
PipelineStatus auditCamera(PlannedTour& t) {
  CameraPlan& cam = t.camera_as_executed;
  if (cam.kind != PlannerKind::Reactive) {
    if (t.sight->columns()) auditCameraPlanInColumns(*t.sight, t.target, t.op, cam);  // heights: in 3D
    else if (!t.edits.empty()) auditAcrossEdits(t, cam);  // each step against the layout in force then
    else auditCameraPlan(t.layout->sight_grid, t.target, t.op, cam);
  }
  return cam.kind == PlannerKind::Receding ? auditReceding(t) : PipelineStatus::Ok;
}

/// The path as written: smoothed (smoothing.h) when the tour asks and the plan allows, then
/// the view angle beta of every step within `max_beta`, and the motion figures of both.
/// The raw path is kept for the figures (and camera_raw.csv); the view angle of a smoothed
/// path follows the offline look direction (dampViewAngles), so the yaw is smooth too.
void smoothAndAim(const PipelineOptions& req, PlannedTour& t, bool may_lose_sight, double max_beta, double framing) {
  CameraPlan& cam = t.camera_as_executed;
  const std::vector<TargetState>& target = t.target;
  const ObserverParams& op = t.op;
  t.smoothed = false;
  const bool levels = t.tour->camera.height_levels;
  const bool movers = !t.tour->world.movers.empty();  // the smoother's checks do not see them
  if (req.smoothing && t.tour->camera.smoothing && movers)
    t.diag.warning(t.tour->file, t.tour->world.line,
                   "camera.smoothing is not applied with world.movers: its checks between the steps do not see them");
  if (req.smoothing && t.tour->camera.smoothing && !may_lose_sight && t.edits.empty() && !movers && !cam.occluded_steps &&
      !cam.vmax_violations) {
    t.camera_before_smoothing = cam;
    const SmoothingParams sp = smoothingParamsOf(*t.tour, req.frames_per_s);  // frames checked like steps
    // The 2D outlines for one height; with levels the smoother and this audit work in the
    // columns, and the exact audit against the triangles comes after (auditIn3d).
    std::optional<ObstacleAudit> exact;
    if (!levels) exact.emplace(t.layout->sight_grid);
    t.smoothing = smoothCameraPath(cam, *t.sight, target, op, preferencesOf(*t.tour), sp, exact ? &*exact : nullptr);
    t.smoothed = t.smoothing.smoothed;
    if (t.smoothed && levels) auditCameraPlanInColumns(*t.sight, target, op, cam);
    else if (t.smoothed) auditCameraPlan(*exact, target, op, cam);
  }
  if (t.smoothed) {
    viewAngles(t.camera_before_smoothing, target, op, max_beta, framing, false);
    viewAngles(cam, target, op, max_beta, framing, true);
    t.motion_before_smoothing = cameraMotion(t.camera_before_smoothing.steps, target, op.dt_s);
  } else {
    viewAngles(cam, target, op, max_beta, framing, false);
  }
  t.motion = cameraMotion(cam.steps, target, op.dt_s);
  if (!t.smoothed) t.motion_before_smoothing = t.motion;
  if (!t.online_mode.empty()) viewAngles(t.camera_as_planned, target, op, max_beta, framing, false);
}

/// The executed camera against world.movers, exactly at its steps (camera_movers.h): the
/// planners' disks hold the movers, so a step that fails is a bug of ours (Internal).
PipelineStatus auditMovers(PlannedTour& t) {
  const Tour& tour = *t.tour;
  t.mover_audit = {};
  if (tour.world.movers.empty()) return PipelineStatus::Ok;
  const Audit3dParams a = audit3dParamsOf(t);
  t.mover_audit = auditCameraAgainstMovers(tour.world.movers, t.target, t.camera_as_executed.steps, t.op.dt_s,
                                           tour.world.time_offset_s, t.op.camera_radius_m, t.op.h_min_m, a.chest_m, a.head_m);
  const MoverCameraAudit& m = t.mover_audit;
  if (m.body_steps == 0 && m.sight_steps == 0) return PipelineStatus::Ok;
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "internal error: the %s camera failed its audit against world.movers (%d steps in a mover, %d with a "
                "mover in the line of sight; the first at t = %.1f s, %s)",
                t.planner.c_str(), m.body_steps, m.sight_steps, m.first_step * t.op.dt_s, m.first_mover.c_str());
  t.diag.error(tour.file, tour.world.line, buf);
  return PipelineStatus::Internal;
}

/// world.movers for the camera's search: the planners that see them (best-first, optimal and
/// the on-line executor: SightIndex::setMovers) get their disks per step; the others, and
/// movers with online.edits, are refused (BadInput at world).
PipelineStatus prepareCameraMovers(PlannedTour& t) {
  const Tour& tour = *t.tour;
  t.moving = {};
  if (tour.world.movers.empty()) return PipelineStatus::Ok;
  if (t.planner == "reactive" || t.planner == "receding") {
    t.diag.error(tour.file, tour.world.line,
                 "world.movers: the " + t.planner + " camera does not see them yet; use planner best-first or optimal");
    return PipelineStatus::BadInput;
  }
  if (!t.edits.empty()) {
    t.diag.error(tour.file, tour.world.line,
                 "world.movers and online.edits are not planned together yet; give one or the other");
    return PipelineStatus::BadInput;
  }
  const Audit3dParams a = audit3dParamsOf(t);
  if (!t.sight->columns()) t.sight->setColumns(nullptr, a.chest_m, a.head_m);  // the lines of sight's two points
  const double reach = t.op.l_max_m + t.op.camera_radius_m + 0.5 * t.op.v_max_mps * t.op.dt_s;
  std::string why;
  if (!movingObstaclesOf(tour.world.movers, t.target, t.op.dt_s, tour.world.time_offset_s, reach, t.moving, why)) {
    t.diag.error(tour.file, tour.world.line, "world.movers: " + why);
    return PipelineStatus::BadInput;
  }
  t.sight->setMovers(&t.moving);
  return PipelineStatus::Ok;
}

/// After the search (stage "checks"): its failures, its audits, the on-line commands, the
/// frame's bound on beta, smoothing and the view angles.
PipelineStatus checkAndFinish(const PipelineOptions& req, PlannedTour& t) {
  const ScopedStageTimer timer(t.stage_times, "checks");
  const Tour& tour = *t.tour;
  const CameraPlan& cam = t.camera_as_executed;
  if (const PipelineStatus found = checkFound(t); found != PipelineStatus::Ok) return found;
  if (const PipelineStatus audited = auditCamera(t); audited != PipelineStatus::Ok) return audited;
  // Cameras that cannot see ahead (reactive, receding) may lose the guide; the others may not.
  const bool may_lose_sight = cam.kind == PlannerKind::Reactive || cam.kind == PlannerKind::Receding;
  // On-line commands (online.mode, online.commands, --commands): the executed camera
  // replaces the plan, which is kept in t.camera_as_planned (online_run.h).
  if (cam.kind == PlannerKind::Reactive || (!may_lose_sight && !cam.occluded_steps && !cam.vmax_violations))
    if (const PipelineStatus online = runOnline(req, t); online != PipelineStatus::Ok) return online;
  // beta: keep the guide within 60 % of half the horizontal field of view of the frame
  // that is rendered (--size when given, else the tour's render.size).
  const CameraSpec& cs = tour.camera;
  const int frame_w = req.frame_width_px > 0 ? req.frame_width_px : tour.render.width_px;
  const int frame_h = req.frame_height_px > 0 ? req.frame_height_px : tour.render.height_px;
  const double max_beta = maxViewAngle(tour, frame_w, frame_h), framing = radians(cs.framing_deg);
  char buf[1024];
  if (std::fabs(framing) > max_beta) {
    std::snprintf(buf, sizeof buf,
                  "camera.framing %.1f deg puts the guide too near the frame's edge: at most %.1f deg with camera.fov "
                  "%.0f deg and a %d x %d frame",
                  cs.framing_deg, degrees(max_beta), cs.fov_deg, frame_w, frame_h);
    t.diag.error(tour.file, 0, buf);
    return PipelineStatus::BadInput;
  }
  smoothAndAim(req, t, may_lose_sight, max_beta, framing);
  if (const PipelineStatus m = auditMovers(t); m != PipelineStatus::Ok) return m;
  if (!may_lose_sight && (cam.occluded_steps || cam.vmax_violations)) {
    std::snprintf(buf, sizeof buf, "internal error: the %s plan failed its audit (%d occluded steps, %d speed violations)",
                  t.planner.c_str(), cam.occluded_steps, cam.vmax_violations);
    t.diag.error(tour.file, 0, buf);
    return PipelineStatus::Internal;
  }
  return PipelineStatus::Ok;
}

/// With camera.height levels: the plan's exact audit against the model's triangles
/// (audit3d_plan.h) — its steps, the moves between them (certified to 1 mm), and the frames
/// it will be rendered as (at the rate the smoother checked). Internal when a step, a body or
/// a move fails: the planners' columns are conservative, so that is a bug of ours; a frame
/// that fails is a warning (frames are interpolated between the audited steps).
PipelineStatus auditIn3d(const PipelineOptions& req, PlannedTour& t) {
  if (!t.triangles) return PipelineStatus::Ok;
  const Tour& tour = *t.tour;
  const Audit3dParams ap = audit3dParamsOf(t);
  t.audit3d = auditPlan3d(*t.triangles, t.camera_as_executed, t.target, ap);
  t.audit3d.build_s = t.triangles->build_s;
  FramePoseParams fp;
  fp.fps = req.frames_per_s > 0 ? req.frames_per_s : tour.render.fps;
  fp.floor_y_m = t.layout->floor_y_m;
  fp.look_at_height_m = tour.camera.look_at_height_m;
  auditFrames3d(*t.triangles, framePoses(t.walk, t.camera_as_executed, *t.sight, fp, 0, frameCount(t.walk, fp.fps)), ap,
                t.audit3d);
  const Audit3dFigures& a = t.audit3d;
  char buf[400];
  // The receding and reactive cameras may lose the guide (their occluded steps, counted in the
  // columns): only a step the columns call in sight and the triangles do not is ours.
  const PlannerKind kind = t.camera_as_executed.kind;
  const bool may_lose = kind == PlannerKind::Receding || kind == PlannerKind::Reactive;
  const int may_be_occluded = may_lose ? t.camera_as_executed.occluded_steps : 0;
  // The reactive camera keeps no guarantee at all (a follow camera): its counts are its record.
  if (kind != PlannerKind::Reactive && (a.occluded_steps > may_be_occluded || a.body_collisions || a.move_collisions)) {
    std::snprintf(buf, sizeof buf,
                  "internal error: the %s plan failed its exact 3D audit (%d occluded steps, %d bodies and %d moves "
                  "meeting the model)",
                  t.planner.c_str(), a.occluded_steps, a.body_collisions, a.move_collisions);
    t.diag.error(tour.file, 0, buf);
    return PipelineStatus::Internal;
  }
  if (a.frame_occluded || a.frame_collisions) {
    std::snprintf(buf, sizeof buf, "%d of %d frames fail the exact 3D audit (%d occluded, %d bodies meeting the model)",
                  a.frame_occluded + a.frame_collisions, a.frames, a.frame_occluded, a.frame_collisions);
    t.diag.warning(tour.file, tour.camera.height_line, buf);
  }
  return PipelineStatus::Ok;
}

}  // namespace

double maxViewAngle(const Tour& tour, int frame_w, int frame_h) {
  const double aspect = static_cast<double>(frame_w > 0 ? frame_w : tour.render.width_px) /
                        (frame_h > 0 ? frame_h : tour.render.height_px);
  return 0.6 * std::atan(std::tan(tour.camera.fov_deg * M_PI / 360) * aspect);
}

void viewAngles(CameraPlan& cam, const std::vector<TargetState>& target, const ObserverParams& op, double max_beta,
                double framing, bool smoothed) {
  if (smoothed) dampViewAngles(cam, target, op.dt_s, max_beta, kViewTimeScaleS, framing, radians(kMaxYawAccelDegps2));
  else smoothViewAngles(cam, target, max_beta, 0.35, framing);
}

PipelineStatus planCameraOf(const PipelineOptions& req, PlannedTour& t) {
  t.embed_model = req.embed_model;
  // The camera (paper §3–4): CT'' over the guide's samples.
  warnPreferenceWindows(t);
  capViewDistance(t);
  t.planner = req.planner.empty() ? t.tour->planner : req.planner;
  if (const PipelineStatus h = checkHeightLevels(t); h != PipelineStatus::Ok) return h;
  buildSightIndex(req, t);
  if (t.tour->camera.height_levels) {
    const ScopedStageTimer timer(t.stage_times, "distance_map");
    if (const PipelineStatus built = buildSight3d(t); built != PipelineStatus::Ok) return built;
  }
  indexLayoutsAfterEdits(t);
  if (const PipelineStatus m = prepareCameraMovers(t); m != PipelineStatus::Ok) return m;
  if (const PipelineStatus searched = searchCamera(req, t); searched != PipelineStatus::Ok) return searched;
  if (const PipelineStatus finished = checkAndFinish(req, t); finished != PipelineStatus::Ok) return finished;
  const ScopedStageTimer timer(t.stage_times, "checks");
  return auditIn3d(req, t);
}

}  // namespace tourgen
