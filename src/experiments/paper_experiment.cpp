// The paper's experiment (§5.2): see paper_experiment.h.
#include "tourgen/experiments/paper_experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "tourgen/base/output_folder.h"
#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/layout/audit.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen {
namespace {

template <class F>
double medianSeconds(int runs, F f) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct WeightSet {
  const char* name;
  double w[4];
};
const WeightSet kWeightSets[] = {{"prefer distance (Figure 3a): w = 1, 10, 1, 1", {1, 10, 1, 1}},
                                 {"prefer angle (Figure 3b): w = 1, 1, 10, 1", {1, 1, 10, 1}}};

/// What every weight set is planned on: the walk, the parameters, the distance map and the
/// camera-disk indices with and without it.
struct Bench {
  const PlannedTour& t;
  ObserverParams op;
  std::unique_ptr<DistanceMap> dm;
  std::unique_ptr<SightIndex> with_dm, without_dm;
  SmoothingParams sp;
  ObstacleAudit exact;  ///< the smoother's and the smoothed paths' audit
  double max_beta_rad = 0, framing_rad = 0;
  explicit Bench(const PlannedTour& planned) : t(planned), exact(planned.layout->sight_grid) {}
};

nlohmann::json scenarioJson(const PaperExperimentOptions& o, const Bench& b) {
  const Tour& tour = *b.t.tour;
  const CameraSpec& cs = tour.camera;
  const ObserverParams& op = b.op;
  const CTSpace ct = makeCTSpace(static_cast<int>(b.t.target.size()), op);
  return {{"tour", o.tour},
          {"workspace_cells", {b.t.layout->walk_grid.width, b.t.layout->walk_grid.height}},
          {"time_steps", ct.steps},
          {"ct_cells", {ct.steps, ct.n_l, ct.n_alpha}},
          {"l_min_l0_l_max_units", {op.l_min_m / tour.cell_m, 2.0 / tour.cell_m, op.l_max_m / tour.cell_m}},
          {"alpha_deg", {-cs.angle_range_deg, cs.angle_range_deg, cs.angle_step_deg}},
          {"runs_per_median", o.runs},
          {"f4", op.f4 == F4Mode::World ? "world" : "paper"}};
}

/// The distance map (the rotated sweep, and the paper's C-obstacles, timed) and the
/// per-layout index of the camera's disk (distance transform), built once like the distance
/// map; the searches are timed without it, as the paper times its search.
nlohmann::json buildIndices(int runs, Bench& b) {
  const Layout& layout = *b.t.layout;
  const CameraSpec& cs = b.t.tour->camera;
  const ObserverParams& op = b.op;
  const double dm_s = medianSeconds(runs, [&] {
    b.dm = std::make_unique<DistanceMap>(layout.sight_grid, static_cast<int>(std::lround(360.0 / cs.angle_step_deg)), op.l_max_m);
  });
  const double dm_paper_s = medianSeconds(std::max(1, runs / 3), [&] {
    DistanceMap cobst(layout.sight_grid, b.dm->bins(), op.l_max_m, DistanceMap::Build::CObstacles);
  });
  const double index_s = medianSeconds(runs, [&] {
    b.with_dm = std::make_unique<SightIndex>(layout.sight_grid, op.camera_radius_m, b.dm.get());
  });
  b.without_dm = std::make_unique<SightIndex>(layout.sight_grid, op.camera_radius_m);
  return {{"median_build_s", dm_s}, {"c_obstacles_median_build_s", dm_paper_s}, {"bins", b.dm->bins()},
          {"bytes", b.dm->bytes()}, {"sight_index_median_build_s", index_s}};
}

/// Figure 3's point in numbers: the mean distance of l from l0 and of alpha from alpha0.
nlohmann::json deviationJson(const CameraPlan& c, const ViewPreference& pref) {
  double dl = 0, da = 0;
  for (const CameraStep& s : c.steps) dl += std::fabs(s.l_m - pref.l0_m), da += std::fabs(s.alpha_rad - pref.alpha0_rad);
  const double n = std::max<std::size_t>(1, c.steps.size());
  return {{"mean_abs_l_minus_l0_m", dl / n}, {"mean_abs_alpha_minus_alpha0_deg", degrees(da / n)}};
}

nlohmann::json motionJson(const CameraPlan& c, const Bench& b) {
  const CameraMotion m = cameraMotion(c.steps, b.t.target, b.op.dt_s);
  return {{"accel_rms_mps2", m.accel_rms_mps2}, {"accel_max_mps2", m.accel_max_mps2},
          {"jerk_max_mps3", m.jerk_max_mps3},   {"reversals", m.reversals},
          {"yaw_rate_max_degps", m.yaw_rate_max_dps}, {"yaw_accel_max_degps2", m.yaw_accel_max_dps2}};
}

/// One planner's path, and the same path smoothed (timed like the planners) with its report.
struct Planned {
  CameraPlan raw, smooth;
  SmoothingReport report;
  double plan_s = 0, smooth_s = 0;
};

nlohmann::json smoothJson(const Planned& p, const ViewPreference& pref, const Bench& b) {
  const CameraPlan& c = p.smooth;
  const SmoothingReport& r = p.report;
  return {{"smoothed", r.smoothed},         {"median_s", p.smooth_s},
          {"rounds", r.rounds},             {"pinned_steps", r.pinned_steps},
          {"pulled_steps", r.pulled_steps}, {"cost", c.cost.total},
          {"raw_cost", p.raw.cost.total},   {"deviation", deviationJson(c, pref)},
          {"occluded_steps", c.occluded_steps}, {"vmax_violations", c.vmax_violations},
          {"motion", motionJson(c, b)},     {"raw_motion", motionJson(p.raw, b)}};
}

/// Figure 3 as maps: the target's walk, the camera path (smoothed unless --no-smoothing)
/// and its lines of sight every 2 s. False with the error in `diag`.
bool writeFigure3Map(const PaperExperimentOptions& o, const Bench& b, OutputFolder& folder, int set, bool best_first,
                     const Planned& p, Diagnostics& diag) {
  const std::vector<TargetState>& target = b.t.target;
  const CameraPlan& c = o.smoothing ? p.smooth : p.raw;
  MapPicture pic;
  pic.title = std::string(best_first ? "best-first" : "optimal") + (o.smoothing ? ", smoothed" : "") + ", " +
              kWeightSets[set].name + " (red: target, green: observer)";
  pic.max_size_px = 900;
  for (const TargetState& s : target) pic.guide_path.push_back({s.u_m, s.v_m});
  for (const CameraStep& s : c.steps) pic.camera_path.push_back({s.u_m, s.v_m});
  for (std::size_t k = 0; k < c.steps.size(); k += 20)
    pic.sight_lines.push_back({{c.steps[k].u_m, c.steps[k].v_m}, {target[k].u_m, target[k].v_m}});
  const std::string stem = folder.file(std::string("figure3") + (set == 0 ? "a" : "b") + (best_first ? "_best_first" : "_optimal"));
  std::string why;
  if (writeMapPictures(*b.t.layout, pic, stem + ".svg", stem + ".png", why)) return true;
  diag.error(o.maps, 0, why);
  return false;
}

/// The planners on one weight set: the results' entry. False with the error in `diag` when
/// a map cannot be written.
bool runWeightSet(const PaperExperimentOptions& o, const Bench& b, int set, OutputFolder* maps, nlohmann::json& result,
                  Diagnostics& diag) {
  const std::vector<TargetState>& target = b.t.target;
  const OccupancyGrid& sight = b.t.layout->sight_grid;
  const ObserverParams& op = b.op;
  ViewPreference pref;
  pref.l0_m = 2.0, pref.alpha0_rad = 0;
  std::copy(kWeightSets[set].w, kWeightSets[set].w + 4, pref.w);
  const std::vector<ViewPreference> prefs{pref};
  Planned bf, opt;
  CameraPlan bf_nodm, re;
  bf.plan_s = medianSeconds(o.runs, [&] { bf.raw = planBestFirst(*b.with_dm, target, op, prefs); });
  const double bf_nodm_s = medianSeconds(o.runs, [&] { bf_nodm = planBestFirst(*b.without_dm, target, op, prefs); });
  opt.plan_s = medianSeconds(o.runs, [&] { opt.raw = planOptimal(*b.with_dm, target, op, prefs); });
  const double re_s = medianSeconds(o.runs, [&] { re = planReactive(sight, target, op, prefs); });
  auditCameraPlan(sight, target, op, bf.raw);
  auditCameraPlan(sight, target, op, opt.raw);
  // Smoothing (smoothing.h) of both, timed like the planners, then audited the same way;
  // the view angles as `tourgen plan` gives them, for the yaw figures.
  const ObstacleAudit& exact = b.exact;
  for (Planned* p : {&bf, &opt}) {
    p->smooth = p->raw;
    p->smooth_s = medianSeconds(o.runs, [&] {
      p->smooth = p->raw;
      p->report = smoothCameraPath(p->smooth, *b.with_dm, target, op, prefs, b.sp, &exact);
    });
  }
  auditCameraPlan(exact, target, op, bf.smooth);
  auditCameraPlan(exact, target, op, opt.smooth);
  for (Planned* p : {&bf, &opt}) viewAngles(p->raw, target, op, b.max_beta_rad, b.framing_rad, false);
  for (Planned* p : {&bf, &opt}) viewAngles(p->smooth, target, op, b.max_beta_rad, b.framing_rad, true);
  if (maps && (!writeFigure3Map(o, b, *maps, set, true, bf, diag) || !writeFigure3Map(o, b, *maps, set, false, opt, diag)))
    return false;
  result = {{"weights", kWeightSets[set].name},
            {"smoothing", {{"best_first", smoothJson(bf, pref, b)}, {"optimal", smoothJson(opt, pref, b)}}},
            {"best_first_without_dm", {{"median_s", bf_nodm_s}, {"exact_segment_tests", bf_nodm.exact_los_tests}}},
            {"best_first", {{"found", bf.raw.found}, {"status", toString(bf.raw.status)}, {"median_s", bf.plan_s},
                            {"cells_visited", bf.raw.cells_visited}, {"exact_segment_tests", bf.raw.exact_los_tests},
                            {"legality_checks", bf.raw.legality_checks}, {"cost", bf.raw.cost.total},
                            {"deviation", deviationJson(bf.raw, pref)}, {"occluded_steps", bf.raw.occluded_steps},
                            {"vmax_violations", bf.raw.vmax_violations}}},
            {"optimal", {{"found", opt.raw.found}, {"status", toString(opt.raw.status)}, {"median_s", opt.plan_s},
                         {"legal_cells_reached", opt.raw.cells_visited}, {"exact_rays", opt.raw.exact_los_tests},
                         {"legality_checks", opt.raw.legality_checks}, {"deviation", deviationJson(opt.raw, pref)},
                         {"cost", opt.raw.cost.total}, {"occluded_steps", opt.raw.occluded_steps},
                         {"vmax_violations", opt.raw.vmax_violations}}},
            {"reactive", {{"median_s", re_s}, {"cost", re.cost.total}, {"occluded_steps", re.occluded_steps},
                          {"deviation", deviationJson(re, pref)}, {"pops", re.vmax_violations}}}};
  return true;
}

}  // namespace

PipelineStatus runPaperExperiment(const PaperExperimentOptions& o, nlohmann::json& j, Diagnostics& diag) {
  // The same path as `tourgen plan` up to the guide's walk (tourgen/pipeline/pipeline.h).
  PlannedTour t;
  auto failed = [&](PipelineStatus status) {
    diag = t.diag;
    return status;
  };
  if (const PipelineStatus status = readTour(o.tour, t); status != PipelineStatus::Ok) return failed(status);
  if (!o.maps.empty() && !checkOutputTarget(o.maps, t.inputs, t.diag)) return failed(PipelineStatus::BadInput);
  if (const PipelineStatus status = planWalk(t); status != PipelineStatus::Ok) return failed(status);
  Bench b(t);
  b.op = t.op;
  if (!o.f4.empty()) b.op.f4 = o.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  j = nlohmann::json::object();
  j["scenario"] = scenarioJson(o, b);
  j["paper"] = {{"best_first_with_dm_s", 0.16}, {"best_first_without_dm_s", 1.43}, {"machine", "Celeron 400 MHz, Java"}};
  j["distance_map"] = buildIndices(o.runs, b);
  j["results"] = nlohmann::json::array();
  // The maps: a staged output folder like plan's, checked above before any work.
  std::unique_ptr<OutputFolder> maps;
  if (!o.maps.empty()) {
    maps = std::make_unique<OutputFolder>();
    if (!maps->begin(o.maps, {t.tour_path, t.tour->model}, t.diag)) return failed(PipelineStatus::BadInput);
  }
  b.sp = smoothingParamsOf(*t.tour);  // as `tourgen plan` smooths
  b.max_beta_rad = maxViewAngle(*t.tour, 0, 0), b.framing_rad = radians(t.tour->camera.framing_deg);
  for (int set = 0; set < 2; ++set) {
    nlohmann::json result;
    if (!runWeightSet(o, b, set, maps.get(), result, t.diag)) return failed(PipelineStatus::BadInput);
    j["results"].push_back(result);
  }
  if (maps && !maps->commit(t.diag)) return failed(PipelineStatus::BadInput);
  diag = t.diag;
  return PipelineStatus::Ok;
}

}  // namespace tourgen
