#pragma once
// The paper's experiment (§5.2) on a scenario tour (tours/paper-scenario.yaml), with the two
// weight sets of its Figure 3: best-first with and without the distance map, optimal and
// reactive, each timed (medians), audited and smoothed as `tourgen plan` smooths, beside the
// paper's own figures. `tourgen bench paper` prints what this returns. A library: figures as
// data and Figure 3 as maps, nothing printed.
#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

struct PaperExperimentOptions {
  std::string tour = "tours/paper-scenario.yaml";
  int runs = 9;          ///< runs per median [1, 1000]
  std::string maps;      ///< a folder for Figure 3 as SVG and PNG, staged like plan's ("": none)
  std::string f4;        ///< equation (1)'s f4: "paper", "world", or "" for the tour's camera.f4
  bool smoothing = true; ///< the maps draw the smoothed paths (false: the planners' own)
};

/// Runs the experiment: Ok with every figure in `figures` (bench paper --json's object:
/// scenario, paper, distance_map, and per weight set the results; times in seconds), else
/// the status with one error in `diag` (the tour's, the model's or the maps folder's).
PipelineStatus runPaperExperiment(const PaperExperimentOptions& options, nlohmann::json& figures, Diagnostics& diag);

}  // namespace tourgen
