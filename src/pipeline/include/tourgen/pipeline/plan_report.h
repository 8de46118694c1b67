#pragma once
// report.json's figures of a planned tour (the keys are documented in docs/planning.md): what
// was read and planned, the guide's walk, the camera's search, smoothing and motion, the
// boxes that appear, the on-line commands, the export, the map's tiles, and the stage times.
#include <nlohmann/json.hpp>

#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

/// The stages of planTour and writePlanFiles in the order they run: report.json's
/// "stage_times_s" holds each (0 when it did not run, such as "load" for a kept world).
inline constexpr const char* kPlanStages[] = {"load", "layout", "guide", "distance_map", "camera", "checks", "files", "map"};

/// The stages of run after the plan's (run_tour.h), in the order they run: drawing, writing
/// and encoding the frames, then finishing tour.mp4 and writing frames.csv.
inline constexpr const char* kRenderStages[] = {"render", "encode_finish"};

/// The plan's figures, once writePlanFiles has written its files. The command adds its own
/// ("stage_times_s" "total", a render's figures).
nlohmann::json planReport(const PlannedTour& t);

/// Adds kRenderStages' times to `report`'s "stage_times_s", and "total": the time since
/// t.t_all, when the command began.
void addRenderStageTimes(const PlannedTour& t, nlohmann::json& report);

}  // namespace tourgen
