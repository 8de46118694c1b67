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

/// frames.csv's header, the one statement of its columns: the frame's number, its time [s],
/// the share of the guide's pixels the ID pass sees, the camera's height above the floor [m]
/// (the frame pose drawn), and 1 when both lines of sight from that camera to the guide's
/// chest and head are clear against the model's triangles by the exact audit
/// (frameSeesGuide3d, audit3d_plan.h), else 0. Render parts' .csv files hold the rows alone.
inline constexpr const char* kFramesCsvHeader = "frame,t,visible_fraction,camera_h,sight_exact\n";
/// The columns a frames.csv row has (the header's).
inline constexpr int kFramesCsvColumns = 5;

struct RenderResult {
  int frames = 0, snapped = 0, illegal = 0, below_half = 0;
  int sight_blocked = 0;  ///< frames whose sight_exact is 0
  double min_visible = 1, sum_visible = 0, seconds = 0;
  double sight_audit_s = 0;  ///< building the exact audit (when the plan has none) and its checks
  std::string csv;  ///< frames.csv rows (kFramesCsvHeader's columns, no header)
};

/// objects.json's content for a Scene: each object's ID value, name, unique key, box and
/// hashes of its shape and materials (tourgen/imagediff/object_ids.h). Objects past the
/// last value share one entry.
IdObjects idObjectsOf(const Scene& scene);

/// "frame_%06d.png".
std::string frameName(int frame);

/// What rendering frames with `rs` holds at once [bytes], before any renderer exists: each
/// renderer's multisampled colour and depth (width x height x samples x 8) and its resolved
/// RGBA (x 4), times the renderers alive at once (one per scene copy: 1 + the online edits,
/// each kept to the end), plus the frames in flight (the PNG writer's queue of 4, the one
/// it writes and the one drawn: 6 x width x height x 3, + 4 per pixel for --ids' two
/// 16-bit images).
double renderMemoryBytes(const RenderSettings& rs, std::size_t online_edits);

/// Renders frames [first, last) of `t` into `frames_dir` (which must exist), feeding
/// `video` too when given; `progress(done, total)` after every frame. Renderer warnings
/// (a texture that cannot be read, ...) go into `diag` as warnings.
/// sight_exact is decided against the triangles of the scene each frame draws: the plan's
/// own exact audit (t.triangles, camera.height levels) for the model, else an audit built
/// here of the triangles within the frames' heights (eyes, chest and head: one slab, so a
/// 2D tour keeps only the band's triangles), one per scene copy with online.edits' boxes.
/// BadInput (a render.avatar that cannot be loaded, a full disk, renderMemoryBytes or the
/// exact audit beyond the memory budget: checked before any renderer is made) or Internal
/// (no GL context, or a camera step without a planned height: cameraHeightsError) with one
/// error in `diag`.
PipelineStatus renderFrames(const PlannedTour& t, const RenderSettings& rs, int first, int last,
                            const std::string& frames_dir, VideoEncoder* video,
                            const std::function<void(int done, int total)>& progress, RenderResult& result,
                            Diagnostics& diag);

/// report.json's "render" object for a part [first, last) of `total` frames.
nlohmann::json renderReport(const RenderSettings& rs, int total, int first, int last, const RenderResult& r);

/// What is wrong with a render part's report as encode reads it back ("" when nothing):
/// frames_total a whole number 1 .. 10^9, size [W, H] whole numbers 1 .. 8192, fps (when
/// there) a number 1 .. 240; any other JSON (discarded by the parser, not an object) is
/// named as such. When "", encode's reads (info["size"][0] as int, ...) cannot throw.
/// Every renderReport of valid settings passes.
std::string renderPartReportError(const nlohmann::json& info);

}  // namespace tourgen
