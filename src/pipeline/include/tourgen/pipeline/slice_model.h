#pragma once
// A model sliced into its walk and sight layouts (tourgen slice): loaded, sliced, and the
// layouts' files (walk/sight .pgm and .yaml, layout.json, obstacles.json) and map.svg/png
// written into a staged output folder that appears only when all of it is written. Prints
// nothing.
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/layout/layout.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/scene/load.h"

namespace tourgen {

struct SlicedModel {
  std::optional<Layout> layout;
  double load_s = 0;  ///< loading the model [s] (the layout holds its own stages' times)
};

/// Slices `model` into the folder `out` (checked before the model is loaded: no input may
/// be in it). BadInput with one error in `diag` (the folder, the model, a layout that
/// cannot be made, a file that cannot be written); the warnings stay in `diag`.
PipelineStatus sliceModel(const std::string& model, const LoadOptions& load, const LayoutOptions& options,
                          const std::string& out, SlicedModel& result, Diagnostics& diag);

}  // namespace tourgen
