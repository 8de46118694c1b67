// tourgen bench paper: the paper's experiment (§5.2) on tours/paper-scenario.yaml, with
// the two weight sets of its Figure 3, timed here beside the paper's own figures.
// tourgen bench online: its on-line experiment (§4.1, Figure 5; §5.2, Figures 6 and 7) on the
// same scenario: the planned camera executed under two scripted drags by OnlineExecutor,
// in the paper's mode (ExecuteSafePath) and the viability mode, beside the paper's figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "bench_horizon.h"
#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/timing.h"
#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/guide/guide.h"
#include "tourgen/layout/audit.h"
#include "tourgen/layout/layout.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/executor.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/smoothing.h"
#include "tourgen/pipeline/online_run.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/tour/tour.h"

namespace tourgen::cli {
namespace {

struct BenchOptions {
  std::string what;
  std::string tour = "tours/paper-scenario.yaml";
  bool json = false;
  int runs = 0;      ///< 0: the benchmark's default (paper: runs per median, 9; online: repeats, 3)
  std::string maps;  ///< folder for the figures' pictures (paper: Figure 3; online: Figures 6 and 7)
  std::uint32_t seed = 2002;  ///< online: the Figure 7 drag's random walk
  int walks = 50;             ///< horizon: perturbed walks per scenario
  std::string f4;  ///< equation (1)'s f4: "paper" (guide's frame) or "world" (F4Mode); empty: the tour's camera.f4
  bool smoothing = true;  ///< paper: smooth the planned paths too (figures, maps); --no-smoothing: raw maps only
};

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

int runBenchPaper(const BenchOptions& o) {
  // The same path as `tourgen plan` up to the guide's walk (tourgen/pipeline/pipeline.h).
  PlannedTour t;
  if (const int status = exitStatusOf(readTour(o.tour, t), t.diag)) return status;
  if (!o.maps.empty() && checkOutput(t, o.maps)) return kExitBadInput;
  if (const int status = exitStatusOf(planWalk(t), t.diag)) return status;
  const std::optional<Tour>& tour = t.tour;
  const std::optional<Layout>& layout = t.layout;
  const std::vector<TargetState>& target = t.target;
  ObserverParams op = t.op;
  if (!o.f4.empty()) op.f4 = o.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  const CameraSpec& cs = tour->camera;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), op);

  struct WeightSet {
    const char* name;
    double w[4];
  } sets[] = {{"prefer distance (Figure 3a): w = 1, 10, 1, 1", {1, 10, 1, 1}},
              {"prefer angle (Figure 3b): w = 1, 1, 10, 1", {1, 1, 10, 1}}};
  nlohmann::json j;
  j["scenario"] = {{"tour", o.tour},
                   {"workspace_cells", {layout->walk_grid.width, layout->walk_grid.height}},
                   {"time_steps", ct.steps},
                   {"ct_cells", {ct.steps, ct.n_l, ct.n_alpha}},
                   {"l_min_l0_l_max_units", {op.l_min_m / tour->cell_m, 2.0 / tour->cell_m, op.l_max_m / tour->cell_m}},
                   {"alpha_deg", {-cs.angle_range_deg, cs.angle_range_deg, cs.angle_step_deg}},
                   {"runs_per_median", o.runs},
                   {"f4", op.f4 == F4Mode::World ? "world" : "paper"}};
  j["paper"] = {{"best_first_with_dm_s", 0.16}, {"best_first_without_dm_s", 1.43}, {"machine", "Celeron 400 MHz, Java"}};
  std::unique_ptr<DistanceMap> dm;
  const double dm_s = medianSeconds(o.runs, [&] {
    dm = std::make_unique<DistanceMap>(layout->sight_grid, static_cast<int>(std::lround(360.0 / cs.angle_step_deg)), op.l_max_m);
  });
  const double dm_paper_s = medianSeconds(std::max(1, o.runs / 3), [&] {
    DistanceMap cobst(layout->sight_grid, dm->bins(), op.l_max_m, DistanceMap::Build::CObstacles);
  });
  // The per-layout index of the camera's disk (distance transform), built once like the
  // distance map; the searches below are timed without it, as the paper times its search.
  std::unique_ptr<SightIndex> with_dm, without_dm;
  const double index_s = medianSeconds(o.runs, [&] {
    with_dm = std::make_unique<SightIndex>(layout->sight_grid, op.camera_radius_m, dm.get());
  });
  without_dm = std::make_unique<SightIndex>(layout->sight_grid, op.camera_radius_m);
  j["distance_map"] = {{"median_build_s", dm_s}, {"c_obstacles_median_build_s", dm_paper_s}, {"bins", dm->bins()},
                       {"bytes", dm->bytes()}, {"sight_index_median_build_s", index_s}};
  j["results"] = nlohmann::json::array();
  // --maps DIR: a staged output folder like plan's, checked above before any work.
  std::unique_ptr<OutputFolder> maps_folder;
  if (!o.maps.empty()) {
    maps_folder = std::make_unique<OutputFolder>();
    if (!maps_folder->begin(o.maps, {t.tour_path, tour->model}, t.diag)) {
      printError(t.diag, "");
      return kExitBadInput;
    }
  }
  const SmoothingParams sp = smoothingParamsOf(*tour);  // as `tourgen plan` smooths
  const ObstacleAudit exact(layout->sight_grid);
  const double max_beta = maxViewAngle(*tour, 0, 0), framing = radians(cs.framing_deg);
  for (const WeightSet& ws : sets) {  // (a pointer into sets: Figure 3a, then 3b)
    ViewPreference pref;
    pref.l0_m = 2.0, pref.alpha0_rad = 0;
    std::copy(ws.w, ws.w + 4, pref.w);
    const std::vector<ViewPreference> prefs{pref};
    CameraPlan bf, bf_nodm, opt, re;
    const double bf_s = medianSeconds(o.runs, [&] { bf = planBestFirst(*with_dm, target, op, prefs); });
    const double bf_nodm_s = medianSeconds(o.runs, [&] { bf_nodm = planBestFirst(*without_dm, target, op, prefs); });
    const double opt_s = medianSeconds(o.runs, [&] { opt = planOptimal(*with_dm, target, op, prefs); });
    const double re_s = medianSeconds(o.runs, [&] { re = planReactive(layout->sight_grid, target, op, prefs); });
    auditCameraPlan(layout->sight_grid, target, op, bf);
    auditCameraPlan(layout->sight_grid, target, op, opt);
    // Smoothing (smoothing.h) of both, timed like the planners, then audited the same way;
    // the view angles as `tourgen plan` gives them, for the yaw figures.
    CameraPlan bf_smooth = bf, opt_smooth = opt;
    SmoothingReport bf_rep, opt_rep;
    const double bf_smooth_s = medianSeconds(o.runs, [&] {
      bf_smooth = bf;
      bf_rep = smoothCameraPath(bf_smooth, *with_dm, target, op, prefs, sp, &exact);
    });
    const double opt_smooth_s = medianSeconds(o.runs, [&] {
      opt_smooth = opt;
      opt_rep = smoothCameraPath(opt_smooth, *with_dm, target, op, prefs, sp, &exact);
    });
    auditCameraPlan(exact, target, op, bf_smooth);
    auditCameraPlan(exact, target, op, opt_smooth);
    for (CameraPlan* c : {&bf, &opt}) viewAngles(*c, target, op, max_beta, framing, false);
    for (CameraPlan* c : {&bf_smooth, &opt_smooth}) viewAngles(*c, target, op, max_beta, framing, true);
    if (maps_folder) {
      // Figure 3 as maps: the target's walk, best-first's and optimal's camera paths, and
      // best-first's lines of sight every 2 s.
      const int n = static_cast<int>(&ws - sets);
      for (const CameraPlan* raw : {&bf, &opt}) {
        const CameraPlan* c = !o.smoothing ? raw : raw == &bf ? &bf_smooth : &opt_smooth;
        MapPicture pic;
        pic.title = std::string(raw == &bf ? "best-first" : "optimal") + (o.smoothing ? ", smoothed" : "") + ", " + ws.name +
                    " (red: target, green: observer)";
        pic.max_size_px = 900;
        for (const TargetState& s : target) pic.guide_path.push_back({s.u_m, s.v_m});
        for (const CameraStep& s : c->steps) pic.camera_path.push_back({s.u_m, s.v_m});
        for (std::size_t k = 0; k < c->steps.size(); k += 20)
          pic.sight_lines.push_back({{c->steps[k].u_m, c->steps[k].v_m}, {target[k].u_m, target[k].v_m}});
        const std::string stem = maps_folder->file(std::string("figure3") + (n == 0 ? "a" : "b") + (raw == &bf ? "_best_first" : "_optimal"));
        std::string why;
        if (!writeMapPictures(*layout, pic, stem + ".svg", stem + ".png", why)) {
          std::fprintf(stderr, "%s: error: %s\n", o.maps.c_str(), why.c_str());
          return kExitBadInput;
        }
      }
    }
    // Figure 3's point in numbers: the mean distance of l from l0 and of alpha from alpha0.
    auto deviation = [&](const CameraPlan& c) {
      double dl = 0, da = 0;
      for (const CameraStep& s : c.steps) dl += std::fabs(s.l_m - pref.l0_m), da += std::fabs(s.alpha_rad - pref.alpha0_rad);
      const double n = std::max<std::size_t>(1, c.steps.size());
      return nlohmann::json{{"mean_abs_l_minus_l0_m", dl / n}, {"mean_abs_alpha_minus_alpha0_deg", degrees(da / n)}};
    };
    auto motionJson = [&](const CameraPlan& c) {
      const CameraMotion m = cameraMotion(c.steps, target, op.dt_s);
      return nlohmann::json{{"accel_rms_mps2", m.accel_rms_mps2}, {"accel_max_mps2", m.accel_max_mps2},
                            {"jerk_max_mps3", m.jerk_max_mps3},   {"reversals", m.reversals},
                            {"yaw_rate_max_degps", m.yaw_rate_max_dps}, {"yaw_accel_max_degps2", m.yaw_accel_max_dps2}};
    };
    auto smoothJson = [&](const CameraPlan& raw, const CameraPlan& c, const SmoothingReport& r, double median_s) {
      return nlohmann::json{{"smoothed", r.smoothed},         {"median_s", median_s},
                            {"rounds", r.rounds},             {"pinned_steps", r.pinned_steps},
                            {"pulled_steps", r.pulled_steps}, {"cost", c.cost.total},
                            {"raw_cost", raw.cost.total},     {"deviation", deviation(c)},
                            {"occluded_steps", c.occluded_steps}, {"vmax_violations", c.vmax_violations},
                            {"motion", motionJson(c)},        {"raw_motion", motionJson(raw)}};
    };
    j["results"].push_back({{"weights", ws.name},
                            {"smoothing", {{"best_first", smoothJson(bf, bf_smooth, bf_rep, bf_smooth_s)},
                                           {"optimal", smoothJson(opt, opt_smooth, opt_rep, opt_smooth_s)}}},
                            {"best_first_without_dm", {{"median_s", bf_nodm_s}, {"exact_segment_tests", bf_nodm.exact_los_tests}}},
                            {"best_first", {{"found", bf.found}, {"status", toString(bf.status)}, {"median_s", bf_s}, {"cells_visited", bf.cells_visited},
                                            {"exact_segment_tests", bf.exact_los_tests},
                                            {"legality_checks", bf.legality_checks}, {"cost", bf.cost.total}, {"deviation", deviation(bf)},
                                            {"occluded_steps", bf.occluded_steps}, {"vmax_violations", bf.vmax_violations}}},
                            {"optimal", {{"found", opt.found}, {"status", toString(opt.status)}, {"median_s", opt_s}, {"legal_cells_reached", opt.cells_visited},
                                         {"exact_rays", opt.exact_los_tests}, {"legality_checks", opt.legality_checks},
                                         {"deviation", deviation(opt)},
                                         {"cost", opt.cost.total}, {"occluded_steps", opt.occluded_steps},
                                         {"vmax_violations", opt.vmax_violations}}},
                            {"reactive", {{"median_s", re_s}, {"cost", re.cost.total}, {"occluded_steps", re.occluded_steps},
                                          {"deviation", deviation(re)},
                                          {"pops", re.vmax_violations}}}});
  }
  if (maps_folder && !maps_folder->commit(t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (o.json) {
    std::cout << jsonText(j, 2) << "\n";
    return kExitOk;
  }
  std::printf("The paper's experiment (§5.2) on %s\n", o.tour.c_str());
  std::printf("  workspace %d x %d cells, %d time steps, CT'' %d x %d x %d, alpha +-%.0f deg in %.0f deg steps\n",
              layout->walk_grid.width, layout->walk_grid.height, ct.steps, ct.steps, ct.n_l, ct.n_alpha,
              cs.angle_range_deg, cs.angle_step_deg);
  std::printf("  f4 (equation (1)): %s\n", op.f4 == F4Mode::World ? "world displacement, the guide's motion included, / (v_max dt)"
                                                            : "the paper's, in the guide's frame at the parent's time, / its largest move");
  std::printf("  paper (Celeron 400 MHz, Java): best-first 0.16 s with its distance map, 1.43 s without\n");
  std::printf("  distance map: %d bins, %zu KB; built in %.2f ms by the rotated sweep (used below), %.2f ms the paper's way (C-obstacles)\n",
              dm->bins(), dm->bytes() / 1024, 1e3 * dm_s, 1e3 * dm_paper_s);
  std::printf("  camera-disk index (distance transform): built in %.2f ms, once per layout like the distance map\n", 1e3 * index_s);
  for (const auto& r : j["results"]) {
    std::printf("  %s\n", r["weights"].get<std::string>().c_str());
    std::printf("    best-first without DM %8.2f ms (%zu exact segment tests); with DM (exact rays cast where it cannot tell):\n",
                1e3 * r["best_first_without_dm"]["median_s"].get<double>(),
                r["best_first_without_dm"]["exact_segment_tests"].get<std::size_t>());
    std::printf("    best-first  %8.2f ms  %7zu cells visited  %6zu rays  cost %7.1f  occluded %d  v_max violations %d\n",
                1e3 * r["best_first"]["median_s"].get<double>(), r["best_first"]["cells_visited"].get<std::size_t>(),
                r["best_first"]["exact_segment_tests"].get<std::size_t>(),
                r["best_first"]["cost"].get<double>(), r["best_first"]["occluded_steps"].get<int>(),
                r["best_first"]["vmax_violations"].get<int>());
    std::printf("    optimal     %8.2f ms  %7zu cells reached  %6zu rays  cost %7.1f  occluded %d  v_max violations %d\n",
                1e3 * r["optimal"]["median_s"].get<double>(), r["optimal"]["legal_cells_reached"].get<std::size_t>(),
                r["optimal"]["exact_rays"].get<std::size_t>(),
                r["optimal"]["cost"].get<double>(), r["optimal"]["occluded_steps"].get<int>(),
                r["optimal"]["vmax_violations"].get<int>());
    std::printf("    reactive    %8.2f ms  cost %7.1f  occluded steps %d  pops (v_max violations) %d\n",
                1e3 * r["reactive"]["median_s"].get<double>(), r["reactive"]["cost"].get<double>(),
                r["reactive"]["occluded_steps"].get<int>(), r["reactive"]["pops"].get<int>());
    for (const char* who : {"best_first", "optimal"}) {
      const auto& sm = r["smoothing"][who];
      const auto &mo = sm["motion"], &rm = sm["raw_motion"];
      const double plan_s = r[who]["median_s"].get<double>();
      std::printf("    smoothed %-10s %5.2f ms (%3.0f %% of its plan), %d pinned; accel %.2f RMS / %.2f max m/s^2 (raw %.2f / %.2f),"
                  " %d reversals (raw %d), yaw accel %.0f deg/s^2 max (raw %.0f); cost %.1f (raw %.1f)  occluded %d  v_max violations %d\n",
                  std::string(who) == "best_first" ? "best-first" : "optimal", 1e3 * sm["median_s"].get<double>(),
                  plan_s > 0 ? 100 * sm["median_s"].get<double>() / plan_s : 0.0, sm["pinned_steps"].get<int>(),
                  mo["accel_rms_mps2"].get<double>(), mo["accel_max_mps2"].get<double>(), rm["accel_rms_mps2"].get<double>(),
                  rm["accel_max_mps2"].get<double>(), mo["reversals"].get<int>(), rm["reversals"].get<int>(),
                  mo["yaw_accel_max_degps2"].get<double>(), rm["yaw_accel_max_degps2"].get<double>(), sm["cost"].get<double>(),
                  sm["raw_cost"].get<double>(), sm["occluded_steps"].get<int>(), sm["vmax_violations"].get<int>());
    }
    std::printf("    mean |l - l0| / |alpha - alpha0|: best-first %.2f m / %.1f deg, optimal %.2f m / %.1f deg\n",
                r["best_first"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["best_first"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>(),
                r["optimal"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["optimal"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>());
    std::printf("      smoothed: best-first %.2f m / %.1f deg, optimal %.2f m / %.1f deg\n",
                r["smoothing"]["best_first"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["smoothing"]["best_first"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>(),
                r["smoothing"]["optimal"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["smoothing"]["optimal"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>());
  }
  std::printf("  (median of %d runs each; `tourgen bench paper --json` for all figures)\n", o.runs);
  return kExitOk;
}


// ---- tourgen bench online -------------------------------------------------------------

/// A scripted user drag: one command per execution step t_c = 0 … steps − 2, in CT'' index
/// steps (di in l, dj in α; each -1, 0 or +1), turned into OnlineCommand by the grid's steps.
struct Drag {
  std::string name;  ///< "figure6", "figure7" (also the pictures' stems)
  std::string description;
  nlohmann::json script;  ///< its parameters, for --json
  std::vector<std::pair<int, int>> di_dj;
  int nonzero() const {
    return static_cast<int>(std::count_if(di_dj.begin(), di_dj.end(), [](const auto& d) { return d.first || d.second; }));
  }
};

/// The Figure 6 drag (§5.2: "consecutively increasing α, decreasing α, increasing l, and then
/// decreasing l"): the execution steps cut in four quarters of floor(steps / 4) (the rest
/// after the last quarter is zero commands); in quarter p, a push of one CT'' index step per
/// execution step — +α, −α, +l, −l for p = 0 … 3 — for its first min(30, quarter) steps,
/// then zero commands (the camera follows its safe path) for the rest of the quarter.
Drag figure6Drag(int exec_steps) {
  Drag d;
  d.name = "figure6";
  const int quarter = exec_steps / 4, active = std::min(30, quarter);
  const int dir[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
  const char* what[4] = {"+alpha", "-alpha", "+l", "-l"};
  d.script = {{"kind", "four phases"}, {"quarter_steps", quarter}, {"pushes_per_phase", active}, {"phases", nlohmann::json::array()}};
  d.di_dj.assign(exec_steps, {0, 0});
  for (int p = 0; p < 4; ++p) {
    for (int k = p * quarter; k < p * quarter + active; ++k) d.di_dj[k] = {dir[p][0], dir[p][1]};
    d.script["phases"].push_back({{"push", what[p]}, {"from_step", p * quarter}, {"to_step", p * quarter + active},
                                  {"dl_steps", dir[p][0]}, {"dalpha_steps", dir[p][1]}});
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, "+alpha, -alpha, +l, -l: %d pushes of one CT'' step at the start of each quarter of %d steps, zero commands between",
                active, quarter);
  d.description = buf;
  return d;
}

/// The Figure 7 drag: a user's mouse drag held for the whole tour, a random walk of its
/// direction. The direction is one of the eight non-zero (di, dj) in {-1, 0, 1}²; each step
/// after the first it is kept with probability 85/100, else drawn anew (uniformly among the
/// eight, the same one included). Every command is a modification, as the paper's 346.
/// std::mt19937's output is fixed by the standard; it is used directly (rng() % n), not
/// through a distribution (whose output the standard leaves to the library), so the
/// script is the same everywhere.
Drag figure7Drag(int exec_steps, std::uint32_t seed) {
  Drag d;
  d.name = "figure7";
  const int dirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  std::mt19937 rng(seed);
  unsigned dir = rng() % 8;
  for (int k = 0; k < exec_steps; ++k) {
    if (k > 0 && rng() % 100 >= 85) dir = rng() % 8;
    d.di_dj.push_back({dirs[dir][0], dirs[dir][1]});
  }
  d.script = {{"kind", "random walk of the drag direction"}, {"seed", seed}, {"rng", "std::mt19937, rng() % n"},
              {"directions", "the 8 non-zero (dl, dalpha) in {-1, 0, +1} CT'' steps"}, {"keep_probability", 0.85}};
  char buf[200];
  std::snprintf(buf, sizeof buf, "a noisy drag: each step one CT'' step in a direction kept with p = 0.85, else redrawn (seed %u)", seed);
  d.description = buf;
  return d;
}

/// One mode's execution of a drag, repeated `runs` times on fresh executors.
struct Execution {
  OnlineCounts counts;           ///< of the first run (every run decides the same: checked)
  std::vector<CameraStep> path;  ///< the executed path (first run)
  std::vector<double> micros;    ///< every step's OnlineStepResult::micros, over all runs
  std::size_t visited_sum = 0, max_visited = 0, legality_sum = 0;
  int searches = 0;  ///< steps on which FindPath ran (t_s >= 0), first run
  double slowest_us = 0;
  std::size_t slowest_visited = 0;  ///< cells visited by the slowest step
  std::vector<double> precompute_s;
  int threads = 0;
  int occluded_steps = -1, vmax_violations = -1;  ///< auditCameraPlan of the executed path
};

/// The nearest-rank q-quantile of x, q in (0, 1] (0 for no samples).
double percentileOf(std::vector<double> x, double q) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(x.size())));
  return x[std::clamp<std::size_t>(rank, 1, x.size()) - 1];
}

bool sameDecisions(const OnlineCounts& a, const OnlineCounts& b) {
  return a.executed == b.executed && a.accepted == b.accepted && a.zero == b.zero && a.collision == b.collision &&
         a.no_return == b.no_return && a.speed == b.speed && a.out_of_range == b.out_of_range;
}

bool samePath(const std::vector<CameraStep>& a, const std::vector<CameraStep>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].i != b[k].i || a[k].j != b[k].j) return false;
  return true;
}

/// Executes `drag` `runs` times in `mode` on fresh executors, after one warm-up run (not
/// counted) when `warm_up`. False with `why` when an executor is not ready or two runs
/// decide differently (a bug of ours).
bool execute(const PlannedTour& t, const std::vector<ViewPreference>& prefs, OnlineMode mode, bool compare,
             const Drag& drag, int runs, bool warm_up, Execution& e, std::string& why) {
  for (int r = warm_up ? -1 : 0; r < runs; ++r) {
    OnlineExecutor ex(t.camera_as_executed, *t.sight, t.target, t.op, prefs, mode, compare);
    if (!ex.ready()) {
      why = std::string("the ") + toString(mode) + " executor refused the plan: " + ex.message();
      return false;
    }
    Execution run;
    for (const auto& [di, dj] : drag.di_dj) {
      const OnlineStepResult s = ex.step({di * t.op.l_step_m, dj * t.op.alpha_step_rad});
      run.micros.push_back(s.micros);
      run.visited_sum += s.visited, run.legality_sum += s.legality_checks;
      run.max_visited = std::max(run.max_visited, s.visited);
      if (s.t_s >= 0) ++run.searches;
      if (s.micros > run.slowest_us) run.slowest_us = s.micros, run.slowest_visited = s.visited;
    }
    if (r < 0) continue;  // the warm-up
    if (r == 0) {
      e = run;
      e.counts = ex.counts(), e.path = ex.executedPath(), e.threads = ex.passThreads();
      e.micros.clear();
    } else if (!sameDecisions(e.counts, ex.counts()) || !samePath(e.path, ex.executedPath())) {
      why = std::string("internal error: two runs of the ") + toString(mode) + " executor on the " + drag.name +
            " drag decided differently";
      return false;
    }
    e.micros.insert(e.micros.end(), run.micros.begin(), run.micros.end());
    if (run.slowest_us > e.slowest_us) e.slowest_us = run.slowest_us, e.slowest_visited = run.slowest_visited;
    e.precompute_s.push_back(ex.precomputeSeconds());
  }
  CameraPlan audit;
  audit.status = CameraStatus::Found, audit.found = true, audit.steps = e.path;
  auditCameraPlan(t.layout->sight_grid, t.target, t.op, audit);
  e.occluded_steps = audit.occluded_steps, e.vmax_violations = audit.vmax_violations;
  return true;
}

nlohmann::json executionJson(const Execution& e, const Drag& drag, const CameraPlan& plan) {
  const OnlineCounts& n = e.counts;
  const int steps = std::max(1, n.executed);
  int off_plan = 0;
  double max_dl = 0, max_dalpha = 0;
  for (std::size_t k = 0; k < e.path.size() && k < plan.steps.size(); ++k) {
    off_plan += e.path[k].i != plan.steps[k].i || e.path[k].j != plan.steps[k].j;
    max_dl = std::max(max_dl, std::fabs(e.path[k].l_m - plan.steps[k].l_m));
    max_dalpha = std::max(max_dalpha, std::fabs(e.path[k].alpha_rad - plan.steps[k].alpha_rad));
  }
  double mean_us = 0;
  for (double us : e.micros) mean_us += us;
  mean_us /= std::max<std::size_t>(1, e.micros.size());
  nlohmann::json j = {
      {"commands", drag.nonzero()},
      {"accepted", n.accepted - n.zero},
      {"zero_commands", n.zero},
      {"settled_without_search", n.settled},
      {"refused", {{"collision", n.collision}, {"no_return", n.no_return}, {"speed", n.speed}, {"out_of_range", n.out_of_range}}},
      {"visited",
       {{"mean_per_step", static_cast<double>(e.visited_sum) / steps},
        {"searches", e.searches},
        {"mean_per_search", e.searches ? static_cast<double>(e.visited_sum) / e.searches : 0.0},
        {"max", e.max_visited}}},
      {"legality_checks_per_step", static_cast<double>(e.legality_sum) / steps},
      {"micros_per_step",
       {{"mean", mean_us}, {"p99", percentileOf(e.micros, 0.99)}, {"max", e.slowest_us}, {"samples", e.micros.size()},
        {"visited_by_slowest_step", e.slowest_visited}}},
      {"precompute_s", {{"median", percentileOf(e.precompute_s, 0.5)}, {"threads", e.threads}}},
      {"executed_off_plan_steps", off_plan},
      {"max_abs_l_minus_planned_m", max_dl},
      {"max_abs_alpha_minus_planned_deg", degrees(max_dalpha)},
      {"audit", {{"occluded_steps", e.occluded_steps}, {"vmax_violations", e.vmax_violations}}}};
  return j;
}

void printExecution(const char* label, const nlohmann::json& m) {
  const auto& r = m["refused"];
  const auto& v = m["visited"];
  const auto& us = m["micros_per_step"];
  std::printf("    %-22s accepted %3d of %3d commands (refused: %d collision, %d no return, %d speed, %d out of range); %d steps off the plan\n",
              label, m["accepted"].get<int>(), m["commands"].get<int>(), r["collision"].get<int>(), r["no_return"].get<int>(),
              r["speed"].get<int>(), r["out_of_range"].get<int>(), m["executed_off_plan_steps"].get<int>());
  if (v["searches"].get<int>() > 0)
    std::printf("    %-22s configurations visited %.1f per step, %.1f per search (%d searches), %zu at most; per step %.1f us mean, "
                "%.1f us p99, %.1f us max (that step visited %zu)\n",
                "", v["mean_per_step"].get<double>(), v["mean_per_search"].get<double>(), v["searches"].get<int>(),
                v["max"].get<std::size_t>(), us["mean"].get<double>(), us["p99"].get<double>(), us["max"].get<double>(),
                us["visited_by_slowest_step"].get<std::size_t>());
  else
    std::printf("    %-22s no search (one table entry per command); per step %.1f us mean, %.1f us p99, %.1f us max\n", "",
                us["mean"].get<double>(), us["p99"].get<double>(), us["max"].get<double>());
  std::printf("    %-22s precomputation %.2f ms; audit of the executed path: %d occluded steps, %d v_max violations\n", "",
              1e3 * m["precompute_s"]["median"].get<double>(), m["audit"]["occluded_steps"].get<int>(),
              m["audit"]["vmax_violations"].get<int>());
}

MapPicture onlinePicture(const PlannedTour& t, const std::string& title, const std::vector<CameraStep>& executed) {
  MapPicture pic;
  pic.title = title;
  pic.max_size_px = 900;
  for (const TargetState& s : t.target) pic.guide_path.push_back({s.u_m, s.v_m});
  for (const CameraStep& s : t.camera_as_executed.steps) pic.planned_camera_path.push_back({s.u_m, s.v_m});
  for (const CameraStep& s : executed) pic.camera_path.push_back({s.u_m, s.v_m});
  for (std::size_t k = 0; k < executed.size() && k < t.target.size(); k += 20)
    pic.sight_lines.push_back({{executed[k].u_m, executed[k].v_m}, {t.target[k].u_m, t.target[k].v_m}});
  return pic;
}

/// The viability table's precomputation against the optimal planner on the same CT'' (the
/// issue's goal: no slower): `runs` of each on a team of `threads` (0 = automatic),
/// interleaved so both see the same machine load, after one warm-up each; the medians.
struct PassVersusOptimal {
  double viability_s = 0, optimal_s = 0;
  int runs = 0, threads = 0;  ///< threads: the pass's team as used
};
PassVersusOptimal passVersusOptimal(const PlannedTour& t, const std::vector<ViewPreference>& prefs, int runs, int threads) {
  PassVersusOptimal r;
  r.runs = runs;
  std::vector<double> pass, opt;
  CameraRequest req;
  req.kind = PlannerKind::Optimal, req.sight = t.sight.get(), req.target = &t.target, req.params = t.op;
  req.prefs = prefs, req.threads = threads;
  for (int n = -1; n < runs; ++n) {
    const OnlineExecutor ex(t.camera_as_executed, *t.sight, t.target, t.op, prefs, OnlineMode::Viability, false, threads);
    const CameraPlan plan = planCamera(req);
    if (n < 0 || !ex.ready() || !plan.found) continue;
    pass.push_back(ex.precomputeSeconds()), opt.push_back(plan.plan_s);
    r.threads = ex.passThreads();
  }
  r.viability_s = percentileOf(pass, 0.5), r.optimal_s = percentileOf(opt, 0.5);
  return r;
}

nlohmann::json passJson(const PassVersusOptimal& r) {
  return {{"runs", r.runs},
          {"threads", r.threads},
          {"viability_pass_median_s", r.viability_s},
          {"optimal_planner_median_s", r.optimal_s},
          {"ratio", r.optimal_s > 0 ? r.viability_s / r.optimal_s : 0.0}};
}

int runBenchOnline(const BenchOptions& o) {
  // The same path as `tourgen plan`: readTour, planWalk, planCameraOf with default options.
  PlannedTour t;
  if (const int status = exitStatusOf(readTour(o.tour, t), t.diag)) return status;
  if (!o.maps.empty() && checkOutput(t, o.maps)) return kExitBadInput;
  if (const int status = exitStatusOf(planWalk(t), t.diag)) return status;
  if (!o.f4.empty()) t.op.f4 = o.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  if (t.tour->planner == "reactive") {
    std::fprintf(stderr, "%s: error: bench online executes a best-first or optimal plan; the tour asks for the reactive planner\n",
                 o.tour.c_str());
    return kExitBadInput;
  }
  if (wantsOnline(*t.tour, PipelineOptions{})) {  // the plan must stay the plan: the drags are the bench's
    std::fprintf(stderr, "%s:%d: error: bench online runs its own drags on the plan; remove the tour's online section\n",
                 o.tour.c_str(), t.tour->online_line);
    return kExitBadInput;
  }
  // The executor runs on CT'' cells: the plan as the planner gives it, before smoothing (as
  // in `tourgen plan --commands`, where the executed path is smoothed afterwards).
  PipelineOptions raw;
  raw.smoothing = false;
  if (const int status = exitStatusOf(planCameraOf(raw, t), t.diag)) return status;
  const std::vector<ViewPreference> prefs = preferencesOf(*t.tour);
  const ObserverParams& op = t.op;
  const CTSpace ct = makeCTSpace(static_cast<int>(t.target.size()), op);
  const int exec_steps = ct.steps - 1;
  const Drag drags[2] = {figure6Drag(exec_steps), figure7Drag(exec_steps, o.seed)};

  std::unique_ptr<OutputFolder> maps_folder;  // checked above before any work
  if (!o.maps.empty()) {
    maps_folder = std::make_unique<OutputFolder>();
    if (!maps_folder->begin(o.maps, {t.tour_path, t.tour->model}, t.diag)) {
      printError(t.diag, "");
      return kExitBadInput;
    }
  }
  nlohmann::json j;
  nlohmann::json pj = nlohmann::json::array();
  for (const ViewPreference& p : prefs)
    pj.push_back({{"from_s", p.from_s}, {"to_s", std::min(p.to_s, 1e9)}, {"l0_m", p.l0_m}, {"alpha0_deg", degrees(p.alpha0_rad)},
                  {"w", {p.w[0], p.w[1], p.w[2], p.w[3]}}});
  j["scenario"] = {{"tour", o.tour},
                   {"workspace_cells", {t.layout->walk_grid.width, t.layout->walk_grid.height}},
                   {"time_steps", ct.steps},
                   {"execution_steps", exec_steps},
                   {"ct_cells", {ct.steps, ct.n_l, ct.n_alpha}},
                   {"l_step_m", op.l_step_m},
                   {"alpha_step_deg", degrees(op.alpha_step_rad)},
                   {"v_max_mps", op.v_max_mps},
                   {"dt_s", op.dt_s},
                   {"f4", op.f4 == F4Mode::World ? "world" : "paper"}};
  j["plan"] = {{"planner", t.planner},
               {"preferences", "the tour's own"},
               {"windows", pj},
               {"cells_visited", t.camera_as_executed.cells_visited},
               {"plan_s", t.camera_as_executed.plan_s},
               {"cost", t.camera_as_executed.cost.total},
               {"occluded_steps", t.camera_as_executed.occluded_steps},
               {"vmax_violations", t.camera_as_executed.vmax_violations}};
  j["parameters"] = {{"seed", o.seed}, {"runs", o.runs}, {"warm_up_runs", 1}, {"threads", "automatic (the viability pass)"}};
  j["paper"] = {{"machine", "Celeron 400 MHz, Java"},
                {"figure6", "no figures given: \"the user modified the planned path during run-time execution by consecutively "
                            "increasing alpha, decreasing alpha, increasing l, and then decreasing l\""},
                {"figure7",
                 {{"execution_steps", 346},
                  {"feasible_modifications", 75},
                  {"mean_configurations_visited_per_search", 23},
                  {"max_step_time", "around 60ms"},
                  {"configurations_visited_by_the_slowest_step", "about 230"},
                  {"quote",
                   "out of the 346 execution steps, only 75 modifications are feasible. The remaining illegal ones include "
                   "the situations where the desired observer configuration results in collision or the on-line search fails. "
                   "The average number of configurations visited in each on-line search is only 23, and the maximal planning "
                   "time in an execution step is around 60ms (about 230 configurations were visited)"}}}};
  j["drags"] = nlohmann::json::array();
  std::string why;
  for (const Drag& drag : drags) {
    Execution paper, viability, compared;
    // The viability mode with Figure 5 compared on every command is not timed (each step
    // then also runs the paper's search): once, for its counts and to check it decides alike.
    if (!execute(t, prefs, OnlineMode::Paper, false, drag, o.runs, true, paper, why) ||
        !execute(t, prefs, OnlineMode::Viability, false, drag, o.runs, true, viability, why) ||
        !execute(t, prefs, OnlineMode::Viability, true, drag, 1, false, compared, why)) {
      std::fprintf(stderr, "%s: %s\n", o.tour.c_str(), why.c_str());
      return kExitInternal;
    }
    if (!sameDecisions(viability.counts, compared.counts) || !samePath(viability.path, compared.path)) {
      std::fprintf(stderr, "%s: internal error: the viability executor decided differently with compare_with_paper\n",
                   o.tour.c_str());
      return kExitInternal;
    }
    nlohmann::json v = executionJson(viability, drag, t.camera_as_executed);
    v["paper_compared"] = compared.counts.paper_compared;
    v["paper_refused_safe"] = compared.counts.paper_refused_safe;
    v["paper_accepted_unsafe"] = compared.counts.paper_accepted_unsafe;
    nlohmann::json commands = nlohmann::json::array();
    for (const auto& [di, dj] : drag.di_dj) commands.push_back({di, dj});
    j["drags"].push_back({{"name", drag.name},
                          {"description", drag.description},
                          {"script", drag.script},
                          {"commands_dl_dalpha_steps", commands},
                          {"steps", exec_steps},
                          {"modes", {{"paper", executionJson(paper, drag, t.camera_as_executed)}, {"viability", v}}}});
    if (maps_folder) {
      const std::string fig = drag.name == "figure6" ? "Figure 6" : "Figure 7";
      for (const Execution* e : {&paper, &viability}) {
        const bool is_paper = e == &paper;
        const MapPicture pic = onlinePicture(
            t, fig + ", " + (is_paper ? "the paper's ExecuteSafePath" : "viability") +
                   " (red: target, dashed blue: planned camera, green: executed camera)", e->path);
        const std::string stem = maps_folder->file(drag.name + (is_paper ? "_safe_path" : "_viability"));
        if (!writeMapPictures(*t.layout, pic, stem + ".svg", stem + ".png", why)) {
          std::fprintf(stderr, "%s: error: %s\n", o.maps.c_str(), why.c_str());
          return kExitBadInput;
        }
      }
    }
  }
  const PassVersusOptimal pvo[2] = {passVersusOptimal(t, prefs, std::max(9, 3 * o.runs), 0),
                                     passVersusOptimal(t, prefs, std::max(9, 3 * o.runs), 1)};
  j["viability_precompute_vs_optimal"] = {{"automatic_threads", passJson(pvo[0])}, {"one_thread", passJson(pvo[1])}};
  if (maps_folder && !maps_folder->commit(t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (o.json) {
    std::cout << jsonText(j, 2) << "\n";
    return kExitOk;
  }
  std::printf("The paper's on-line experiment (§4.1, Figures 5-7) on %s\n", o.tour.c_str());
  std::printf("  CT'' %d x %d x %d, %d execution steps (one command each), l step %.2f m, alpha step %.0f deg, v_max %.1f m/s, dt %.2f s\n",
              ct.steps, ct.n_l, ct.n_alpha, exec_steps, op.l_step_m, degrees(op.alpha_step_rad), op.v_max_mps, op.dt_s);
  std::printf("  the plan: %s (as `tourgen plan`, the tour's own preferences", t.planner.c_str());
  for (const ViewPreference& p : prefs)
    std::printf("; l0 %.1f m, alpha0 %.0f deg, w = %g, %g, %g, %g", p.l0_m, degrees(p.alpha0_rad), p.w[0], p.w[1], p.w[2], p.w[3]);
  std::printf("), %zu cells visited, %.1f ms\n", t.camera_as_executed.cells_visited, 1e3 * t.camera_as_executed.plan_s);
  std::printf("  the paper (Figure 7, on its own tour; Celeron 400 MHz, Java): \"out of the 346 execution steps, only 75\n"
              "  modifications are feasible\"; \"The average number of configurations visited in each on-line search is only 23,\n"
              "  and the maximal planning time in an execution step is around 60ms (about 230 configurations were visited)\".\n"
              "  (For Figure 6 it gives no figures.)\n");
  for (const auto& d : j["drags"]) {
    std::printf("  %s drag: %s\n", d["name"].get<std::string>() == "figure6" ? "Figure 6" : "Figure 7",
                d["description"].get<std::string>().c_str());
    printExecution("safe path (Figure 5)", d["modes"]["paper"]);
    const auto& v = d["modes"]["viability"];
    printExecution("viability", v);
    std::printf("    %-22s Figure 5 from the same states refused %d of %d decided commands although safe (accepted %d unsafe)\n",
                "", v["paper_refused_safe"].get<int>(), v["paper_compared"].get<int>(), v["paper_accepted_unsafe"].get<int>());
  }
  std::printf("  the viability table against the optimal planner on the same CT'' (the tour's preferences; %d runs of each,\n"
              "  interleaved, after one warm-up; medians):",
              pvo[0].runs);
  for (const PassVersusOptimal& r : pvo)
    std::printf(" %s%d thread%s %.2f ms vs %.2f ms (ratio %.2f)", &r == pvo ? "" : "; ", r.threads, r.threads == 1 ? "" : "s",
                1e3 * r.viability_s, 1e3 * r.optimal_s, r.optimal_s > 0 ? r.viability_s / r.optimal_s : 0.0);
  std::printf("\n");
  std::printf("  (per-step times from the executor, over %d run%s after one warm-up; precomputation the median; `--json` for all)\n",
              o.runs, o.runs == 1 ? "" : "s");
  return kExitOk;
}

}  // namespace

Run addBenchCommand(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run a built-in benchmark (paper: the paper's experiment, §5.2; online: its on-line experiment, Figures 6 "
               "and 7; horizon: the receding-horizon camera against §6's claim)");
  cmd->add_option("WHAT", opts->what, "Which benchmark: paper, online or horizon")
      ->required()
      ->check(CLI::IsMember({"paper", "online", "horizon"}));
  CLI::Option* tour = cmd->add_option("--tour", opts->tour,
                                      "The scenario's tour file (horizon: default both tours/paper-scenario.yaml and "
                                      "tours/factory-demo.yaml)")
                          ->default_val("tours/paper-scenario.yaml");
  CLI::Option* walks = cmd->add_option("--walks", opts->walks, "horizon: seeded perturbed walks per scenario (default 50)")
                           ->check(CLI::Range(1, 10000));
  cmd->add_option("--runs", opts->runs, "paper: runs per median (default 9); online: timed repeats of each execution (default 3)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", opts->json, "Print one JSON object");
  cmd->add_option("--maps", opts->maps,
                  "Also draw the figures into this folder as SVG and PNG (paper: Figure 3; online: Figures 6 and 7)");
  CLI::Option* seed = cmd->add_option("--seed", opts->seed, "online: the seed of the Figure 7 drag")->default_val(2002);
  CLI::Option* smoothing = cmd->add_flag("--smoothing,!--no-smoothing", opts->smoothing,
                                         "paper: also smooth best-first's and optimal's paths (default; the maps draw the "
                                         "smoothed paths, --no-smoothing the raw ones)");
  cmd->add_option("--f4", opts->f4,
                  "Equation (1)'s f4: paper (the camera's move in the guide's frame, the default) or world (its "
                  "displacement in the world, the guide's motion included); default: the tour's camera.f4")
      ->check(CLI::IsMember({"paper", "world"}));
  cmd->footer(
      "The scenario: a 128 x 128 workspace (0.1 m cells), a target walk of 302 steps, 3 deg angle\n"
      "steps, l_min / l0 / l_max = 12 / 20 / 60 units, alpha +-110 deg, alpha0 behind the target.\n\n"
      "paper: best-first, optimal and reactive with the two weight sets of the paper's Figure 3.\n\n"
      "online: the camera planned as `tourgen plan` plans it (the tour's planner and preferences), then\n"
      "executed by OnlineExecutor in the paper's mode (ExecuteSafePath, Figure 5) and the viability\n"
      "mode, one command per execution step, under two drags (in CT'' index steps of l and alpha):\n"
      "  Figure 6: the steps cut in four quarters of floor(steps / 4); in quarter p the first\n"
      "    min(30, quarter) steps push +alpha, -alpha, +l, -l (p = 0..3), the rest are zero commands\n"
      "    (the camera follows its safe path).\n"
      "  Figure 7: a held mouse drag: one of the 8 non-zero directions in {-1, 0, +1}^2, kept each\n"
      "    step with p = 0.85, else redrawn uniformly (std::mt19937(--seed), rng() % n).\n"
      "Every execution runs once as a warm-up, then --runs times (the same decisions each time,\n"
      "checked); per-step figures come from the executor's own timing over all runs. The viability\n"
      "mode runs once more with the paper's decision compared on every command.\n\n"
      "Examples:\n"
      "  tourgen bench paper\n"
      "  tourgen bench paper --f4 world\n"
      "  tourgen bench paper --json > paper.json\n"
      "  tourgen bench online\n"
      "  tourgen bench online --seed 7 --maps online-figures\n\n"
      "horizon: on each scenario, --walks seeded walks of the planned path with speed changes (±30 %\n"
      "every 4 s on average) and two pauses of 2 s; the receding camera (constant-turn prediction) with\n"
      "windows 1, 2, 5, 10, 20 and the whole tour, the reactive follow camera, and the optimal plan that\n"
      "knows the walk; the anytime mode at 50, 200 and 1000 us per step; faster and less predictable\n"
      "guides with windows 5 and 20.\n"
      "  tourgen bench horizon\n"
      "  tourgen bench horizon --tour tours/paper-scenario.yaml --walks 10 --json");
  return [opts, seed, smoothing, tour, walks] {
    BenchOptions o = *opts;
    if (o.what == "horizon") {
      if (seed->count() || smoothing->count() || o.runs || !o.maps.empty() || !o.f4.empty()) {
        std::fprintf(stderr, "tourgen bench horizon: error: it takes --tour, --walks and --json only\n");
        return static_cast<int>(kExitBadInput);
      }
      const std::vector<std::string> tours =
          tour->count() ? std::vector<std::string>{o.tour} : std::vector<std::string>{"tours/paper-scenario.yaml", "tours/factory-demo.yaml"};
      return runBenchHorizon(tours, o.walks, o.json);
    }
    if (walks->count()) {
      std::fprintf(stderr, "tourgen bench %s: error: --walks is for `tourgen bench horizon`\n", o.what.c_str());
      return static_cast<int>(kExitBadInput);
    }
    if (o.what == "online" && smoothing->count()) {
      std::fprintf(stderr, "tourgen bench online: error: --smoothing/--no-smoothing is for `tourgen bench paper` (the executor runs on the planner's steps)\n");
      return static_cast<int>(kExitBadInput);
    }
    if (o.what == "paper") {
      if (seed->count()) {
        std::fprintf(stderr, "tourgen bench paper: error: --seed is for `tourgen bench online` (bench paper draws nothing at random)\n");
        return static_cast<int>(kExitBadInput);
      }
      if (o.runs == 0) o.runs = 9;
      return runBenchPaper(o);
    }
    if (o.runs == 0) o.runs = 3;
    return runBenchOnline(o);
  };
}

}  // namespace tourgen::cli
