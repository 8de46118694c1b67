// The paper's on-line experiment (§4.1, Figures 5-7): see online_experiment.h.
#include "tourgen/experiments/online_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tourgen/base/output_folder.h"
#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/observer/executor.h"
#include "tourgen/pipeline/online_run.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen {

int ScriptedDrag::nonzero() const {
  return static_cast<int>(std::count_if(di_dj.begin(), di_dj.end(), [](const auto& d) { return d.first || d.second; }));
}

ScriptedDrag figure6Drag(int exec_steps) {
  ScriptedDrag d;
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

ScriptedDrag figure7Drag(int exec_steps, std::uint32_t seed) {
  ScriptedDrag d;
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

namespace {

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
             const ScriptedDrag& drag, int runs, bool warm_up, Execution& e, std::string& why) {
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

nlohmann::json executionJson(const Execution& e, const ScriptedDrag& drag, const CameraPlan& plan) {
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
/// goal: no slower): `runs` of each on a team of `threads` (0 = automatic),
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

/// The plan the drags run on, as `tourgen plan` plans it (readTour, planWalk, planCameraOf)
/// but not smoothed: the executor runs on CT'' cells, the plan as the planner gives it (as
/// in `tourgen plan --commands`, where the executed path is smoothed afterwards).
PipelineStatus planForExecution(const OnlineExperimentOptions& o, PlannedTour& t) {
  if (const PipelineStatus status = readTour(o.tour, t); status != PipelineStatus::Ok) return status;
  if (!o.maps.empty() && !checkOutputTarget(o.maps, t.inputs, t.diag)) return PipelineStatus::BadInput;
  if (const PipelineStatus status = planWalk(t); status != PipelineStatus::Ok) return status;
  if (!o.f4.empty()) t.op.f4 = o.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  if (t.tour->planner == "reactive") {
    t.diag.error(o.tour, 0, "bench online executes a best-first or optimal plan; the tour asks for the reactive planner");
    return PipelineStatus::BadInput;
  }
  if (wantsOnline(*t.tour, PipelineOptions{})) {  // the plan must stay the plan: the drags are the bench's
    t.diag.error(o.tour, t.tour->online_line, "bench online runs its own drags on the plan; remove the tour's online section");
    return PipelineStatus::BadInput;
  }
  PipelineOptions raw;
  raw.smoothing = false;
  return planCameraOf(raw, t);
}

nlohmann::json scenarioJson(const OnlineExperimentOptions& o, const PlannedTour& t, const CTSpace& ct, int exec_steps) {
  const ObserverParams& op = t.op;
  return {{"tour", o.tour},
          {"workspace_cells", {t.layout->walk_grid.width, t.layout->walk_grid.height}},
          {"time_steps", ct.steps},
          {"execution_steps", exec_steps},
          {"ct_cells", {ct.steps, ct.n_l, ct.n_alpha}},
          {"l_step_m", op.l_step_m},
          {"alpha_step_deg", degrees(op.alpha_step_rad)},
          {"v_max_mps", op.v_max_mps},
          {"dt_s", op.dt_s},
          {"f4", op.f4 == F4Mode::World ? "world" : "paper"}};
}

nlohmann::json planJson(const PlannedTour& t, const std::vector<ViewPreference>& prefs) {
  nlohmann::json pj = nlohmann::json::array();
  for (const ViewPreference& p : prefs)
    pj.push_back({{"from_s", p.from_s}, {"to_s", std::min(p.to_s, 1e9)}, {"l0_m", p.l0_m}, {"alpha0_deg", degrees(p.alpha0_rad)},
                  {"w", {p.w[0], p.w[1], p.w[2], p.w[3]}}});
  return {{"planner", t.planner},
          {"preferences", "the tour's own"},
          {"windows", pj},
          {"cells_visited", t.camera_as_executed.cells_visited},
          {"plan_s", t.camera_as_executed.plan_s},
          {"cost", t.camera_as_executed.cost.total},
          {"occluded_steps", t.camera_as_executed.occluded_steps},
          {"vmax_violations", t.camera_as_executed.vmax_violations}};
}

/// What the paper reports of its own on-line experiment.
nlohmann::json paperJson() {
  return {{"machine", "Celeron 400 MHz, Java"},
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
}

/// Figure 6 or 7 as maps: the executed path of each mode beside the plan. False with the
/// error in `diag`.
bool writeDragMaps(const OnlineExperimentOptions& o, const PlannedTour& t, const ScriptedDrag& drag, const Execution& paper,
                   const Execution& viability, OutputFolder& folder, Diagnostics& diag) {
  const std::string fig = drag.name == "figure6" ? "Figure 6" : "Figure 7";
  for (const Execution* e : {&paper, &viability}) {
    const bool is_paper = e == &paper;
    const MapPicture pic = onlinePicture(
        t, fig + ", " + (is_paper ? "the paper's ExecuteSafePath" : "viability") +
               " (red: target, dashed blue: planned camera, green: executed camera)", e->path);
    const std::string stem = folder.file(drag.name + (is_paper ? "_safe_path" : "_viability"));
    std::string why;
    if (!writeMapPictures(*t.layout, pic, stem + ".svg", stem + ".png", why)) {
      diag.error(o.maps, 0, why);
      return false;
    }
  }
  return true;
}

/// One drag in both modes: its entry of "drags". Internal with `failed_check`, or BadInput
/// with a map's error in t.diag.
PipelineStatus runDrag(const OnlineExperimentOptions& o, PlannedTour& t, const std::vector<ViewPreference>& prefs,
                       const ScriptedDrag& drag, int exec_steps, OutputFolder* maps, nlohmann::json& entry, std::string& failed_check) {
  Execution paper, viability, compared;
  // The viability mode with Figure 5 compared on every command is not timed (each step
  // then also runs the paper's search): once, for its counts and to check it decides alike.
  if (!execute(t, prefs, OnlineMode::Paper, false, drag, o.runs, true, paper, failed_check) ||
      !execute(t, prefs, OnlineMode::Viability, false, drag, o.runs, true, viability, failed_check) ||
      !execute(t, prefs, OnlineMode::Viability, true, drag, 1, false, compared, failed_check))
    return PipelineStatus::Internal;
  if (!sameDecisions(viability.counts, compared.counts) || !samePath(viability.path, compared.path)) {
    failed_check = "internal error: the viability executor decided differently with compare_with_paper";
    return PipelineStatus::Internal;
  }
  nlohmann::json v = executionJson(viability, drag, t.camera_as_executed);
  v["paper_compared"] = compared.counts.paper_compared;
  v["paper_refused_safe"] = compared.counts.paper_refused_safe;
  v["paper_accepted_unsafe"] = compared.counts.paper_accepted_unsafe;
  nlohmann::json commands = nlohmann::json::array();
  for (const auto& [di, dj] : drag.di_dj) commands.push_back({di, dj});
  entry = {{"name", drag.name},
           {"description", drag.description},
           {"script", drag.script},
           {"commands_dl_dalpha_steps", commands},
           {"steps", exec_steps},
           {"modes", {{"paper", executionJson(paper, drag, t.camera_as_executed)}, {"viability", v}}}};
  if (maps && !writeDragMaps(o, t, drag, paper, viability, *maps, t.diag)) return PipelineStatus::BadInput;
  return PipelineStatus::Ok;
}

}  // namespace

PipelineStatus runOnlineExperiment(const OnlineExperimentOptions& o, OnlineExperiment& result, Diagnostics& diag) {
  PlannedTour t;
  auto done = [&](PipelineStatus status) {
    diag = t.diag;
    return status;
  };
  if (const PipelineStatus status = planForExecution(o, t); status != PipelineStatus::Ok) return done(status);
  const std::vector<ViewPreference> prefs = preferencesOf(*t.tour);
  const CTSpace ct = makeCTSpace(static_cast<int>(t.target.size()), t.op);
  const int exec_steps = ct.steps - 1;
  const ScriptedDrag drags[2] = {figure6Drag(exec_steps), figure7Drag(exec_steps, o.seed)};
  std::unique_ptr<OutputFolder> maps;  // checked above before any work
  if (!o.maps.empty()) {
    maps = std::make_unique<OutputFolder>();
    if (!maps->begin(o.maps, {t.tour_path, t.tour->model}, t.diag)) return done(PipelineStatus::BadInput);
  }
  nlohmann::json& j = result.figures;
  j = nlohmann::json::object();
  result.failed_check.clear();
  j["scenario"] = scenarioJson(o, t, ct, exec_steps);
  j["plan"] = planJson(t, prefs);
  j["parameters"] = {{"seed", o.seed}, {"runs", o.runs}, {"warm_up_runs", 1}, {"threads", "automatic (the viability pass)"}};
  j["paper"] = paperJson();
  j["drags"] = nlohmann::json::array();
  for (const ScriptedDrag& drag : drags) {
    nlohmann::json entry;
    if (const PipelineStatus status = runDrag(o, t, prefs, drag, exec_steps, maps.get(), entry, result.failed_check);
        status != PipelineStatus::Ok)
      return done(status);
    j["drags"].push_back(entry);
  }
  const PassVersusOptimal pvo[2] = {passVersusOptimal(t, prefs, std::max(9, 3 * o.runs), 0),
                                     passVersusOptimal(t, prefs, std::max(9, 3 * o.runs), 1)};
  j["viability_precompute_vs_optimal"] = {{"automatic_threads", passJson(pvo[0])}, {"one_thread", passJson(pvo[1])}};
  if (maps && !maps->commit(t.diag)) return done(PipelineStatus::BadInput);
  return done(PipelineStatus::Ok);
}

}  // namespace tourgen
