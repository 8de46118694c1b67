#pragma once
// The paper's on-line experiment (§4.1, Figure 5; §5.2, Figures 6 and 7) on a scenario tour:
// the camera planned as `tourgen plan` plans it, then executed by OnlineExecutor
// (tourgen/observer/executor.h) under two scripted drags, in the paper's mode
// (ExecuteSafePath) and the viability mode, beside the paper's figures; and the viability
// table's precomputation against the optimal planner. `tourgen bench online` prints what
// this returns. A library: figures as data and Figures 6 and 7 as maps, nothing printed.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

/// A scripted user drag: one command per execution step t_c = 0 … steps − 2, in CT'' index
/// steps (di in l, dj in α; each -1, 0 or +1), turned into OnlineCommand by the grid's steps.
struct ScriptedDrag {
  std::string name;  ///< "figure6", "figure7" (also the pictures' stems)
  std::string description;
  nlohmann::json script;  ///< its parameters, for the figures
  std::vector<std::pair<int, int>> di_dj;
  int nonzero() const;
};

/// The Figure 6 drag (§5.2: "consecutively increasing α, decreasing α, increasing l, and then
/// decreasing l"): the execution steps cut in four quarters of floor(steps / 4) (the rest
/// after the last quarter is zero commands); in quarter p, a push of one CT'' index step per
/// execution step — +α, −α, +l, −l for p = 0 … 3 — for its first min(30, quarter) steps,
/// then zero commands (the camera follows its safe path) for the rest of the quarter.
ScriptedDrag figure6Drag(int exec_steps);

/// The Figure 7 drag: a user's mouse drag held for the whole tour, a random walk of its
/// direction. The direction is one of the eight non-zero (di, dj) in {-1, 0, 1}²; each step
/// after the first it is kept with probability 85/100, else drawn anew (uniformly among the
/// eight, the same one included). Every command is a modification, as the paper's 346.
/// std::mt19937's output is fixed by the standard; it is used directly (rng() % n), not
/// through a distribution (whose output the standard leaves to the library), so the
/// script is the same everywhere.
ScriptedDrag figure7Drag(int exec_steps, std::uint32_t seed);

struct OnlineExperimentOptions {
  std::string tour = "tours/paper-scenario.yaml";
  int runs = 3;               ///< timed repeats of each execution, after one warm-up [1, 1000]
  std::string maps;           ///< a folder for Figures 6 and 7 as SVG and PNG ("": none)
  std::uint32_t seed = 2002;  ///< the Figure 7 drag's random walk
  std::string f4;             ///< equation (1)'s f4: "paper", "world", or "" for the tour's camera.f4
};

struct OnlineExperiment {
  /// bench online --json's object: scenario, plan, parameters, paper, drags (each mode's
  /// counts, visited configurations, per-step times [µs], audit) and
  /// viability_precompute_vs_optimal (times in seconds).
  nlohmann::json figures;
  /// What went wrong in an executor ("" when nothing): it refused the plan, or two runs,
  /// or the viability mode with and without the Figure 5 comparison, decided differently
  /// (a bug of ours; the status is then Internal).
  std::string failed_check;
};

/// Runs the experiment: Ok with `result`, else the status with one error in `diag` (the
/// tour's, the model's or the maps folder's; a reactive planner or the tour's own online
/// section is refused), or Internal with result.failed_check.
PipelineStatus runOnlineExperiment(const OnlineExperimentOptions& options, OnlineExperiment& result, Diagnostics& diag);

}  // namespace tourgen
