#pragma once
// tourgen bench horizon (issue 19): the receding-horizon camera measured against the paper's
// §6 claim; see bench_horizon.cpp for what it runs and prints.
#include <string>
#include <vector>

namespace tourgen::cli {

/// Runs the benchmark on each tour with `walks` seeded perturbed walks (seeds 1..walks);
/// prints a table, or one JSON object. The exit status of the first tour that cannot be
/// planned, else 0.
int runBenchHorizon(const std::vector<std::string>& tours, int walks, bool json);

}  // namespace tourgen::cli
