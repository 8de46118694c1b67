#pragma once
// On-line modification in the pipeline (paper §3.3, Figure 5; tourgen/observer/executor.h):
// the tour's commands (online.commands windows, or a recorded drag from --commands
// FILE.csv) are executed on the found plan one time step at a time; the executed camera
// replaces the plan (camera.csv, the frames and the VRML/X3D export follow it), the plan is
// kept (camera_planned.csv), and every step is logged (online.csv).
#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

/// Whether the tour asks for on-line execution: online.mode other than none, online.commands,
/// or a commands file.
bool wantsOnline(const Tour& tour, const PipelineOptions& options);

/// Executes the commands on t.camera_as_executed (found and audited): t.camera_as_planned gets the plan, t.camera_as_executed
/// the executed path (audited again), t.online_* the log. BadInput with one error for a bad
/// commands file or a command past the tour's end, or for the reactive planner; Internal
/// when the executed path fails the exact audit (a bug of ours).
PipelineStatus runOnline(const PipelineOptions& options, PlannedTour& t);

/// online.csv: t,dl,dalpha,accepted,reason,visited,microseconds,figure5_visited,figure5_microseconds
/// (with camera height levels t,dl,dalpha,dh,accepted,…)
/// (one row per execution step; visited and microseconds the mode's own, figure5_* the
/// viability mode's comparison with Figure 5, empty where none ran). False with the reason
/// in `why`.
bool writeOnlineCsv(const PlannedTour& t, const std::string& path, std::string& why);

/// report.json's "online": the mode, commands, accepted / refused by reason, the mode's own
/// visited and microseconds per step; in viability mode also "figure5_comparison", the same
/// figures of the comparison with Figure 5 (not the mode's).
nlohmann::json onlineReport(const PlannedTour& t);

}  // namespace tourgen
