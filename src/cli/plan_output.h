#pragma once
// The command line's side of the pipeline (tourgen/pipeline/pipeline.h): statuses as exit
// statuses with the one message printed, the staged output folder of a plan, and the
// summary lines on stdout.
#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/base/output_folder.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/plan_summary.h"

namespace tourgen::cli {

/// 0 for Ok; else prints the first error of `diag` and returns 2, 3 or 1.
int exitStatusOf(PipelineStatus status, const Diagnostics& diag);

/// Whether the run may write `out` (checkOutputTarget, the tour and the model as inputs):
/// 0, or 2 after printing the message. Before planning, so a refused folder costs nothing.
int checkOutput(PlannedTour& t, const std::string& out);

/// Starts the staged output folder `out` and writes the plan's files into it, and `report`
/// becomes report.json's plan figures (planReport): 0, or the exit status after printing
/// the message.
int beginPlanOutput(PlannedTour& t, const std::string& out, OutputFolder& folder, nlohmann::json& report);

/// The plan's summary lines on stdout, and its warnings.
void printPlanSummary(const PlanSummary& s, const std::string& out);

}  // namespace tourgen::cli
