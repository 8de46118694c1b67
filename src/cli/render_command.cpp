// tourgen render / run / encode: frames of a planned tour (OSMesa), the MP4 (FFmpeg).
//   render TOUR  plans, then writes frames/frame_%06d.png (all, a range, or a shard) with
//                frames.csv and a marker per finished part;
//   run TOUR     plans, writes the plan's files, renders every frame and encodes tour.mp4,
//                all in one folder that appears only when everything is done
//                (tourgen/pipeline/run_tour.h);
//   encode DIR   assembles the frames of finished render parts (shards) into DIR/tour.mp4
//                (tourgen/pipeline/encode_frames.h).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/timing.h"
#include "tourgen/pipeline/encode_frames.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/plan_csv.h"
#include "tourgen/pipeline/render_frames.h"
#include "tourgen/pipeline/run_tour.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen::cli {
namespace {

struct RenderOptions {
  std::string tour;
  PipelineOptions req;
  std::string out;
  std::string size;    ///< "WxH", overrides the tour's
  double fps = 0;      ///< overrides the tour's
  int samples = 0;     ///< overrides the tour's
  std::string frames;  ///< "A:B" (B exclusive)
  std::string shard;   ///< "I/N", 0-based
  std::string camera;  ///< render --camera DIR: an earlier plan's guide.csv and camera.csv
  bool ids = false;    ///< an object-ID image beside each frame, objects.json once
  bool quiet = false;
};

/// Frames/s and ETA on stderr: a bar redrawn in place on a terminal, else a line every
/// few seconds; nothing when quiet.
class Progress {
 public:
  Progress(int total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(2) != 0) {}
  void update(int done) {
    if (quiet_) return;
    const double t = secondsSince(t0_);
    if (done < total_ && t - last_ < (tty_ ? 0.2 : 5.0)) return;
    last_ = t;
    const double fps = t > 0 ? done / t : 0, eta = fps > 0 ? (total_ - done) / fps : 0;
    char line[160];
    if (tty_) {
      const int width = 30, fill = total_ > 0 ? width * done / total_ : width;
      std::snprintf(line, sizeof line, "\r[%-*s] %d/%d frames  %.1f frames/s  ETA %d:%02d ", width,
                    std::string(fill, '=').c_str(), done, total_, fps, static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
      std::fputs(line, stderr);
      if (done >= total_) std::fputs("\n", stderr);
    } else {
      std::snprintf(line, sizeof line, "render: %d/%d frames, %.1f frames/s, ETA %d:%02d\n", done, total_, fps,
                    static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
      std::fputs(line, stderr);
    }
  }

 private:
  int total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double last_ = -1e9;
};

/// The renderer's warnings on stderr as they are (a texture that cannot be read, ...).
void printRenderWarnings(const Diagnostics& diag) {
  for (const Diagnostic& d : diag.warnings()) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
}

/// The settings from the tour and the options; false with a message for bad options.
bool renderSettings(const RenderOptions& o, const Tour& tour, RenderSettings& s, Diagnostics& diag) {
  s.width = tour.render.width_px, s.height = tour.render.height_px, s.samples = tour.render.samples, s.fps = tour.render.fps;
  if (!o.size.empty()) {
    int w = 0, h = 0;
    if (!parseWholePair(o.size, 'x', w, h) || w < 1 || h < 1 || w > 8192 || h > 8192) {
      diag.error("--size", 0, "must be WIDTHxHEIGHT in whole pixels, each 1..8192 (got " + quoteUserText(o.size) + ")");
      return false;
    }
    s.width = w, s.height = h;
  }
  if (o.fps > 0) s.fps = o.fps;
  if (o.samples > 0) s.samples = o.samples;
  s.ids = o.ids;
  // The frame buffers against the memory budget before the tour is planned (renderFrames
  // checks it again before it makes a renderer): the field to change named.
  std::string why;
  if (!fitsMemoryBudget(renderMemoryBytes(s, tour.online_edits.size()), why)) {
    const std::string size = std::to_string(s.width) + " x " + std::to_string(s.height);
    const std::string fields = std::string(o.size.empty() ? "render.size" : "--size") + " smaller or " +
                               (o.samples > 0 ? "--samples" : "render.samples") + " fewer";
    diag.error(o.size.empty() && o.samples <= 0 ? tour.file : (o.size.empty() ? "--samples" : "--size"),
               o.size.empty() && o.samples <= 0 ? tour.render.line : 0,
               "rendering " + size + " frames with " + std::to_string(s.samples) + " samples" +
                   (tour.online_edits.empty() ? "" : " (" + std::to_string(tour.online_edits.size() + 1) + " renderers: one per online edit and the model)") +
                   " " + why + "; make " + fields);
    return false;
  }
  return true;
}

/// The frame range of this run: all, --frames A:B or --shard I/N. False with a message.
bool frameRange(const RenderOptions& o, int total, int& first, int& last, Diagnostics& diag) {
  first = 0, last = total;
  if (!o.frames.empty()) {
    int a = 0, b = 0;
    if (!parseWholePair(o.frames, ':', a, b) || b <= a || b > total) {
      diag.error("--frames", 0, "must be A:B with 0 <= A < B <= " + std::to_string(total) + " (this tour has " +
                                    std::to_string(total) + " frames; got " + quoteUserText(o.frames) + ")");
      return false;
    }
    first = a, last = b;
  }
  if (!o.shard.empty()) {
    int i = 0, n = 0;
    if (!parseWholePair(o.shard, '/', i, n) || n < 1 || i >= n || n > total) {
      diag.error("--shard", 0, "must be I/N with 0 <= I < N <= " + std::to_string(total) + " (got " + quoteUserText(o.shard) + ")");
      return false;
    }
    first = static_cast<int>(static_cast<long>(total) * i / n), last = static_cast<int>(static_cast<long>(total) * (i + 1) / n);
  }
  return true;
}

/// render and run up to planning: the tour read and checked, the output folder `out` it may
/// write, the frame settings and the planner's options (beta's limit from the frame
/// rendered). 0, or the exit status after printing the message.
int startRender(const RenderOptions& o, PlannedTour& t, std::string& out, RenderSettings& rs, PipelineOptions& req) {
  quietVideoLibraries();
  if (const int status = exitStatusOf(readTour(o.tour, t), t.diag)) return status;
  if (!o.req.commands_file.empty()) t.inputs.push_back(o.req.commands_file);
  if (!o.req.guide_file.empty()) t.inputs.push_back(o.req.guide_file), t.recorded_guide = o.req.guide_file;
  if (!checkTourWork(*t.tour, o.req.planner, !o.req.guide_file.empty(), t.diag)) {  // before the model is loaded
    printError(t.diag, "");
    return kExitBadInput;
  }
  out = o.out.empty() ? "output/" + t.tour->name : o.out;
  if (const int status = checkOutput(t, out)) return status;
  if (!renderSettings(o, *t.tour, rs, t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  req = o.req;
  req.frame_width_px = rs.width, req.frame_height_px = rs.height, req.frames_per_s = rs.fps;
  return kExitOk;
}

int runRender(const RenderOptions& o) {
  PlannedTour t;
  std::string out;
  RenderSettings rs;
  PipelineOptions req;
  if (const int status = startRender(o, t, out, rs, req)) return status;
  // --camera: the same guide and camera as an earlier plan, on this (perhaps changed)
  // model. Read (and matched to the tour's time step) before planning; the layouts and the
  // sight index still come from planning this model.
  GuidePlan given_walk;
  CameraPlan given_cam;
  if (!o.camera.empty() && !readPlanCsv(o.camera, t.tour->time_step_s, given_walk, given_cam, t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (const int status = exitStatusOf(planTour(req, t), t.diag)) return status;
  if (!o.camera.empty()) useEarlierPlan(given_walk, given_cam, t, rs);
  const int frames = frameCount(t.walk, rs.fps);
  int first, last;
  if (!frameRange(o, frames, first, last, t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  Progress progress(last - first, o.quiet);
  TourRender r;
  const PipelineStatus rendered =
      renderTourPart(t, rs, frames, first, last, out, [&](int done, int) { progress.update(done); }, r);
  printRenderWarnings(r.render_diag);
  if (const int status = exitStatusOf(rendered, r.render_diag.firstError() ? r.render_diag : t.diag)) return status;
  if (!o.quiet)
    std::printf("%s -> %s/ frames %d..%d of %d at %dx%d, %.1f frames/s; guide visible %.0f %% of its pixels on average "
                "(min %.0f %%), %d frames below half\n",
                t.tour_path.c_str(), r.frames_dir.c_str(), first, last - 1, frames, rs.width, rs.height,
                r.result.seconds > 0 ? r.result.frames / r.result.seconds : 0.0,
                100 * r.report["guide_visible_fraction"]["mean"].get<double>(),
                100 * r.report["guide_visible_fraction"]["min"].get<double>(), r.result.below_half);
  return kExitOk;
}

int runRun(const RenderOptions& o) {
  PlannedTour t;
  std::string out;
  RenderSettings rs;
  PipelineOptions req;
  if (const int status = startRender(o, t, out, rs, req)) return status;
  if (const int status = exitStatusOf(planTour(req, t), t.diag)) return status;
  OutputFolder folder;
  nlohmann::json report;
  if (const int status = beginPlanOutput(t, out, folder, report)) return status;
  Progress progress(frameCount(t.walk, rs.fps), o.quiet);
  TourRender r;
  const PipelineStatus done =
      runTourOutput(t, rs, folder, out, std::move(report), [&](int n, int) { progress.update(n); }, r);
  printRenderWarnings(r.render_diag);
  if (const int status = exitStatusOf(done, r.render_diag.firstError() ? r.render_diag : t.diag)) return status;
  printPlanSummary(planSummary(t), out);
  std::printf("  render       %d frames at %dx%d, %.1f frames/s (with PNG and H.264), guide visible %.0f %% of its "
              "pixels on average (min %.0f %%), %d below half, %d snapped poses, %d without a legal pose\n",
              r.result.frames, rs.width, rs.height, r.result.seconds > 0 ? r.result.frames / r.result.seconds : 0.0,
              100 * r.report["render"]["guide_visible_fraction"]["mean"].get<double>(),
              100 * r.report["render"]["guide_visible_fraction"]["min"].get<double>(), r.result.below_half,
              r.result.snapped, r.result.illegal);
  std::printf("  video        %s/tour.mp4\n", out.c_str());
  return kExitOk;
}

struct EncodeOptions {
  std::string dir;
  double fps = 0;
  bool quiet = false;
};

int runEncode(const EncodeOptions& o) {
  quietVideoLibraries();
  Diagnostics diag;
  std::unique_ptr<Progress> progress;
  auto update = [&](int done, int total) {
    if (done == 0) progress = std::make_unique<Progress>(total, o.quiet);
    else progress->update(done);
  };
  EncodedVideo v;
  if (const int status = exitStatusOf(encodeFrames(o.dir, o.fps, update, v, diag), diag)) return status;
  if (!o.quiet)
    std::printf("%s -> %s (%d frames at %dx%d, %.0f fps)\n", v.frames_dir.c_str(), v.mp4.c_str(), v.frames, v.width, v.height,
                v.fps);
  return kExitOk;
}

CLI::Option* addRenderOptions(CLI::App* cmd, RenderOptions& o) {
  cmd->add_option("TOUR", o.tour, "Tour file (YAML, see tours/README.md)")->required();
  cmd->add_option("--out", o.out, "Output folder (default output/<tour name>)");
  cmd->add_option("--size", o.size, "Frame size WIDTHxHEIGHT, overriding render.size");
  cmd->add_option("--fps", o.fps, "Frames per second, overriding render.fps")->check(finiteIn(1.0, 240.0));
  cmd->add_option("--samples", o.samples, "Multisampling 1, 2, 4 or 8, overriding render.samples")
      ->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_option("--planner", o.req.planner, "Camera planner, overriding the tour's")
      ->check(CLI::IsMember({"best-first", "optimal", "reactive", "receding"}));
  cmd->add_flag("--quiet", o.quiet, "No progress on stderr");
  cmd->add_flag("--ids", o.ids,
                "Also write an object-ID image beside each frame (frame_%06d.ids.png: 16-bit grey, 0 background, "
                "one value per model object, 65535 the guide) and frames/objects.json naming the values, so that "
                "tourgen diff can name the objects that changed");
  cmd->add_option("--commands", o.req.commands_file,
                  "A recorded drag to execute on the plan (CSV rows t,dl,dalpha), with the tour's online.mode "
                  "(safe-path when none is given)");
  cmd->add_flag("--embed-model", o.req.embed_model, "run: the model's triangles in tour.wrl/tour.x3d instead of an Inline");
  cmd->add_option("--guide", o.req.guide_file,
                  "The guide's real motion, recorded (a CSV in guide.csv's format: t,x,y,z,heading), instead of "
                  "the planned walk");
  return cmd->add_flag("--smoothing,!--no-smoothing", o.req.smoothing,
                       "Smooth the camera's path (default, as the tour's camera.smoothing says); --no-smoothing "
                       "renders the planner's steps as they are");
}

}  // namespace

Run addRenderCommand(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Plan a tour and render its frames (PNG) off-screen");
  CLI::Option* smoothing = addRenderOptions(cmd, *opts);
  cmd->add_option("--camera", opts->camera,
                  "Render the guide and camera of an earlier plan (DIR/guide.csv, DIR/camera.csv) instead of this "
                  "plan's, so that a changed model can be compared frame by frame (tourgen diff)");
  auto frames = cmd->add_option("--frames", opts->frames, "Only frames A:B (B exclusive)");
  cmd->add_option("--shard", opts->shard, "Only shard I of N (0-based): frames I*F/N .. (I+1)*F/N")->excludes(frames);
  cmd->footer(
      "Writes DIR/frames/frame_%06d.png, and per part (all frames, a range or a shard) a .csv of\n"
      "frame,t,visible_fraction,camera_h,sight_exact, a .json summary and a .done marker once\n"
      "every frame of it is written; a whole run also writes DIR/frames.csv. `tourgen encode DIR`\n"
      "makes the MP4 (parts an older tourgen rendered, 3 columns, must be rendered again).\n\n"
      "Examples:\n"
      "  tourgen render tours/factory-demo.yaml --size 640x360\n"
      "  tourgen render tours/factory-demo.yaml --shard 0/3 --out /tmp/demo   (and 1/3, 2/3)\n"
      "  tourgen encode /tmp/demo");
  return [opts, smoothing] {
    if (!givenAtMostOnce(smoothing, "--smoothing", "--no-smoothing")) return static_cast<int>(kExitBadInput);
    return runRender(*opts);
  };
}

Run addRunCommand(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Plan, export and render a tour, and encode tour.mp4");
  CLI::Option* smoothing = addRenderOptions(cmd, *opts);
  cmd->footer(
      "Writes everything `tourgen plan` writes, frames/frame_%06d.png, frames.csv and tour.mp4\n"
      "(H.264, yuv420p) into one folder that appears only when all of it is done.\n\n"
      "Examples:\n"
      "  tourgen run tours/factory-demo.yaml\n"
      "  tourgen run tours/factory-demo.yaml --size 640x360 --fps 25 --out /tmp/demo");
  return [opts, smoothing] {
    if (!givenAtMostOnce(smoothing, "--smoothing", "--no-smoothing")) return static_cast<int>(kExitBadInput);
    return runRun(*opts);
  };
}

Run addEncodeCommand(CLI::App& app) {
  auto opts = std::make_shared<EncodeOptions>();
  CLI::App* cmd = app.add_subcommand("encode", "Encode the frames rendered into DIR (all shards) as DIR/tour.mp4");
  cmd->add_option("DIR", opts->dir, "The render output folder (holding frames/)")->required();
  cmd->add_option("--fps", opts->fps, "Frames per second (default: the render's)")->check(finiteIn(1.0, 240.0));
  cmd->add_flag("--quiet", opts->quiet, "No progress on stderr");
  return [opts] { return runEncode(*opts); };
}

}  // namespace tourgen::cli
