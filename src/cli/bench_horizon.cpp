// tourgen bench horizon (issue 19): the receding-horizon camera against the paper's §6
// claim that "a small size (e.g. 5 time steps) of planning window will suffice" when the
// target moves predictably. On the paper scenario and the demo factory, over seeded
// perturbed walks of the planned path: the share of steps with the guide in view, the
// longest occlusion, the mean deviation from (l0, α0) and the time per step, for windows 1,
// 2, 5, 10, 20 and the whole tour, beside the reactive follow camera and the optimal plan
// that knows the perturbed walk in advance (the upper bound); the anytime mode at three
// budgets; and where the claim stops holding (faster, less predictable guides).
#include "bench_horizon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/units.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/receding.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen::cli {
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

void printRow(const std::string& name, const nlohmann::json& r) {
  std::printf("  %-30s %6.1f %%  %6.1f %%  %7.1f s  %6.2f m  %6.1f deg  %8.1f  %8.1f  %9.1f%s\n", name.c_str(),
              100 * r["in_view_mean"].get<double>(), 100 * r["in_view_worst"].get<double>(),
              r["longest_occlusion_s"].get<double>(), r["mean_abs_l_minus_l0_m"].get<double>(),
              r["mean_abs_alpha_minus_alpha0_deg"].get<double>(), r["step_us"]["mean"].get<double>(),
              r["step_us"]["p99"].get<double>(), r["step_us"]["max"].get<double>(),
              r["no_path_walks"].get<int>() ? ("  (no path on " + std::to_string(r["no_path_walks"].get<int>()) + " walks)").c_str()
                                            : "");
}

struct Shake {
  const char* name;
  double speed, every_s;
  int pauses;
  double pause_s, guide_speed_factor;
};

/// The planned walk of `tour` and its sight index; non-zero: the exit status.
struct Scenario {
  PlannedTour t;
  std::unique_ptr<DistanceMap> dm;
  std::unique_ptr<SightIndex> sight;
};
int loadScenario(const std::string& tour, Scenario& s) {
  if (const int status = exitStatusOf(readTour(tour, s.t), s.t.diag)) return status;
  s.t.tour->guide.perturb = GuidePerturbSpec{};  // the bench's own perturbations
  if (const int status = exitStatusOf(planWalk(s.t), s.t.diag)) return status;
  const OccupancyGrid& g = s.t.layout->sight_grid;
  const int bins = static_cast<int>(std::min(180.0, std::round(360.0 / s.t.tour->camera.angle_step_deg)));
  s.dm = std::make_unique<DistanceMap>(g, bins, s.t.op.l_max_m);
  s.sight = std::make_unique<SightIndex>(g, s.t.op.camera_radius_m, s.dm.get());
  return 0;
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

}  // namespace

int runBenchHorizon(const std::vector<std::string>& tours, int walks, bool json) {
  const int windows[] = {1, 2, 5, 10, 20, 0};
  const Shake base{"speed ±30 % every 4 s, 2 pauses of 2 s", 0.3, 4, 2, 2, 1.0};
  const Shake harder[] = {{"faster guide (all of it x1.5)", 0.3, 4, 2, 2, 1.5},
                          {"faster guide (all of it x2)", 0.3, 4, 2, 2, 2.0},
                          {"less predictable (±60 % every 1 s, 6 pauses)", 0.6, 1, 6, 2, 1.0}};
  nlohmann::json out;
  out["walks"] = walks;
  out["seeds"] = {1, walks};
  out["predictor"] = "constant speed and turn rate from the last two states";
  out["scenarios"] = nlohmann::json::array();
  for (const std::string& tour : tours) {
    Scenario s;
    if (const int status = loadScenario(tour, s)) return status;
    const double dt = s.t.op.dt_s;
    std::vector<std::vector<TargetState>> ws;
    for (int k = 1; k <= walks; ++k) ws.push_back(shaken(s.t.walk, base, static_cast<uint32_t>(k), dt));
    nlohmann::json sj;
    sj["tour"] = tour;
    sj["planned_steps"] = s.t.target.size();
    sj["perturbation"] = base.name;
    if (!json)
      std::printf("%s: %zu planned steps of %.2f s, %d walks (%s; seeds 1..%d)\n  %-30s %8s  %8s  %9s  %8s  %10s  %8s  %8s  %9s\n",
                  tour.c_str(), s.t.target.size(), dt, walks, base.name, walks, "camera", "in view", "worst", "longest",
                  "|l-l0|", "|a-a0|", "us mean", "us p99", "us max");
    nlohmann::json rows = nlohmann::json::object();
    for (int w : windows) {
      RecedingParams rp;
      rp.window = w;
      const nlohmann::json r = tallyJson(runReceding(s, ws, rp), dt);
      const std::string name = w ? "receding, window " + std::to_string(w) : std::string("receding, whole tour");
      rows[w ? "window_" + std::to_string(w) : std::string("window_whole")] = r;
      if (!json) printRow(name, r);
    }
    const std::vector<ViewPreference> prefs = preferencesOf(*s.t.tour);
    Tally reactive, optimal;
    for (const std::vector<TargetState>& w : ws) {
      CameraRequest req;
      req.sight = s.sight.get(), req.target = &w, req.params = s.t.op, req.prefs = prefs;
      req.kind = PlannerKind::Reactive;
      const CameraPlan re = planCamera(req);
      addSteps(reactive, re, prefs, s.t.op);
      reactive.step_us.push_back(1e6 * re.plan_s / std::max<std::size_t>(1, re.steps.size()));
      req.kind = PlannerKind::Optimal;
      const CameraPlan op = planCamera(req);
      if (!op.found) {
        ++optimal.no_path;
        continue;
      }
      addSteps(optimal, op, prefs, s.t.op);
      optimal.step_us.push_back(1e6 * op.plan_s / std::max<std::size_t>(1, op.steps.size()));
    }
    rows["reactive"] = tallyJson(reactive, dt);
    rows["optimal_knowing_the_walk"] = tallyJson(optimal, dt);
    if (!json) {
      printRow("reactive follow camera", rows["reactive"]);
      printRow("optimal, knows the walk", rows["optimal_knowing_the_walk"]);
      std::printf("  (reactive and optimal: time per step = the whole plan's time / its steps)\n");
    }
    sj["cameras"] = rows;
    // The anytime mode: the window follows the per-step budget.
    nlohmann::json any = nlohmann::json::object();
    for (double budget : {50.0, 200.0, 1000.0}) {
      RecedingParams rp;
      rp.window = 0, rp.budget_us = budget;
      const nlohmann::json r = tallyJson(runReceding(s, ws, rp), dt);
      any[std::to_string(static_cast<int>(budget)) + "_us"] = r;
      if (!json)
        std::printf("  anytime, budget %4.0f us: in view %.1f %% (worst %.1f %%), mean window %.1f, %.1f us p99\n", budget,
                    100 * r["in_view_mean"].get<double>(), 100 * r["in_view_worst"].get<double>(), r["mean_window"].get<double>(),
                    r["step_us"]["p99"].get<double>());
    }
    sj["anytime"] = any;
    // Where "5 steps suffice" stops holding: faster and less predictable guides.
    nlohmann::json hard = nlohmann::json::array();
    for (const Shake& h : harder) {
      const Scenario& hs = s;  // the same path, walked as h says
      std::vector<std::vector<TargetState>> hw;
      for (int k = 1; k <= walks; ++k) hw.push_back(shaken(hs.t.walk, h, static_cast<uint32_t>(k), dt));
      nlohmann::json hj = {{"guide", h.name}};
      for (int w : {5, 20}) {
        RecedingParams rp;
        rp.window = w;
        hj["window_" + std::to_string(w)] = tallyJson(runReceding(hs, hw, rp), dt);
      }
      Tally opt;
      const std::vector<ViewPreference> hprefs = preferencesOf(*hs.t.tour);
      for (const std::vector<TargetState>& w : hw) {
        CameraRequest req;
        req.sight = hs.sight.get(), req.target = &w, req.params = hs.t.op, req.prefs = hprefs, req.kind = PlannerKind::Optimal;
        const CameraPlan op = planCamera(req);
        if (!op.found) ++opt.no_path;
        else addSteps(opt, op, hprefs, hs.t.op);
      }
      hj["optimal_knowing_the_walk"] = tallyJson(opt, dt);
      if (!json)
        std::printf("  %-46s window 5: %.1f %% (worst %.1f %%, longest %.1f s); window 20: %.1f %%; optimal: %s\n", h.name,
                    100 * hj["window_5"]["in_view_mean"].get<double>(), 100 * hj["window_5"]["in_view_worst"].get<double>(),
                    hj["window_5"]["longest_occlusion_s"].get<double>(), 100 * hj["window_20"]["in_view_mean"].get<double>(),
                    opt.no_path == walks ? "no path on any walk"
                                         : (std::to_string(walks - opt.no_path) + " of " + std::to_string(walks) + " walks have a path").c_str());
      hard.push_back(hj);
    }
    sj["harder_guides"] = hard;
    out["scenarios"].push_back(sj);
    if (!json) std::printf("\n");
  }
  if (json) std::printf("%s\n", jsonText(out, 1).c_str());
  return 0;
}

}  // namespace tourgen::cli
