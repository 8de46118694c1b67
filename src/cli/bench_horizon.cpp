// tourgen bench horizon: the receding-horizon camera against the paper's §6 claim
// (tourgen/experiments/horizon_experiment.h), printed as a table per scenario or one JSON
// object.
#include "bench_horizon.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/experiments/horizon_experiment.h"

namespace tourgen::cli {
namespace {

void printRow(const std::string& name, const nlohmann::json& r) {
  std::printf("  %-30s %6.1f %%  %6.1f %%  %7.1f s  %6.2f m  %6.1f deg  %8.1f  %8.1f  %9.1f%s\n", name.c_str(),
              100 * r["in_view_mean"].get<double>(), 100 * r["in_view_worst"].get<double>(),
              r["longest_occlusion_s"].get<double>(), r["mean_abs_l_minus_l0_m"].get<double>(),
              r["mean_abs_alpha_minus_alpha0_deg"].get<double>(), r["step_us"]["mean"].get<double>(),
              r["step_us"]["p99"].get<double>(), r["step_us"]["max"].get<double>(),
              r["no_path_walks"].get<int>() ? ("  (no path on " + std::to_string(r["no_path_walks"].get<int>()) + " walks)").c_str()
                                            : "");
}

/// Where "5 steps suffice" stops holding: one line per harder guide.
void printHarderGuide(const nlohmann::json& hj, int walks) {
  const int no_path = hj["optimal_knowing_the_walk"]["no_path_walks"].get<int>();
  std::printf("  %-46s window 5: %.1f %% (worst %.1f %%, longest %.1f s); window 20: %.1f %%; optimal: %s\n",
              hj["guide"].get<std::string>().c_str(), 100 * hj["window_5"]["in_view_mean"].get<double>(),
              100 * hj["window_5"]["in_view_worst"].get<double>(), hj["window_5"]["longest_occlusion_s"].get<double>(),
              100 * hj["window_20"]["in_view_mean"].get<double>(),
              no_path == walks ? "no path on any walk"
                               : (std::to_string(walks - no_path) + " of " + std::to_string(walks) + " walks have a path").c_str());
}

void printScenario(const HorizonScenario& s, int walks) {
  const nlohmann::json& sj = s.figures;
  std::printf("%s: %zu planned steps of %.2f s, %d walks (%s; seeds 1..%d)\n  %-30s %8s  %8s  %9s  %8s  %10s  %8s  %8s  %9s\n",
              sj["tour"].get<std::string>().c_str(), sj["planned_steps"].get<std::size_t>(), s.dt_s, walks,
              sj["perturbation"].get<std::string>().c_str(), walks, "camera", "in view", "worst", "longest", "|l-l0|", "|a-a0|",
              "us mean", "us p99", "us max");
  const nlohmann::json& rows = sj["cameras"];
  for (int w : kHorizonWindows)
    printRow(w ? "receding, window " + std::to_string(w) : std::string("receding, whole tour"), rows[horizonWindowKey(w)]);
  printRow("reactive follow camera", rows["reactive"]);
  printRow("optimal, knows the walk", rows["optimal_knowing_the_walk"]);
  std::printf("  (reactive and optimal: time per step = the whole plan's time / its steps)\n");
  for (double budget : kHorizonBudgets_us) {
    const nlohmann::json& r = sj["anytime"][std::to_string(static_cast<int>(budget)) + "_us"];
    std::printf("  anytime, budget %4.0f us: in view %.1f %% (worst %.1f %%), mean window %.1f, %.1f us p99\n", budget,
                100 * r["in_view_mean"].get<double>(), 100 * r["in_view_worst"].get<double>(), r["mean_window"].get<double>(),
                r["step_us"]["p99"].get<double>());
  }
  for (const nlohmann::json& hj : sj["harder_guides"]) printHarderGuide(hj, walks);
  std::printf("\n");
}

}  // namespace

int runBenchHorizon(const std::vector<std::string>& tours, int walks, bool json) {
  HorizonExperiment result;
  Diagnostics diag;
  auto print = [walks](const HorizonScenario& s) { printScenario(s, walks); };
  const PipelineStatus status = json ? runHorizonExperiment(tours, walks, result, diag)
                                     : runHorizonExperiment(tours, walks, result, diag, print);
  if (const int exit_status = exitStatusOf(status, diag)) return exit_status;
  if (json) std::printf("%s\n", jsonText(result.json(), 1).c_str());
  return kExitOk;
}

}  // namespace tourgen::cli
