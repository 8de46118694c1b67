#pragma once
// The frames of a planned tour (render, run): every frame's pose (frame_poses.h), the
// scene and the guide drawn off-screen (tourgen::renderer), written as PNG files on a
// worker thread and optionally fed to the video encoder. Prints nothing: progress goes
// to a callback, problems into a Diagnostics.
// Not thread-safe: one GL context per call, on the calling thread.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/imagediff/object_ids.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/video/encoder.h"

namespace tourgen {

struct RenderSettings {
  int width = 1280, height = 720, samples = 4;
  double fps = 30;
  bool keep_given_poses = false;  ///< render --camera: FramePoseParams::keep_given_poses
  bool ids = false;  ///< render --ids: ID and edge images beside each frame, objects.json (object_ids.h)
};

struct RenderResult {
  int frames = 0, snapped = 0, illegal = 0, below_half = 0;
  double min_visible = 1, sum_visible = 0, seconds = 0;
  std::string csv;  ///< frames.csv rows (frame,t,visible_fraction)
};

/// objects.json's content for a Scene: each object's ID value, name, unique key, box and
/// hashes of its shape and materials (tourgen/imagediff/object_ids.h). Objects past the
/// last value share one entry.
IdObjects idObjectsOf(const Scene& scene);

/// "frame_%06d.png".
std::string frameName(int frame);

/// Renders frames [first, last) of `t` into `frames_dir` (which must exist), feeding
/// `video` too when given; `progress(done, total)` after every frame. Renderer warnings
/// (a texture that cannot be read, ...) go into `diag` as warnings.
/// BadInput (a render.avatar that cannot be loaded, a full disk) or Internal (no GL
/// context) with one error in `diag`.
PipelineStatus renderFrames(const PlannedTour& t, const RenderSettings& rs, int first, int last,
                            const std::string& frames_dir, VideoEncoder* video,
                            const std::function<void(int done, int total)>& progress, RenderResult& result,
                            Diagnostics& diag);

/// report.json's "render" object for a part [first, last) of `total` frames.
nlohmann::json renderReport(const RenderSettings& rs, int total, int first, int last, const RenderResult& r);

}  // namespace tourgen
