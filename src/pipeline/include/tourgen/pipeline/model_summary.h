#pragma once
// What a model file holds (tourgen inspect): the scene as the loader found it, timed, and
// its summary as one JSON object. Prints nothing.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/scene/load.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

struct ModelInspection {
  std::optional<Scene> scene;
  double load_s = 0;  ///< loading it [s]
};

/// Loads `path` with `options`, timed. BadInput with one error in `diag` when it cannot be
/// loaded; the loader's warnings stay in `diag`. A model of no triangles is no error here
/// (LoadOptions::allow_empty): its scene is empty and a warning says that plan, render and
/// run refuse it.
PipelineStatus inspectModel(const std::string& path, const LoadOptions& options, ModelInspection& result, Diagnostics& diag);

/// tourgen inspect --json's object: file, format, triangle, object and material counts,
/// bounds [m] (null when it has no triangles), viewpoints, lights, background, the
/// warnings of `diag`, load_time_s.
nlohmann::json modelSummaryJson(const Scene& scene, const Diagnostics& diag, double load_s);

}  // namespace tourgen
