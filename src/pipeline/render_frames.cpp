// The frames of a planned tour (see render_frames.h).
#include "tourgen/pipeline/render_frames.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "tourgen/base/timing.h"
#include "tourgen/base/units.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// PNG files written on a worker thread (at most `depth` frames waiting); the first
/// failure is kept and stops the writing.
class PngWriter {
 public:
  PngWriter() : worker_([this] { loop(); }) {}
  ~PngWriter() { finish(); }
  void push(std::string path, std::vector<uint8_t> rgb, int w, int h) {
    std::unique_lock<std::mutex> lock(m_);
    space_.wait(lock, [&] { return queue_.size() < 4 || !error_.empty(); });
    queue_.push_back({std::move(path), std::move(rgb), w, h});
    ready_.notify_one();
  }
  /// Waits for the queue; the first error, or empty.
  std::string finish() {
    {
      std::lock_guard<std::mutex> lock(m_);
      done_ = true;
      ready_.notify_one();
    }
    if (worker_.joinable()) worker_.join();
    return error_;
  }
  std::string error() {
    std::lock_guard<std::mutex> lock(m_);
    return error_;
  }

 private:
  struct Job {
    std::string path;
    std::vector<uint8_t> rgb;
    int w, h;
  };
  void loop() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(m_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        job = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_one();
        if (!error_.empty()) continue;
      }
      // Written beside, then renamed: a frame file is either whole or absent.
      std::string why;
      const std::string tmp = job.path + ".part";
      bool ok = writePng(tmp, job.rgb.data(), job.w, job.h, static_cast<std::size_t>(job.w) * 3, why);
      std::error_code ec;
      if (ok) fs::rename(tmp, job.path, ec);
      if (ok && ec) ok = false, why = "cannot rename " + tmp + ": " + ec.message();
      if (!ok) {
        std::lock_guard<std::mutex> lock(m_);
        if (error_.empty()) error_ = why;
        space_.notify_all();
      }
    }
  }
  std::mutex m_;
  std::condition_variable ready_, space_;
  std::deque<Job> queue_;
  bool done_ = false;
  std::string error_;
  std::thread worker_;
};

}  // namespace

std::string frameName(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", frame);
  return name;
}

PipelineStatus renderFrames(const PlannedTour& t, const RenderSettings& rs, int first, int last,
                            const std::string& frames_dir, VideoEncoder* video,
                            const std::function<void(int done, int total)>& progress, RenderResult& result,
                            Diagnostics& diag) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  // A model as the avatar (render.avatar), standing on its origin and facing -Z.
  std::optional<Scene> avatar_model;
  const std::string& avatar_file = t.tour->render.avatar;
  if (avatar_file != "builtin") {
    fs::path p(avatar_file);
    if (p.is_relative()) p = fs::path(t.tour->file).parent_path() / p;
    Diagnostics ad;
    avatar_model = loadScene(p.string(), {}, ad);
    if (!avatar_model) {
      const Diagnostic* e = ad.firstError();
      diag.error(e ? e->file : p.string(), e ? e->line : 0, e ? e->message : "render.avatar cannot be loaded");
      return PipelineStatus::BadInput;
    }
  }
  // The GL context after the avatar's load: the loader forks, and llvmpipe starts threads.
  auto gl = GLContext::create(why);
  if (!gl) {
    diag.error(t.tour_path, 0, "cannot render: " + why);
    return PipelineStatus::Internal;
  }
  SceneRenderer renderer(*t.scene, rs.width, rs.height, rs.samples, diag);
  if (!renderer.ok()) {
    diag.error(t.tour_path, 0, "cannot render: " + renderer.error());
    return PipelineStatus::Internal;
  }
  const Bounds3f b = t.scene->bounds();
  FramePoseParams fp;
  fp.fps = rs.fps;
  fp.keep_given_poses = rs.keep_given_poses;
  fp.floor_y_m = t.layout->floor_y_m;
  fp.camera_height_m = t.tour->camera.height_m, fp.look_at_height_m = t.tour->camera.look_at_height_m;
  fp.fov_y_rad = radians(t.tour->camera.fov_deg);
  const Vec3f size = b.size();
  fp.far_m = 2.0 * std::sqrt(size.x * size.x + size.y * size.y + size.z * size.z) + 10;
  PngWriter png;
  std::vector<uint8_t> rgb;
  char row[96];
  // Every frame's pose first (interpolated and checked; cheap next to a frame).
  const std::vector<FramePose> poses = framePoses(t.walk, t.cam, *t.sight, fp, first, last);
  for (std::size_t q = 0; q < poses.size(); ++q) {
    const int frame = first + static_cast<int>(q);
    const FramePose& pose = poses[q];
    AvatarMesh mesh;
    if (avatar_model) {
      const double c = std::cos(pose.guide.heading_rad - M_PI / 2), s = std::sin(pose.guide.heading_rad - M_PI / 2);
      mesh.positions.assign(avatar_model->positions.begin(), avatar_model->positions.end());
      mesh.normals.assign(avatar_model->normals.begin(), avatar_model->normals.end());
      for (std::size_t k = 0; k < mesh.positions.size(); k += 3) {
        // Yaw about +Y: the model's -Z turns to the heading (world (cos h, 0, -sin h)).
        for (std::vector<float>* v : {&mesh.positions, &mesh.normals}) {
          const double x = (*v)[k], z = (*v)[k + 2];
          (*v)[k] = static_cast<float>(c * x + s * z), (*v)[k + 2] = static_cast<float>(-s * x + c * z);
        }
        mesh.positions[k] += static_cast<float>(pose.guide.x_m), mesh.positions[k + 1] += static_cast<float>(pose.guide.y_m);
        mesh.positions[k + 2] += static_cast<float>(pose.guide.z_m);
      }
      mesh.parts.assign(avatar_model->triangleCount(), AvatarPart::Shirt);
    } else {
      mesh = buildAvatar(pose.guide);
    }
    const FrameStats st = renderer.draw(pose.camera, &mesh, rgb);
    const double vis = st.visibleFraction();
    result.frames++, result.snapped += pose.snapped, result.illegal += pose.illegal, result.below_half += vis < 0.5;
    result.min_visible = std::min(result.min_visible, vis), result.sum_visible += vis;
    std::snprintf(row, sizeof row, "%d,%.4f,%.4f\n", frame, pose.t_s, vis);
    result.csv += row;
    if (video && !video->addFrame(rgb.data(), static_cast<std::size_t>(rs.width) * 3, why)) {
      diag.error(t.tour_path, 0, "cannot encode the video: " + why);
      return PipelineStatus::BadInput;
    }
    png.push(frames_dir + "/" + frameName(frame), std::move(rgb), rs.width, rs.height);
    rgb = {};
    const std::string err = png.error();
    if (!err.empty()) {
      diag.error(frames_dir, 0, "cannot write the frames: " + err);
      return PipelineStatus::BadInput;
    }
    if (progress) progress(frame - first + 1, last - first);
  }
  const std::string err = png.finish();
  if (!err.empty()) {
    diag.error(frames_dir, 0, "cannot write the frames: " + err);
    return PipelineStatus::BadInput;
  }
  result.seconds = secondsSince(t0);
  return PipelineStatus::Ok;
}

nlohmann::json renderReport(const RenderSettings& rs, int total, int first, int last, const RenderResult& r) {
  return {{"size", {rs.width, rs.height}},
          {"fps", rs.fps},
          {"samples", rs.samples},
          {"frames_total", total},
          {"frames", {first, last}},
          {"seconds", r.seconds},
          {"frames_per_s", r.seconds > 0 ? r.frames / r.seconds : 0.0},
          {"snapped_frames", r.snapped},
          {"illegal_frames", r.illegal},
          {"guide_visible_fraction", {{"min", r.frames ? r.min_visible : 0.0},
                                      {"mean", r.frames ? r.sum_visible / r.frames : 0.0},
                                      {"frames_below_half", r.below_half}}}};
}

}  // namespace tourgen
