// The receding-horizon camera against §6's claim: see horizon_experiment.h.
#include "tourgen/experiments/horizon_experiment.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "tourgen/base/units.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen {
namespace {

/// One method's figures over the walks.
struct Tally {
  std::vector<double> in_view;  ///< per walk: share of steps with the guide in sight
  int longest_steps = 0;        ///< the longest occlusion of any walk
  double dev_l_sum = 0, dev_a_sum = 0;
  long steps = 0;
  std::vector<double> step_us;  ///< per step (receding), per walk's mean (the others)
  int no_path = 0;              ///< walks the method found no path for (optimal)
  long window_sum = 0, window_n = 0;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

/// The executed steps' in-view flags (CameraStep::legal), deviations and longest occlusion.
void addSteps(Tally& t, const CameraPlan& plan, const std::vector<ViewPreference>& prefs, const ObserverParams& p) {
  int run = 0, longest = 0, seen = 0;
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const CameraStep& s = plan.steps[k];
    const ViewPreference pref = preferenceAt(prefs, k * p.dt_s, p);
    t.dev_l_sum += std::fabs(s.l_m - pref.l0_m), t.dev_a_sum += std::fabs(degrees(s.alpha_rad - pref.alpha0_rad));
    run = s.legal ? 0 : run + 1;
    longest = std::max(longest, run);
    seen += s.legal;
  }
  t.steps += static_cast<long>(plan.steps.size());
  t.in_view.push_back(plan.steps.empty() ? 0.0 : double(seen) / plan.steps.size());
  t.longest_steps = std::max(t.longest_steps, longest);
}

nlohmann::json tallyJson(const Tally& t, double dt) {
  const StepTimes st = summarizeStepTimes(t.step_us);
  return {{"walks", t.in_view.size()},
          {"in_view_mean", mean(t.in_view)},
          {"in_view_worst", t.in_view.empty() ? 0.0 : *std::min_element(t.in_view.begin(), t.in_view.end())},
          {"longest_occlusion_s", t.longest_steps * dt},
          {"mean_abs_l_minus_l0_m", t.steps ? t.dev_l_sum / t.steps : 0.0},
          {"mean_abs_alpha_minus_alpha0_deg", t.steps ? t.dev_a_sum / t.steps : 0.0},
          {"step_us", {{"mean", st.mean_us}, {"p99", st.p99_us}, {"max", st.max_us}}},
          {"no_path_walks", t.no_path},
          {"mean_window", t.window_n ? double(t.window_sum) / t.window_n : 0.0}};
}

struct Shake {
  const char* name;
  double speed, every_s;
  int pauses;
  double pause_s, guide_speed_factor;
};

/// The planned walk of a tour and its sight index.
struct Scenario {
  PlannedTour t;
  std::unique_ptr<DistanceMap> dm;
  std::unique_ptr<SightIndex> sight;
};
PipelineStatus loadScenario(const std::string& tour, Scenario& s) {
  if (const PipelineStatus status = readTour(tour, s.t); status != PipelineStatus::Ok) return status;
  s.t.tour->guide.perturb = GuidePerturbSpec{};  // the bench's own perturbations
  if (const PipelineStatus status = planWalk(s.t); status != PipelineStatus::Ok) return status;
  const OccupancyGrid& g = s.t.layout->sight_grid;
  const int bins = static_cast<int>(std::min(180.0, std::round(360.0 / s.t.tour->camera.angle_step_deg)));
  s.dm = std::make_unique<DistanceMap>(g, bins, s.t.op.l_max_m);
  s.sight = std::make_unique<SightIndex>(g, s.t.op.camera_radius_m, s.dm.get());
  return PipelineStatus::Ok;
}

std::vector<TargetState> shaken(const GuidePlan& walk, const Shake& k, uint32_t seed, double dt) {
  GuidePerturbation q;
  q.seed = seed, q.speed_change = k.speed, q.change_every_s = k.every_s, q.pauses = k.pauses, q.pause_s = k.pause_s;
  q.speed_scale = k.guide_speed_factor;
  return targetOf(perturbWalk(walk, q, dt));
}

Tally runReceding(const Scenario& s, const std::vector<std::vector<TargetState>>& walks, const RecedingParams& rp) {
  Tally t;
  const std::vector<ViewPreference> prefs = preferencesOf(*s.t.tour);
  for (const std::vector<TargetState>& w : walks) {
    ConstantTurnPredictor predictor;
    RecedingStats st;
    const CameraPlan plan = planReceding(*s.sight, w, s.t.op, prefs, rp, predictor, &st);
    if (!plan.found) {
      ++t.no_path;
      continue;
    }
    addSteps(t, plan, prefs, s.t.op);
    t.step_us.insert(t.step_us.end(), st.step_us.begin(), st.step_us.end());
    for (int win : st.window_used) t.window_sum += win, ++t.window_n;
  }
  return t;
}

/// The perturbations: the base one every camera is measured on, and the harder ones.
const Shake kBaseShake{"speed ±30 % every 4 s, 2 pauses of 2 s", 0.3, 4, 2, 2, 1.0};
const Shake kHarderShakes[] = {{"faster guide (all of it x1.5)", 0.3, 4, 2, 2, 1.5},
                               {"faster guide (all of it x2)", 0.3, 4, 2, 2, 2.0},
                               {"less predictable (±60 % every 1 s, 6 pauses)", 0.6, 1, 6, 2, 1.0}};

std::vector<std::vector<TargetState>> shakenWalks(const Scenario& s, const Shake& k, int walks) {
  std::vector<std::vector<TargetState>> ws;
  for (int n = 1; n <= walks; ++n) ws.push_back(shaken(s.t.walk, k, static_cast<uint32_t>(n), s.t.op.dt_s));
  return ws;
}

/// The optimal plan of each walk, knowing it in advance (the upper bound); with `times`,
/// each walk's time per step.
Tally runOptimal(const Scenario& s, const std::vector<std::vector<TargetState>>& walks, bool times) {
  Tally t;
  const std::vector<ViewPreference> prefs = preferencesOf(*s.t.tour);
  for (const std::vector<TargetState>& w : walks) {
    CameraRequest req;
    req.sight = s.sight.get(), req.target = &w, req.params = s.t.op, req.prefs = prefs, req.kind = PlannerKind::Optimal;
    const CameraPlan op = planCamera(req);
    if (!op.found) {
      ++t.no_path;
      continue;
    }
    addSteps(t, op, prefs, s.t.op);
    if (times) t.step_us.push_back(1e6 * op.plan_s / std::max<std::size_t>(1, op.steps.size()));
  }
  return t;
}

/// The reactive follow camera on each walk; time per step = the plan's time / its steps.
Tally runReactive(const Scenario& s, const std::vector<std::vector<TargetState>>& walks) {
  Tally t;
  const std::vector<ViewPreference> prefs = preferencesOf(*s.t.tour);
  for (const std::vector<TargetState>& w : walks) {
    CameraRequest req;
    req.sight = s.sight.get(), req.target = &w, req.params = s.t.op, req.prefs = prefs;
    req.kind = PlannerKind::Reactive;
    const CameraPlan re = planCamera(req);
    addSteps(t, re, prefs, s.t.op);
    t.step_us.push_back(1e6 * re.plan_s / std::max<std::size_t>(1, re.steps.size()));
  }
  return t;
}

/// Every figure of one scenario (HorizonScenario::figures).
nlohmann::json scenarioFigures(const std::string& tour, const Scenario& s, int walks) {
  const double dt = s.t.op.dt_s;
  const std::vector<std::vector<TargetState>> ws = shakenWalks(s, kBaseShake, walks);
  nlohmann::json sj;
  sj["tour"] = tour;
  sj["planned_steps"] = s.t.target.size();
  sj["perturbation"] = kBaseShake.name;
  nlohmann::json rows = nlohmann::json::object();
  for (int w : kHorizonWindows) {
    RecedingParams rp;
    rp.window = w;
    rows[horizonWindowKey(w)] = tallyJson(runReceding(s, ws, rp), dt);
  }
  rows["reactive"] = tallyJson(runReactive(s, ws), dt);
  rows["optimal_knowing_the_walk"] = tallyJson(runOptimal(s, ws, true), dt);
  sj["cameras"] = rows;
  // The anytime mode: the window follows the per-step budget.
  nlohmann::json any = nlohmann::json::object();
  for (double budget : kHorizonBudgets_us) {
    RecedingParams rp;
    rp.window = 0, rp.budget_us = budget;
    any[std::to_string(static_cast<int>(budget)) + "_us"] = tallyJson(runReceding(s, ws, rp), dt);
  }
  sj["anytime"] = any;
  // Where "5 steps suffice" stops holding: faster and less predictable guides, on the same path.
  nlohmann::json hard = nlohmann::json::array();
  for (const Shake& h : kHarderShakes) {
    const std::vector<std::vector<TargetState>> hw = shakenWalks(s, h, walks);
    nlohmann::json hj = {{"guide", h.name}};
    for (int w : {5, 20}) {
      RecedingParams rp;
      rp.window = w;
      hj["window_" + std::to_string(w)] = tallyJson(runReceding(s, hw, rp), dt);
    }
    hj["optimal_knowing_the_walk"] = tallyJson(runOptimal(s, hw, false), dt);
    hard.push_back(hj);
  }
  sj["harder_guides"] = hard;
  return sj;
}

}  // namespace

std::string horizonWindowKey(int window) { return window ? "window_" + std::to_string(window) : std::string("window_whole"); }

nlohmann::json HorizonExperiment::json() const {
  nlohmann::json out;
  out["walks"] = walks;
  out["seeds"] = {1, walks};
  out["predictor"] = "constant speed and turn rate from the last two states";
  out["scenarios"] = nlohmann::json::array();
  for (const HorizonScenario& s : scenarios) out["scenarios"].push_back(s.figures);
  return out;
}

PipelineStatus runHorizonExperiment(const std::vector<std::string>& tours, int walks, HorizonExperiment& result,
                                    Diagnostics& diag, const std::function<void(const HorizonScenario&)>& scenario_done) {
  result.walks = walks;
  result.scenarios.clear();
  for (const std::string& tour : tours) {
    Scenario s;
    if (const PipelineStatus status = loadScenario(tour, s); status != PipelineStatus::Ok) {
      diag = s.t.diag;
      return status;
    }
    result.scenarios.push_back({scenarioFigures(tour, s, walks), s.t.op.dt_s});
    if (scenario_done) scenario_done(result.scenarios.back());
  }
  return PipelineStatus::Ok;
}

}  // namespace tourgen
