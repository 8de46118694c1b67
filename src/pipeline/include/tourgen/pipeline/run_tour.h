#pragma once
// The output of render and run once the tour is planned: a render part's frames and its
// files in a folder opened in place (shards share it), or a whole run's frames, tour.mp4,
// frames.csv and report.json in the staged folder of the plan's files. The render stages'
// wall times go into PlannedTour::stage_times (kRenderStages). Prints nothing.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/base/output_folder.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/render_frames.h"
#include "tourgen/video/encoder.h"  // quietVideoLibraries, for the commands

namespace tourgen {

/// What a render part or a run wrote.
struct TourRender {
  RenderResult result;
  std::string frames_dir;  ///< OUT/frames
  nlohmann::json report;   ///< the part's .json (renderReport with "tour"); a run's report.json
  Diagnostics render_diag;  ///< the renderer's warnings, and its error when rendering failed
};

/// render --camera: an earlier plan's guide samples and duration (`walk`, moved from) and
/// camera steps (`cam`) in place of t's, after planTour (the layouts and the sight index
/// stay this model's); the frames keep those poses (rs.keep_given_poses).
void useEarlierPlan(GuidePlan& walk, CameraPlan& cam, PlannedTour& t, RenderSettings& rs);

/// render TOUR: frames [first, last) of the tour's `frames` into `out`/frames, in place
/// (`out` must be tourgen's, openOutputInPlace), then the part's files part_A_B.csv and
/// .json, frames.csv when the part is the whole tour, and part_A_B.done last.
/// `progress(done, total)` after every frame. BadInput or Internal with one error in
/// `r.render_diag` (rendering) or in `t.diag` (the folder and the files).
PipelineStatus renderTourPart(PlannedTour& t, const RenderSettings& rs, int frames, int first, int last,
                              const std::string& out, const std::function<void(int done, int total)>& progress,
                              TourRender& r);

/// run TOUR, after the plan's files went into `folder` (named `out`) and `plan_report`
/// holds planReport: every frame into frames/, encoded into tour.mp4 on the way,
/// frames.csv, report.json (the plan's figures, "render" and the render stage times), and
/// the folder committed. Errors as renderTourPart's.
PipelineStatus runTourOutput(PlannedTour& t, const RenderSettings& rs, OutputFolder& folder, const std::string& out,
                             nlohmann::json plan_report, const std::function<void(int done, int total)>& progress,
                             TourRender& r);

}  // namespace tourgen
