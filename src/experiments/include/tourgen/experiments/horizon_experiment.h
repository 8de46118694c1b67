#pragma once
// The receding-horizon camera (tourgen/observer/receding.h) against the paper's §6 claim
// that "a small size (e.g. 5 time steps) of planning window will suffice" when the target
// moves predictably. On each scenario tour, over seeded perturbed walks of the planned path:
// the share of steps with the guide in view, the longest occlusion, the mean deviation from
// (l0, α0) and the time per step, for windows 1, 2, 5, 10, 20 and the whole tour, beside the
// reactive follow camera and the optimal plan that knows the perturbed walk in advance (the
// upper bound); the anytime mode at three budgets; and where the claim stops holding
// (faster, less predictable guides). `tourgen bench horizon` prints what this returns. A
// library: figures as data, nothing printed.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

/// The receding camera's windows [steps] in the order of the figures (0: the whole tour),
/// and the anytime mode's budgets [µs per step].
constexpr int kHorizonWindows[6] = {1, 2, 5, 10, 20, 0};
constexpr double kHorizonBudgets_us[3] = {50, 200, 1000};

/// "window_5", "window_whole": the key of a window's figures in a scenario's "cameras".
std::string horizonWindowKey(int window);

struct HorizonScenario {
  /// bench horizon --json's entry of "scenarios": tour, planned_steps, perturbation,
  /// cameras (per window, "reactive", "optimal_knowing_the_walk"), anytime (per budget,
  /// "50_us"…), harder_guides; each method's figures: walks, in_view_mean, in_view_worst,
  /// longest_occlusion_s, mean_abs_l_minus_l0_m, mean_abs_alpha_minus_alpha0_deg, step_us
  /// (mean, p99, max), no_path_walks, mean_window.
  nlohmann::json figures;
  double dt_s = 0;  ///< the tour's time step
};

struct HorizonExperiment {
  int walks = 0;
  std::vector<HorizonScenario> scenarios;  ///< one per tour, in the tours' order
  /// bench horizon --json's object: walks, seeds, predictor, scenarios.
  nlohmann::json json() const;
};

/// Runs the experiment on each tour with `walks` seeded perturbed walks (seeds 1..walks),
/// calling `scenario_done` (when given) after each tour. Ok, else the status of the first
/// tour that cannot be planned with one error in `diag` (`result` then holds the tours
/// before it).
PipelineStatus runHorizonExperiment(const std::vector<std::string>& tours, int walks, HorizonExperiment& result,
                                    Diagnostics& diag,
                                    const std::function<void(const HorizonScenario&)>& scenario_done = {});

}  // namespace tourgen
