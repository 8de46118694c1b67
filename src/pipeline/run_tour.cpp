// The output of render and run once the tour is planned (see run_tour.h).
#include "tourgen/pipeline/run_tour.h"

#include <cstdio>
#include <filesystem>

#include "tourgen/base/json_text.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/base/stage_timer.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/plan_report.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// Writes `bytes` to `path` through a unique temporary renamed over it (safe_write.h): a
/// link planted at `path` in a shared folder is replaced, never followed. False with an
/// error in `diag`.
bool writeOutputFile(const std::string& path, std::string_view bytes, Diagnostics& diag) {
  std::string why;
  if (writeFileAtomically(path, bytes, why)) return true;
  diag.error(path, 0, why + "; is the disk full or the folder read-only?");
  return false;
}

}  // namespace

void useEarlierPlan(GuidePlan& walk, CameraPlan& cam, PlannedTour& t, RenderSettings& rs) {
  t.walk.samples = std::move(walk.samples);
  t.walk.sample_path_s_m.clear(), t.walk.waits.clear();
  t.walk.duration_s = walk.duration_s;
  t.camera_as_executed.steps = std::move(cam.steps);
  rs.keep_given_poses = true;
}

PipelineStatus renderTourPart(PlannedTour& t, const RenderSettings& rs, int frames, int first, int last,
                              const std::string& out, const std::function<void(int done, int total)>& progress,
                              TourRender& r) {
  // Frames go into the folder in place (shards share it): it must be tourgen's.
  if (!openOutputInPlace(out, t.inputs, t.diag)) return PipelineStatus::BadInput;
  r.frames_dir = out + "/frames";
  std::error_code ec;
  fs::create_directories(r.frames_dir, ec);
  if (ec) {
    t.diag.error(out, 0, "cannot create the frames folder: " + ec.message());
    return PipelineStatus::BadInput;
  }
  // This part's marker goes only when all its frames are written.
  char part[64];
  std::snprintf(part, sizeof part, "part_%06d_%06d", first, last);
  fs::remove(r.frames_dir + "/" + part + ".done", ec);
  PipelineStatus rendered;
  {
    const ScopedStageTimer timer(t.stage_times, "render");
    rendered = renderFrames(t, rs, first, last, r.frames_dir, nullptr, progress, r.result, r.render_diag);
  }
  if (rendered != PipelineStatus::Ok) return rendered;
  r.report = renderReport(rs, frames, first, last, r.result);
  r.report["tour"] = t.tour_path;
  const std::string stem = r.frames_dir + "/" + part;
  if (!writeOutputFile(stem + ".csv", r.result.csv, t.diag) ||
      !writeOutputFile(stem + ".json", jsonText(r.report, 1) + "\n", t.diag) ||
      (first == 0 && last == frames &&
       !writeOutputFile(out + "/frames.csv", kFramesCsvHeader + r.result.csv, t.diag)) ||
      !writeOutputFile(stem + ".done", "done\n", t.diag))
    return PipelineStatus::BadInput;
  return PipelineStatus::Ok;
}

PipelineStatus runTourOutput(PlannedTour& t, const RenderSettings& rs, OutputFolder& folder, const std::string& out,
                             nlohmann::json plan_report, const std::function<void(int done, int total)>& progress,
                             TourRender& r) {
  const int frames = frameCount(t.walk, rs.fps);
  r.report = std::move(plan_report);
  r.frames_dir = folder.file("frames");
  std::string why;
  std::error_code ec;
  fs::create_directories(r.frames_dir, ec);
  VideoEncoder video;
  AtomicFile mp4;  // renamed into place when finished
  if (ec || !mp4.open(folder.file("tour.mp4"), why) ||
      !video.openAt(mp4.procPath().empty() ? mp4.tempPath() : mp4.procPath(), folder.file("tour.mp4"), rs.width, rs.height,
                    rs.fps, why)) {
    t.diag.error(out, 0, ec ? "cannot create the frames folder: " + ec.message() : "cannot start the video: " + why);
    return PipelineStatus::BadInput;
  }
  PipelineStatus rendered;
  {
    const ScopedStageTimer timer(t.stage_times, "render");
    rendered = renderFrames(t, rs, 0, frames, r.frames_dir, &video, progress, r.result, r.render_diag);
  }
  if (rendered != PipelineStatus::Ok) return rendered;
  {
    const ScopedStageTimer timer(t.stage_times, "encode_finish");
    if (!video.finish(why) || !mp4.commit(why)) {
      t.diag.error(out, 0, "cannot finish the video: " + why);
      return PipelineStatus::BadInput;
    }
    if (!writeOutputFile(folder.file("frames.csv"), kFramesCsvHeader + r.result.csv, t.diag))
      return PipelineStatus::BadInput;
  }
  r.report["render"] = renderReport(rs, frames, 0, frames, r.result);
  addRenderStageTimes(t, r.report);
  if (!writeOutputFile(folder.file("report.json"), jsonText(r.report, 1) + "\n", t.diag) || !folder.commit(t.diag))
    return PipelineStatus::BadInput;
  return PipelineStatus::Ok;
}

}  // namespace tourgen
