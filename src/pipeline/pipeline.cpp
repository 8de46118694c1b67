// The planning pipeline shared by plan, render, run and bench (see pipeline.h): reading the
// tour and resetting a plan; the walk is plan_walk.cpp's, the camera plan_camera.cpp's, the
// files plan_files.cpp's and report.json plan_report.cpp's.
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

PipelineStatus readTour(const std::string& path, PlannedTour& t) {
  t.tour_path = path;
  t.t_all = std::chrono::steady_clock::now();
  Diagnostics& diag = t.diag;
  t.tour = readTourFile(path, diag);
  std::optional<Tour>& tour = t.tour;
  if (!tour) {
    if (!diag.hasErrors()) diag.error(path, 0, "the tour could not be read");
    return PipelineStatus::BadInput;
  }
  t.inputs = {path, tour->model};
  return PipelineStatus::Ok;
}

void keepWorldOnly(PlannedTour& t) {
  t.tour_path.clear(), t.inputs.clear(), t.diag = Diagnostics{};
  t.tour.reset();
  t.gp = GuideParams{}, t.walk = GuidePlan{}, t.target.clear(), t.op = ObserverParams{};
  t.planner.clear(), t.recorded_guide.clear(), t.receding = RecedingStats{};
  t.edits.clear(), t.walk_after.clear(), t.sight_after.clear(), t.dm_after.clear(), t.sight_index_after.clear();
  t.known_targets.clear();
  t.embed_model = false;
  t.sight.reset(), t.columns.reset(), t.triangles.reset(), t.audit3d = Audit3dFigures{};
  t.camera_as_executed = CameraPlan{}, t.smoothed = false, t.smoothing = SmoothingReport{}, t.camera_before_smoothing = CameraPlan{};
  t.motion_before_smoothing = t.motion = CameraMotion{};
  t.online_mode.clear(), t.online_source.clear(), t.camera_as_planned = CameraPlan{}, t.online_rows.clear();
  t.online_counts = OnlineCounts{};
  t.stage_times.clear();
  t.exported = PlannedTour::ExportFigures{}, t.map_tiles.clear(), t.map_tile_areas.clear();
}

PipelineStatus planTour(const PipelineOptions& options, PlannedTour& t) {
  const PipelineStatus walked = planWalk(t);
  return walked == PipelineStatus::Ok ? planCameraOf(options, t) : walked;
}

}  // namespace tourgen
