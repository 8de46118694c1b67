#pragma once
// tourgen bench horizon: the receding-horizon camera measured against the paper's §6 claim
// (tourgen/experiments/horizon_experiment.h).
#include <string>
#include <vector>

namespace tourgen::cli {

/// Runs the experiment on each tour with `walks` seeded perturbed walks (seeds 1..walks);
/// prints a table per tour as it is done, or one JSON object at the end. The exit status
/// of the first tour that cannot be planned, else 0.
int runBenchHorizon(const std::vector<std::string>& tours, int walks, bool json);

}  // namespace tourgen::cli
