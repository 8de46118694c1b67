// The planning pipeline shared by plan, render, run and bench (see pipeline.h).
#include "tourgen/pipeline/pipeline.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "tourgen/base/limits.h"
#include "tourgen/base/timing.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/observer/receding.h"
#include "tourgen/base/units.h"
#include "tourgen/export/layout_files.h"
#include "tourgen/layout/audit.h"
#include "tourgen/export/map_image.h"
#include "tourgen/export/tour_export.h"
#include "tourgen/pipeline/online_run.h"
#include "tourgen/pipeline/plan_csv.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/pipeline/world_edits.h"
#include "tourgen/scene/load.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

std::string xz(double u, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", u, -v);  // map (u, v) -> world [x, z]
  return buf;
}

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

/// tour.wrl, tour.x3d and camera_keyframes.json: the planned poses per step, decimated.
bool writeTourFiles(const PlannedTour& t, const std::string& dir, nlohmann::json& report, std::string& why) {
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
    p.camera = {s.u_m, floor + cs.height_m, -s.v_m};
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
  report["export"] = {{"model_url", url}, {"model_embedded", e.embed != nullptr}, {"camera_keys", e.camera.size()}, {"camera_steps", e.camera_steps},
                      {"guide_keys", e.guide.size()}, {"position_tolerance_m", e.tol.position_m},
                      {"angle_tolerance_deg", degrees(e.tol.angle_rad)}};
  if (!note.empty()) report["export"]["warning"] = note;
  return writeTourVrml(e, dir + "/tour.wrl", why) && writeTourX3d(e, dir + "/tour.x3d", why) &&
         writeCameraKeyframesJson(e, dir + "/camera_keyframes.json", why);
}

/// The one message for a walk that could not be planned, and its tour line.
std::string guideFailure(const Tour* tour, const std::vector<GuideStop>& stops, const GuideParams& gp,
                         const GuidePlan& plan, int& line) {
  const int k = plan.failed_stop;
  line = k >= 0 ? tour->guide.stops[k].line : tour->guide.start_line;
  const std::string who = k >= 0 ? "stop " + std::to_string(k + 1) + " " + quoteUserText(stops[k].label) + " at " +
                                       xz(stops[k].u_m, stops[k].v_m)
                                 : std::string("the guide's start");
  std::string msg;
  char radius_buf[32];
  std::snprintf(radius_buf, sizeof radius_buf, "%.2f", gp.radius_m);
  const std::string radius = radius_buf;
  if (plan.status == GuideStatus::StopInObstacle)
    msg = who + " lies inside an obstacle; the nearest free point is " +
          xz(plan.nearest_free_u_m, plan.nearest_free_v_m);
  else if (plan.status == GuideStatus::StartTooNarrow)
    msg = who + " is free, but in a passage too narrow for the guide (radius " + radius + " m) to walk out of; move the start to a roomier point, such as " +
          xz(plan.nearest_free_u_m, plan.nearest_free_v_m) + ", or make guide.radius smaller";
  else if (plan.status == GuideStatus::NoRoom)
    msg = "no point of the walk layout has room for the guide (radius " + radius + " m): make guide.radius smaller, or check layout.walk_band and layout.floor";
  else if (plan.status == GuideStatus::StopUnreachable)
    msg = who + " cannot be reached from the start (it is in another free area, or the way is narrower than the "
                "guide); the nearest reachable point is " + xz(plan.nearest_free_u_m, plan.nearest_free_v_m);
  else
    msg = "no path for the guide to " + who;
  return msg;
}

}  // namespace

PipelineStatus readTour(const std::string& path, PlannedTour& t) {
  t.tour_path = path;
  t.t_all = std::chrono::steady_clock::now();
  Diagnostics& diag = t.diag;
  t.tour = readTourFile(path, diag);
  std::optional<Tour>& tour = t.tour;
  if (!tour) {
    if (!diag.hasErrors()) diag.error(path, 0, "the tour could not be read");
    return PipelineStatus::BadInput;
  }
  t.inputs = {path, tour->model};
  return PipelineStatus::Ok;
}

void keepWorldOnly(PlannedTour& t) {
  t.tour_path.clear(), t.inputs.clear(), t.diag = Diagnostics{};
  t.tour.reset();
  t.gp = GuideParams{}, t.walk = GuidePlan{}, t.target.clear(), t.op = ObserverParams{};
  t.planner.clear(), t.recorded_guide.clear(), t.receding = RecedingStats{};
  t.edits.clear(), t.walk_after.clear(), t.sight_after.clear(), t.dm_after.clear(), t.sight_index_after.clear();
  t.known_targets.clear(), t.replan_guide_s = t.replan_camera_s = 0;
  t.embed_model = false;
  t.sight.reset();
  t.camera_as_executed = CameraPlan{}, t.smoothed = false, t.smoothing = SmoothingReport{}, t.camera_before_smoothing = CameraPlan{};
  t.motion_before_smoothing = t.motion = CameraMotion{};
  t.online_mode.clear(), t.online_source.clear(), t.camera_as_planned = CameraPlan{}, t.online_rows.clear();
  t.online_counts = OnlineCounts{}, t.online_precompute_s = 0;
  t.load_s = t.layout_s = t.distance_map_s = t.checks_s = t.files_s = t.map_s = 0;
  t.map_tiles.clear();
}

PipelineStatus planTour(const PipelineOptions& options, PlannedTour& t) {
  const PipelineStatus walked = planWalk(t);
  return walked == PipelineStatus::Ok ? planCameraOf(options, t) : walked;
}

PipelineStatus planWalk(PlannedTour& t) {
  Diagnostics& diag = t.diag;
  std::optional<Tour>& tour = t.tour;
  auto t0 = std::chrono::steady_clock::now();
  const std::string world = worldKeyOf(*tour);
  std::optional<Scene>& scene = t.scene;
  std::optional<Layout>& layout = t.layout;
  if (!(scene && layout && world == t.world_key)) {
    t.world_key.clear(), t.dm_key.clear(), t.dm.reset();
    t.scene = loadScene(tour->model, loadOptionsOf(*tour), diag);
    if (!scene) {
      if (!diag.hasErrors()) diag.error(tour->model, 0, "the model could not be loaded");
      return PipelineStatus::BadInput;
    }
    t.load_s = secondsSince(t0);

    const LayoutOptions lo = layoutOptionsOf(*tour);
    t0 = std::chrono::steady_clock::now();
    t.layout = buildLayout(*scene, lo, diag);
    if (!layout) {
      if (!diag.hasErrors()) diag.error(tour->model, 0, "the model could not be sliced");
      return PipelineStatus::BadInput;
    }
    t.layout_s = secondsSince(t0);
    t.world_key = world;
  } else {
    t.load_s = t.layout_s = 0;
  }
  const OccupancyGrid& g = layout->walk_grid;

  // Positions outside the model are tour errors (exit 2), at their line.
  auto outside = [&](double x, double z) {
    return !g.inside(g.cellU(mapU(x)), g.cellV(mapV(z)));
  };
  char buf[1024];
  // The map's bounds as the cells hold them, printed with %g (not rounded to 0.1 m, which
  // made a bound of -0.04 read "-0.0" beside a point at z = 0 it does not hold); + 0.0 turns
  // a negative zero into 0.
  const double x0 = g.origin_u_m + 0.0, x1 = g.origin_u_m + g.width * g.cell_m + 0.0;
  const double z0 = -(g.origin_v_m + g.height * g.cell_m) + 0.0, z1 = -g.origin_v_m + 0.0;
  if (outside(tour->guide.start_x_m, tour->guide.start_z_m)) {
    std::snprintf(buf, sizeof buf, "guide.start.position (%g, %g) lies outside the model (x %g .. %g, z %g .. %g)",
                  tour->guide.start_x_m, tour->guide.start_z_m, x0, x1, z0, z1);
    diag.error(tour->file, tour->guide.start_line, buf);
    return PipelineStatus::BadInput;
  }
  for (std::size_t k = 0; k < tour->guide.stops.size(); ++k) {
    const TourStop& s = tour->guide.stops[k];
    if (outside(s.x_m, s.z_m)) {
      std::snprintf(buf, sizeof buf, "guide.stops[%zu].position (%g, %g) lies outside the model (x %g .. %g, z %g .. %g)",
                    k, s.x_m, s.z_m, x0, x1, z0, z1);
      diag.error(tour->file, s.line, buf);
      return PipelineStatus::BadInput;
    }
  }
  const std::vector<GuideStop> stops = guideStopsOf(*tour);
  t.gp = guideParamsOf(*tour);
  const GuideParams& gp = t.gp;
  // The start heading: degrees in the map frame.
  t.walk = planGuide(g, gp, mapU(tour->guide.start_x_m), mapV(tour->guide.start_z_m),
                     radians(tour->guide.start_heading_deg), stops);
  const GuidePlan& plan = t.walk;
  if (plan.status == GuideStatus::TooLong) {
    diag.error(tour->file, tour->time_step_line,
               "time_step: " + plan.too_long + "; make time_step larger, or the dwells shorter");
    return PipelineStatus::BadInput;
  }
  if (plan.status != GuideStatus::Ok) {
    int line = 0;
    const std::string msg = guideFailure(&*tour, stops, gp, plan, line);
    diag.error(tour->file, line, msg);
    return PipelineStatus::Infeasible;
  }

  // A tour of zero length (every stop at the start, no dwell) has nothing to film.
  if (plan.samples.size() < 2) {
    diag.error(tour->file, tour->guide.stops.empty() ? tour->guide.start_line : tour->guide.stops[0].line,
               "the tour has zero length: every stop is at the start and none dwells; move a stop or give it a dwell");
    return PipelineStatus::BadInput;
  }

  // The guide's real motion, when it is not the planned walk (issue 19): a detour via a
  // point (planned as one more stop), seeded speed changes and pauses, or a recorded walk.
  const GuidePerturbSpec& q = tour->guide.perturb;
  if (q.detour) {
    if (outside(q.via_x_m, q.via_z_m)) {
      std::snprintf(buf, sizeof buf, "guide.perturb.detour.via (%g, %g) lies outside the model (x %g .. %g, z %g .. %g)",
                    q.via_x_m, q.via_z_m, x0, x1, z0, z1);
      diag.error(tour->file, q.detour_line, buf);
      return PipelineStatus::BadInput;
    }
    std::vector<GuideStop> via = stops;
    via.insert(via.begin() + q.before_stop, GuideStop{mapU(q.via_x_m), mapV(q.via_z_m), 0.0, std::nullopt, "detour"});
    GuidePlan detoured = planGuide(g, gp, mapU(tour->guide.start_x_m), mapV(tour->guide.start_z_m),
                                   radians(tour->guide.start_heading_deg), via);
    if (detoured.status != GuideStatus::Ok) {
      int line = 0;
      diag.error(tour->file, q.detour_line,
                 "guide.perturb.detour cannot be walked: " + guideFailure(&*tour, via, gp, detoured, line) +
                     " (with the detour counted as a stop); move guide.perturb.detour.via");
      return PipelineStatus::Infeasible;
    }
    t.walk = std::move(detoured);
  }
  GuidePerturbation perturbation;
  perturbation.seed = q.seed, perturbation.speed_change = q.speed, perturbation.change_every_s = q.every_s;
  perturbation.pauses = q.pauses, perturbation.pause_s = q.pause_s;
  if (!t.recorded_guide.empty()) {
    if (q.line) {
      diag.error(tour->file, q.line, "guide.perturb and --guide both give the guide's motion; use one of them");
      return PipelineStatus::BadInput;
    }
    GuidePlan recorded = t.walk;  // the planned stops, times replaced by the file's
    if (!readGuideCsv(t.recorded_guide, tour->time_step_s, recorded, diag)) return PipelineStatus::BadInput;
    std::string why;  // bounded work downstream, as a planned walk's (guide.h)
    const double steps = static_cast<double>(recorded.samples.size());
    if (!(steps <= kMaxGuideSteps) || !fitsMemoryBudget(steps * kBytesPerStep, why)) {
      diag.error(t.recorded_guide, 0, "holds " + std::to_string(recorded.samples.size()) + " steps; planning on them " +
                                          (why.empty() ? "is more than a plan takes" : why));
      return PipelineStatus::BadInput;
    }
    for (std::size_t k = 0; k < recorded.samples.size(); ++k) {
      const GuideSample& s = recorded.samples[k];
      if (!g.inside(g.cellU(s.u_m), g.cellV(s.v_m))) {
        std::snprintf(buf, sizeof buf, "the guide at (%g, %g) lies outside the model (x %g .. %g, z %g .. %g)",
                      s.u_m, -s.v_m, x0, x1, z0, z1);
        diag.error(t.recorded_guide, static_cast<int>(k) + 2, buf);
        return PipelineStatus::BadInput;
      }
    }
    // The stops' times: the first sample within a guide's radius of each stop, in order.
    std::size_t from = 0;
    for (std::size_t s = 0; s < recorded.stops.size() && s < recorded.arrival_s.size(); ++s) {
      std::size_t k = from;
      while (k < recorded.samples.size() &&
             std::hypot(recorded.samples[k].u_m - recorded.stops[s].u_m, recorded.samples[k].v_m - recorded.stops[s].v_m) >
                 gp.radius_m)
        ++k;
      if (k == recorded.samples.size()) {
        recorded.arrival_s.resize(s), recorded.departure_s.resize(s);  // the stops not reached
        diag.warning(t.recorded_guide, 0, "the recorded walk does not reach stop " + std::to_string(s + 1) + " (" +
                                               recorded.stops[s].label + "); its viewpoint and dwell are left out");
        recorded.stops.resize(s);
        break;
      }
      recorded.arrival_s[s] = recorded.samples[k].t_s;
      std::size_t e = k;
      while (e + 1 < recorded.samples.size() &&
             std::hypot(recorded.samples[e + 1].u_m - recorded.stops[s].u_m, recorded.samples[e + 1].v_m - recorded.stops[s].v_m) <=
                 gp.radius_m)
        ++e;
      recorded.departure_s[s] = recorded.samples[e].t_s;
      from = e;
    }
    t.walk = std::move(recorded);
  } else if (perturbation.any()) {
    t.walk = perturbWalk(t.walk, perturbation, tour->time_step_s);
    if (t.walk.status == GuideStatus::TooLong) {
      diag.error(tour->file, q.line, "guide.perturb: " + t.walk.too_long + "; make the pauses shorter or fewer");
      return PipelineStatus::BadInput;
    }
  }
  // Obstacles that appear (online.edits): the guide re-plans round each from where it is.
  if (const PipelineStatus edited = applyWorldEdits(t); edited != PipelineStatus::Ok) return edited;
  t.target = targetOf(t.walk);
  t.op = observerParamsOf(*tour);
  return PipelineStatus::Ok;
}

namespace {
// The smoothed camera's look direction (dampViewAngles): its time scale [s], and the yaw
// acceleration aimed at [deg/s²].
constexpr double kViewTimeScaleS = 0.8, kMaxYawAccelDegps2 = 90;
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
  Diagnostics& diag = t.diag;
  t.embed_model = req.embed_model;
  const std::optional<Tour>& tour = t.tour;
  const std::optional<Layout>& layout = t.layout;
  char buf[1024];
  // The camera (paper §3–4): CT'' over the guide's samples.
  const std::vector<TargetState>& target = t.target;
  const CameraSpec& cs = tour->camera;
  {
    // Preference windows: the later one applies where two overlap (preferenceAt), and one
    // that starts after the walk never applies; both are said, at the window's line.
    const std::vector<PreferenceWindow>& w = tour->preferences;
    const double end_s = target.empty() ? 0 : (target.size() - 1) * t.op.dt_s;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i].from_s >= end_s + 1e-9) {
        std::snprintf(buf, sizeof buf, "preferences[%zu] starts at %g s, after the tour ends (%.1f s): it never applies", i,
                      w[i].from_s, end_s);
        diag.warning(tour->file, w[i].line, buf);
      }
      for (std::size_t j = 0; j < i; ++j)
        if (w[i].from_s < w[j].to_s - 1e-9 && w[j].from_s < w[i].to_s - 1e-9) {
          std::snprintf(buf, sizeof buf,
                        "preferences[%zu] (%g-%g s) overlaps preferences[%zu] (%g-%g s); where they overlap, "
                        "preferences[%zu] applies",
                        i, w[i].from_s, w[i].to_s, j, w[j].from_s, w[j].to_s, i);
          diag.warning(tour->file, w[i].line, buf);
          break;
        }
    }
  }
  {
    // A view distance beyond the map's diagonal sees nothing more and only makes CT''
    // larger (camera.distance.max 1e5 asked for gigabytes and could end in a false "no
    // path"): it is cut to the diagonal, with a warning.
    const OccupancyGrid& sg = layout->sight_grid;
    const double diagonal = std::hypot(sg.width, sg.height) * sg.cell_m;
    if (t.op.l_max_m > diagonal && diagonal >= t.op.l_min_m) {
      std::snprintf(buf, sizeof buf, "camera.distance.max %.1f m is longer than the map's diagonal (%.1f m); using %.1f m",
                    t.op.l_max_m, diagonal, diagonal);
      diag.warning(tour->file, cs.distance_line, buf);
      t.op.l_max_m = diagonal;
      t.op.start_l_m = std::min(t.op.start_l_m, diagonal);
    }
  }
  const ObserverParams& op = t.op;
  const std::vector<ViewPreference> prefs = preferencesOf(*tour);
  t.planner = req.planner.empty() ? tour->planner : req.planner;
  const std::string& planner = t.planner;
  // The distance map: one bin per camera angle step (at most 180), and no more than
  // 512 MB; below 24 bins it would settle too little to pay off, so none is built (the
  // plan is the same, the exact tests decide everything).
  std::unique_ptr<DistanceMap>& dm = t.dm;
  const double cells = static_cast<double>(layout->sight_grid.width) * layout->sight_grid.height;
  const int dm_bins = static_cast<int>(std::min({180.0, std::round(360.0 / cs.angle_step_deg), std::floor(512e6 / cells)}));
  t.distance_map_s = 0;
  if (req.distance_map && planner != "reactive" && dm_bins >= 24) {
    char key[64];
    std::snprintf(key, sizeof key, "%d %.17g", dm_bins, op.l_max_m);
    if (!dm || t.dm_key != key) {
      const auto t_dm = std::chrono::steady_clock::now();
      dm = std::make_unique<DistanceMap>(layout->sight_grid, dm_bins, op.l_max_m);
      t.dm_key = key, t.distance_map_s = secondsSince(t_dm);
    }
  } else {
    dm.reset(), t.dm_key.clear();
  }
  t.sight = std::make_unique<SightIndex>(layout->sight_grid, op.camera_radius_m, dm.get());
  // A map too large for the distance map (a plant): exact rays cached per (step, alpha)
  // instead (8 bytes each); --no-distance-map keeps the paper's segment test per cell.
  t.sight->setExactRays(req.distance_map && planner != "reactive");
  const SightIndex& sight = *t.sight;
  // The layouts after each obstacle that appears (online.edits), indexed like the first;
  // timed as part of the re-planning. No distance map: building one again would take
  // longer than the search it speeds up (the plans are the same without it).
  t.dm_after.clear(), t.sight_index_after.clear();
  for (const OccupancyGrid& g : t.sight_after) {
    const auto t_index = std::chrono::steady_clock::now();
    t.dm_after.push_back(nullptr);
    t.sight_index_after.push_back(std::make_unique<SightIndex>(g, op.camera_radius_m, nullptr));
    t.replan_camera_s += secondsSince(t_index);
  }
  const bool edited = !t.edits.empty();
  if (edited && wantsOnline(*tour, req)) {
    diag.error(tour->file, tour->online_line,
               "online.mode and commands execute a plan made in advance; with online.edits the plan changes as boxes "
               "appear: give one or the other");
    return PipelineStatus::BadInput;
  }
  if (planner == "receding") {
    // The guide's motion unknown in advance (observer/receding.h): revealed step by step.
    if (wantsOnline(*tour, req)) {
      diag.error(tour->file, tour->online_line,
                 "online.mode and commands execute a plan made in advance; the receding camera plans on-line itself: "
                 "use planner best-first or optimal with them, or remove them");
      return PipelineStatus::BadInput;
    }
    RecedingParams rp;
    rp.window = cs.window, rp.budget_us = cs.budget_us;
    ConstantTurnPredictor predictor;
    std::vector<SightChange> world{{0, &sight}};  // it sees each box when it appears
    for (std::size_t i = 0; i < t.edits.size(); ++i) world.push_back({t.edits[i].step, t.sight_index_after[i].get()});
    t.camera_as_executed = planReceding(world, target, op, prefs, rp, predictor, &t.receding);
    // A box over the camera: left (a warning) or it shut the camera in (exit 3, which and when).
    if (const PipelineStatus escapes = reportRecedingEscapes(t); escapes != PipelineStatus::Ok) return escapes;
  } else {
    // With online.edits the camera is planned on the walk known before the first box, and
    // re-planned from its configuration when each appears (world_edits.h).
    CameraRequest creq;
    creq.kind = planner == "optimal" ? PlannerKind::Optimal : planner == "reactive" ? PlannerKind::Reactive : PlannerKind::BestFirst;
    const bool reactive = creq.kind == PlannerKind::Reactive;  // no look-ahead: the walk as it happens
    creq.sight = &sight, creq.target = edited && !reactive ? &t.known_targets[0] : &target, creq.params = op, creq.prefs = prefs;
    creq.max_nodes = req.max_nodes, creq.time_budget_s = req.time_budget_s;
    t.camera_as_executed = planCamera(creq);
    if (edited && t.camera_as_executed.found)
      if (const PipelineStatus replanned = replanCameraAtEdits(t, creq, t.camera_as_executed); replanned != PipelineStatus::Ok) return replanned;
  }
  CameraPlan& cam = t.camera_as_executed;
  const auto t_checks = std::chrono::steady_clock::now();
  // Cameras that cannot see ahead (reactive, receding) may lose the guide; the others may not.
  const bool may_lose_sight = cam.kind == PlannerKind::Reactive || cam.kind == PlannerKind::Receding;
  if (cam.status == CameraStatus::TooLarge || cam.status == CameraStatus::BadRequest) {
    // The tour's camera settings make a CT'' the planners do not take.
    diag.error(tour->file, 0,
               "the camera cannot be planned with these settings (" + cam.message +
                   "); make the tour shorter or time_step larger, or camera.distance's range, camera.angle.range or "
                   "layout.cell coarser");
    return PipelineStatus::BadInput;
  }
  if (cam.status == CameraStatus::BudgetExhausted) {
    std::snprintf(buf, sizeof buf, "the %s camera planner used up its budget at t = %.1f s without a path; give it more",
                  planner.c_str(), std::max(cam.fail_step, 0) * op.dt_s);
    diag.error(tour->file, 0, buf);
    return PipelineStatus::Infeasible;
  }
  if (!cam.found) {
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
    std::snprintf(buf, sizeof buf,
                  "no camera path keeps the guide in view (%s): from t = %.1f s, with the guide at %s%s%s, no camera "
                  "position %.1f-%.1f m away within the speed limit of %.1f m/s sees it; widen camera.distance, "
                  "raise camera.v_max or move the stop",
                  planner.c_str(), k * op.dt_s, xz(target[k].u_m, target[k].v_m).c_str(),
                  nearObject(*layout, target[k].u_m, target[k].v_m).c_str(), turning.c_str(), op.l_min_m, op.l_max_m,
                  op.v_max_mps);
    diag.error(tour->file, 0, buf);
    return PipelineStatus::Infeasible;
  }
  if (cam.kind != PlannerKind::Reactive) {
    if (edited) auditAcrossEdits(t, cam);  // each step against the layout in force then
    else auditCameraPlan(layout->sight_grid, target, op, cam);
  }
  if (cam.kind == PlannerKind::Receding) {
    // What it guarantees whatever the guide does, audited exactly: no move over v_max, the
    // camera's disk never in an obstacle (occluded steps are its honest record) but while it
    // leaves a box that appeared over it (receding.h; reportRecedingEscapes named each).
    std::vector<std::unique_ptr<ObstacleAudit>> exact;
    exact.push_back(std::make_unique<ObstacleAudit>(layout->sight_grid));
    for (const OccupancyGrid& g : t.sight_after) exact.push_back(std::make_unique<ObstacleAudit>(g));
    int inside = 0;
    std::size_t in_force = 0;
    for (std::size_t k = 0; k < cam.steps.size(); ++k) {
      while (in_force < t.edits.size() && static_cast<std::size_t>(t.edits[in_force].step) <= k) ++in_force;
      const bool leaving = k < t.receding.escaping.size() && t.receding.escaping[k];
      // diskClear tests the obstacles' edges; a disk wholly inside a box standing in a room
      // passes it, so the centre's cell is asked too (a blocked cell is in an obstacle).
      const OccupancyGrid& g = in_force == 0 ? layout->sight_grid : t.sight_after[in_force - 1];
      const double u = cam.steps[k].u_m, v = cam.steps[k].v_m;
      const bool centre_blocked = !g.inside(g.cellU(u), g.cellV(v)) || g.isBlocked(g.cellU(u), g.cellV(v));
      inside += !leaving && (centre_blocked || !exact[in_force]->diskClear(u, v, std::max(op.camera_radius_m, 1e-9)));
    }
    if (inside || cam.vmax_violations) {
      std::snprintf(buf, sizeof buf, "internal error: the receding camera failed its audit (%d steps in an obstacle, %d speed violations)",
                    inside, cam.vmax_violations);
      diag.error(tour->file, 0, buf);
      return PipelineStatus::Internal;
    }
  }
  // On-line commands (online.mode, online.commands, --commands): the executed camera
  // replaces the plan, which is kept in t.camera_as_planned (online_run.h).
  if (cam.kind == PlannerKind::Reactive || (!may_lose_sight && !cam.occluded_steps && !cam.vmax_violations))
    if (const PipelineStatus online = runOnline(req, t); online != PipelineStatus::Ok) return online;
  // beta: keep the guide within 60 % of half the horizontal field of view of the frame
  // that is rendered (--size when given, else the tour's render.size).
  const int frame_w = req.frame_width_px > 0 ? req.frame_width_px : tour->render.width_px;
  const int frame_h = req.frame_height_px > 0 ? req.frame_height_px : tour->render.height_px;
  const double max_beta = maxViewAngle(*tour, frame_w, frame_h), framing = radians(cs.framing_deg);
  if (std::fabs(framing) > max_beta) {
    std::snprintf(buf, sizeof buf,
                  "camera.framing %.1f deg puts the guide too near the frame's edge: at most %.1f deg with camera.fov "
                  "%.0f deg and a %d x %d frame",
                  cs.framing_deg, degrees(max_beta), cs.fov_deg, frame_w, frame_h);
    diag.error(tour->file, 0, buf);
    return PipelineStatus::BadInput;
  }
  // Smoothing (smoothing.h): the path the frames, the exports and the map show; the raw
  // one is kept for the figures (and camera_raw.csv). The view angle of a smoothed path
  // follows the offline look direction (dampViewAngles), so the yaw is smooth too.
  t.smoothed = false;
  if (req.smoothing && cs.smoothing && !may_lose_sight && !edited && !cam.occluded_steps && !cam.vmax_violations) {
    t.camera_before_smoothing = cam;
    const SmoothingParams sp = smoothingParamsOf(*tour, req.frames_per_s);  // frames checked like steps
    const ObstacleAudit exact(layout->sight_grid);
    t.smoothing = smoothCameraPath(cam, sight, target, op, prefs, sp, &exact);
    t.smoothed = t.smoothing.smoothed;
    if (t.smoothed) auditCameraPlan(exact, target, op, cam);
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
  if (!may_lose_sight && (cam.occluded_steps || cam.vmax_violations)) {
    std::snprintf(buf, sizeof buf, "internal error: the %s plan failed its audit (%d occluded steps, %d speed violations)",
                  planner.c_str(), cam.occluded_steps, cam.vmax_violations);
    diag.error(tour->file, 0, buf);
    return PipelineStatus::Internal;
  }
  t.checks_s = secondsSince(t_checks);
  return PipelineStatus::Ok;
}

bool writePlanFiles(PlannedTour& t, const std::string& dir, nlohmann::json& report, const std::string& shown_as) {
  std::string why;
  const Tour* tour = &*t.tour;
  const Layout* layout = &*t.layout;
  const GuidePlan& plan = t.walk;
  const CameraPlan& cam = t.camera_as_executed;
  const ObserverParams& op = t.op;
  const CameraSpec& cs = tour->camera;
  const GuideParams& gp = t.gp;
  const std::string& planner = t.planner;
  const OccupancyGrid& g = layout->walk_grid;
  const DistanceMap* dm = t.dm.get();
  char buf[512];
  MapPicture pic;
  std::snprintf(buf, sizeof buf, "%s: the guide (red, %.0f m in %.0f s, %zu stops) and the %s camera (green, lines of sight every 4 s)",
                t.tour_path.c_str(), plan.length_m, plan.duration_s, plan.stops.size(), planner.c_str());
  pic.title = buf;
  for (const GuideSample& s : plan.samples) pic.guide_path.push_back({s.u_m, s.v_m});
  for (const CameraStep& s : cam.steps) pic.camera_path.push_back({s.u_m, s.v_m});
  if (!t.online_mode.empty()) {
    for (const CameraStep& s : t.camera_as_planned.steps) pic.planned_camera_path.push_back({s.u_m, s.v_m});
    pic.title += "; as executed under on-line commands (" + t.online_mode + "), the plan dashed in blue";
  }
  for (std::size_t k = 0; k < cam.steps.size(); k += static_cast<std::size_t>(std::max(1.0, 4.0 / op.dt_s)))
    pic.sight_lines.push_back({{cam.steps[k].u_m, cam.steps[k].v_m}, {plan.samples[k].u_m, plan.samples[k].v_m}});
  for (const PlannedTour::AppearingBox& b : t.edits) {
    std::snprintf(buf, sizeof buf, "%s from %.1f s", b.label.c_str(), b.at_s);
    pic.boxes.push_back({b.u0_m, b.v0_m, b.u1_m, b.v1_m, buf});
  }
  pic.stops.push_back({plan.start_u_m, plan.start_v_m, "", 0});
  for (std::size_t k = 0; k < plan.stops.size(); ++k)
    pic.stops.push_back({plan.stops[k].u_m, plan.stops[k].v_m, plan.stops[k].label, static_cast<int>(k + 1)});
  const auto t_files = std::chrono::steady_clock::now();
  // Each writer's own reason for a failure, never an errno left by an earlier call: the
  // layout files' writers are stdio ones, so errno is cleared just before them and read just
  // after; the others return theirs in `why`.
  errno = 0;
  bool files_ok = writeLayoutFiles(*layout, tour->model, dir);
  if (!files_ok && errno != 0) why = std::strerror(errno);  // e.g. "No space left on device"
  files_ok = files_ok && writeGuideCsv(plan, layout->floor_y_m, dir + "/guide.csv", why) &&
             writeCameraCsv(cam, plan, layout->floor_y_m, cs.height_m, cs.look_at_height_m, dir + "/camera.csv", why) &&
             (!t.smoothed || writeCameraCsv(t.camera_before_smoothing, plan, layout->floor_y_m, cs.height_m, cs.look_at_height_m,
                                            dir + "/camera_raw.csv", why)) &&
             (t.online_mode.empty() ||
              (writeCameraCsv(t.camera_as_planned, plan, layout->floor_y_m, cs.height_m, cs.look_at_height_m,
                              dir + "/camera_planned.csv", why) &&
               writeOnlineCsv(t, dir + "/online.csv", why))) &&
             writeTourFiles(t, dir, report, why);
  t.files_s = secondsSince(t_files);
  const auto t_map = std::chrono::steady_clock::now();
  std::vector<MapTile> tiles;
  const bool ok =
      files_ok && writeMapPictures(*layout, pic, dir + "/map.svg", dir + "/map.png", why, dir + "/map_tiles", &tiles);
  t.map_s = secondsSince(t_map);
  t.map_tiles.clear();
  nlohmann::json tiles_json = nlohmann::json::array();
  for (const MapTile& m : tiles) {
    t.map_tiles.push_back(m.name);
    tiles_json.push_back({{"name", m.name},
                          {"file", "map_tiles/" + m.name + ".png"},
                          {"x_m", {m.u0_m, m.u1_m}},
                          {"z_m", {-m.v1_m, -m.v0_m}}});
  }
  report["map_tiles"] = tiles_json;
  report["tour"] = t.tour_path;
  report["model"] = tour->model;
  report["stage_times_s"] = {{"load", t.load_s}, {"layout", t.layout_s}, {"guide", plan.plan_s}};
  report["grid"] = {{"width", g.width}, {"height", g.height}, {"cell_m", g.cell_m}};
  nlohmann::json stops_json = nlohmann::json::array();
  for (std::size_t k = 0; k < plan.stops.size(); ++k)
    stops_json.push_back({{"label", plan.stops[k].label},
                          {"position_xz_m", {plan.stops[k].u_m, -plan.stops[k].v_m}},
                          {"arrival_s", plan.arrival_s[k]},
                          {"departure_s", plan.departure_s[k]}});
  report["guide"] = {{"length_m", plan.length_m},       {"duration_s", plan.duration_s},
                     {"min_clearance_m", plan.min_clearance_m}, {"radius_m", gp.radius_m},
                     {"pivots", plan.pivots},            {"pieces", plan.pieces.size()},
                     {"samples", plan.samples.size()},   {"stops", stops_json},
                     {"warnings", plan.warnings}};
  double l_sum = 0, l_min_seen = 1e300;
  for (const CameraStep& s : cam.steps) l_sum += s.l_m, l_min_seen = std::min(l_min_seen, s.l_m);
  report["camera"] = {{"planner", planner},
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
  if (cam.kind == PlannerKind::Receding) {
    const RecedingStats& rs = t.receding;
    const StepTimes st = summarizeStepTimes(rs.step_us);
    report["camera"]["receding"] = {{"window", cs.window == 0 ? nlohmann::json("whole") : nlohmann::json(cs.window)},
                                    {"budget_us", cs.budget_us},
                                    {"predictor", "constant speed and turn rate"},
                                    {"steps_in_view_share", cam.steps.empty() ? 0.0 : 1.0 - double(cam.occluded_steps) / cam.steps.size()},
                                    {"longest_occlusion_s", rs.longest_occlusion_steps * op.dt_s},
                                    {"steps_without_legal_start", rs.fallback_steps},
                                    {"step_us", {{"mean", st.mean_us}, {"p99", st.p99_us}, {"max", st.max_us}}}};
  }
  if (!t.edits.empty()) {
    nlohmann::json edits = nlohmann::json::array();
    for (const PlannedTour::AppearingBox& b : t.edits)
      edits.push_back({{"label", b.label},
                       {"at_s", b.at_s},
                       {"step", b.step},
                       {"box_xz_m", {mapU(b.u0_m), -b.v1_m, mapU(b.u1_m), -b.v0_m}},
                       {"height_m", b.height_m},
                       {"blocks_sight", b.blocks_sight}});
    report["online_edits"] = {{"boxes", edits},
                              {"replan_guide_s", t.replan_guide_s},
                              {"replan_camera_s", t.replan_camera_s},
                              {"replan_total_s", t.replan_guide_s + t.replan_camera_s}};
  }
  const GuidePerturbSpec& q = tour->guide.perturb;
  report["guide"]["motion"] = !t.recorded_guide.empty() ? nlohmann::json{{"recorded", t.recorded_guide}}
                              : q.line ? nlohmann::json{{"perturbed", {{"seed", q.seed}, {"speed", q.speed}, {"every_s", q.every_s},
                                                                       {"pauses", q.pauses}, {"pause_s", q.pause_s},
                                                                       {"detour", q.detour}}}}
                                       : nlohmann::json("as planned");
  auto motionJson = [](const CameraMotion& m) {
    return nlohmann::json{{"accel_rms_mps2", m.accel_rms_mps2}, {"accel_max_mps2", m.accel_max_mps2},
                          {"jerk_max_mps3", m.jerk_max_mps3},   {"speed_max_mps", m.speed_max_mps},
                          {"reversals", m.reversals},           {"yaw_rate_max_degps", m.yaw_rate_max_dps},
                          {"yaw_accel_max_degps2", m.yaw_accel_max_dps2}};
  };
  report["camera"]["motion"] = {{"raw", motionJson(t.motion_before_smoothing)}, {"as_written", motionJson(t.motion)},
                                {"reversal_speed_mps", kReversalSpeedMps}};
  report["camera"]["smoothing"] = {{"on", t.smoothed},
                                   {"message", t.smoothing.message},
                                   {"rounds", t.smoothing.rounds},
                                   {"pulled_steps", t.smoothing.pulled_steps},
                                   {"pinned_steps", t.smoothing.pinned_steps},
                                   {"exact_pinned_steps", t.smoothing.exact_pinned},
                                   {"harder_steps", t.smoothing.harder_steps},
                                   {"pinned_at_s", [&] {
                                      nlohmann::json a = nlohmann::json::array();
                                      for (int k : t.smoothing.pinned) a.push_back(k * op.dt_s);
                                      return a;
                                    }()},
                                   {"seconds", t.smoothing.seconds},
                                   {"raw_cost", t.smoothed ? t.camera_before_smoothing.cost.total : cam.cost.total}};
  // The stages in the order they run; "total" (the command's) also holds reading the tour.
  report["stage_times_s"]["distance_map"] = t.distance_map_s + t.sight->buildSeconds();
  report["stage_times_s"]["camera"] = cam.plan_s;
  report["stage_times_s"]["checks"] = t.checks_s;
  report["stage_times_s"]["files"] = t.files_s;
  report["stage_times_s"]["map"] = t.map_s;
  if (!t.online_mode.empty()) report["online"] = onlineReport(t);
  if (!ok)
    t.diag.error(shown_as.empty() ? dir : shown_as, 0, "cannot write the plan's files" + (why.empty() ? std::string() : " (" + why + ")"));
  return ok;
}

}  // namespace tourgen
