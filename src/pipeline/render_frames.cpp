// The frames of a planned tour (see render_frames.h).
#include "tourgen/pipeline/render_frames.h"
#include "tourgen/pipeline/camera_movers.h"

#include "tourgen/base/limits.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "tourgen/base/paths.h"
#include "tourgen/base/timing.h"
#include "tourgen/base/units.h"
#include "tourgen/imagediff/object_ids.h"
#include "tourgen/pipeline/audit3d_plan.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/world_edits.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/base/safe_write.h"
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
  /// An RGB frame (rgb) or an ID image (ids).
  void push(std::string path, std::vector<uint8_t> rgb, std::vector<uint16_t> ids, int w, int h) {
    std::unique_lock<std::mutex> lock(m_);
    space_.wait(lock, [&] { return queue_.size() < 4 || !error_.empty(); });
    queue_.push_back({std::move(path), std::move(rgb), std::move(ids), w, h});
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
    std::vector<uint16_t> ids;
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
      // Written to a temporary of this process's own, then renamed: a frame file is whole
      // or absent, and never written through a link someone planted (safe_write.h).
      std::string why;
      AtomicFile file;
      const bool ok =
          file.open(job.path, why) &&
          (job.ids.empty() ? writePng(file.file(), job.path, job.rgb.data(), job.w, job.h, static_cast<std::size_t>(job.w) * 3, why)
                           : writePngGrey16(file.file(), job.path, job.ids.data(), job.w, job.h, why)) &&
          file.commit(why);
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

/// FNV-1a over bytes.
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  std::string hex() const {
    char b[20];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};


/// The guide's mesh at `pose`: the avatar model (render.avatar) standing at the guide's
/// position and turned to its heading, or the built-in avatar when there is none.
AvatarMesh avatarMeshAt(const std::optional<Scene>& avatar_model, const AvatarPose& pose) {
  if (!avatar_model) return buildAvatar(pose);
  AvatarMesh mesh;
  const double c = std::cos(pose.heading_rad - M_PI / 2), s = std::sin(pose.heading_rad - M_PI / 2);
  mesh.positions.assign(avatar_model->positions.begin(), avatar_model->positions.end());
  mesh.normals.assign(avatar_model->normals.begin(), avatar_model->normals.end());
  for (std::size_t k = 0; k < mesh.positions.size(); k += 3) {
    // Yaw about +Y: the model's -Z turns to the heading (world (cos h, 0, -sin h)).
    for (std::vector<float>* v : {&mesh.positions, &mesh.normals}) {
      const double x = (*v)[k], z = (*v)[k + 2];
      (*v)[k] = static_cast<float>(c * x + s * z), (*v)[k + 2] = static_cast<float>(-s * x + c * z);
    }
    mesh.positions[k] += static_cast<float>(pose.x_m), mesh.positions[k + 1] += static_cast<float>(pose.y_m);
    mesh.positions[k + 2] += static_cast<float>(pose.z_m);
  }
  mesh.parts.assign(avatar_model->triangleCount(), AvatarPart::Shirt);
  return mesh;
}

/// The scene copy drawn at time t_s: 0 the model, e the model with online.edits' first e boxes.
std::size_t variantAt(const PlannedTour& t, double t_s) {
  std::size_t variant = 0;
  while (variant < t.edits.size() && t_s >= t.edits[variant].step * t.op.dt_s - 1e-9) ++variant;
  return variant;
}

/// frames.csv's sight_exact for a frame: its lines of sight to the guide's chest and head clear
/// of the model's triangles as the plans saw them (`audit`), then of every mover's exact body at
/// the frame's own world time.
bool frameSightExact(const TriangleAudit& audit, const FramePose& pose, const Audit3dParams& ap, const WorldSpec& world) {
  if (!frameSeesGuide3d(audit, pose, ap)) return false;
  const double wt = pose.t_s + world.time_offset_s;
  for (const MoverSpec& m : world.movers)
    for (const double to_m : {ap.chest_m, ap.head_m})
      if (segmentHitsMover(m, wt, pose.camera_u_m, pose.camera_v_m, pose.camera_h_m, pose.guide_u_m, pose.guide_v_m, to_m))
        return false;
  return true;
}

/// The exact audits frames.csv's sight_exact is decided with, one per scene copy some pose
/// draws (`used`; nullptr for the others): the plan's own for the model when it has one,
/// else built of the triangles with a point within the poses' heights (the eyes, the guide's
/// chest and head: every line of sight lies in that slab). False with one error in `diag`
/// when an audit cannot be built (the memory budget).
bool frameAudits(const PlannedTour& t, const std::vector<Scene>& variants, const std::vector<FramePose>& poses,
                 const std::vector<bool>& used, const Audit3dParams& ap, std::vector<std::optional<TriangleAudit>>& own,
                 std::vector<const TriangleAudit*>& audits, Diagnostics& diag) {
  own.clear();
  own.resize(variants.size() + 1);
  audits.assign(variants.size() + 1, nullptr);
  TriangleAuditOptions options;
  double lo = ap.floor_y_m + std::min(ap.chest_m, ap.head_m), hi = ap.floor_y_m + std::max(ap.chest_m, ap.head_m);
  for (const FramePose& p : poses) lo = std::min(lo, p.camera.eye[1]), hi = std::max(hi, p.camera.eye[1]);
  if (std::isfinite(lo) && std::isfinite(hi)) options.y_lo_m = lo, options.y_hi_m = hi;
  for (std::size_t v = 0; v < audits.size(); ++v) {
    if (!used[v]) continue;
    if (v == 0 && t.triangles) {
      audits[v] = t.triangles.get();
      continue;
    }
    Diagnostics why;
    own[v] = buildTriangleAudit(v == 0 ? *t.scene : variants[v - 1], options, why);
    if (!own[v]) {
      const Diagnostic* e = why.firstError();
      diag.error(t.tour_path, 0, "frames.csv's sight_exact needs the exact 3D audit, which cannot be built: " +
                                     (e ? e->message : std::string("unknown")));
      return false;
    }
    audits[v] = &*own[v];
  }
  return true;
}

}  // namespace

IdObjects idObjectsOf(const Scene& scene) {
  const std::size_t n = scene.objects.size();
  std::vector<Bounds3f> box(n);
  std::vector<long> triangles(n, 0);
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const uint32_t o = scene.object_ids[t];
    if (o >= n) continue;
    ++triangles[o];
    for (int v = 0; v < 3; ++v)
      box[o].extend({scene.positions[9 * t + 3 * v], scene.positions[9 * t + 3 * v + 1], scene.positions[9 * t + 3 * v + 2]});
  }
  // Hashes in model order: each corner relative to its object's low corner, in 0.1 mm
  // steps (a move keeps the shape's hash); the material fields of each triangle.
  std::vector<Fnv> shape(n), material(n);
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const uint32_t o = scene.object_ids[t];
    if (o >= n) continue;
    const float lo[3] = {box[o].min.x, box[o].min.y, box[o].min.z};
    for (int k = 0; k < 9; ++k) {
      const int64_t q = std::llround((double(scene.positions[9 * t + k]) - lo[k % 3]) * 1e4);
      shape[o].add(&q, sizeof q);
    }
    const uint32_t m = scene.material_ids[t];
    if (m < scene.materials.size()) {
      const Material& mat = scene.materials[m];
      const float f[] = {mat.diffuse.x, mat.diffuse.y, mat.diffuse.z, mat.specular.x, mat.specular.y, mat.specular.z,
                         mat.emissive.x, mat.emissive.y, mat.emissive.z, mat.shininess, mat.transparency, mat.ambient_intensity};
      material[o].add(f, sizeof f);
      material[o].add(mat.texture_file.data(), mat.texture_file.size() + 1);
    }
  }
  IdObjects out;
  out.model = scene.source_path;
  std::map<std::string, int> seen;  // names made unique in model order
  for (std::size_t o = 0; o < n; ++o) {
    const uint16_t value = objectIdValue(static_cast<uint32_t>(o));
    if (value == kIdMoreObjects && o + 1 > kIdMoreObjects) continue;  // the rest share the first one's entry
    IdObject x;
    x.value = value;
    x.name = value == kIdMoreObjects && n > kIdMoreObjects ? "(objects " + std::to_string(kIdMoreObjects) + " and on)"
                                                            : scene.objects[o].name;
    const int k = ++seen[x.name];
    x.key = k == 1 ? x.name : x.name + "#" + std::to_string(k);
    x.triangles = triangles[o];
    if (triangles[o] > 0)
      x.box = {box[o].min.x, box[o].min.y, box[o].min.z, box[o].max.x, box[o].max.y, box[o].max.z};
    x.shape_hash = shape[o].hex(), x.material_hash = material[o].hex();
    out.objects.push_back(std::move(x));
  }
  return out;
}

std::string frameName(int frame) { return frameFileName(frame); }

double renderMemoryBytes(const RenderSettings& rs, std::size_t online_edits) {
  const double pixels = static_cast<double>(rs.width) * rs.height;
  const double per_renderer = pixels * (rs.samples * 8.0 + 4.0);  // colour + depth per sample, resolved RGBA
  const double in_flight = 6.0 * pixels * (3.0 + (rs.ids ? 4.0 : 0.0));
  return per_renderer * static_cast<double>(online_edits + 1) + in_flight;
}

namespace {

/// With world.movers: the model with them added (movers.h) and, for online.edits, its copies
/// with the crates; nothing without movers.
void scenesWithMovers(const PlannedTour& t, std::optional<Scene>& with_movers, std::vector<Scene>& drawn_variants) {
  if (t.tour->world.movers.empty()) return;
  with_movers.emplace(*t.scene);
  addMoversToScene(t.tour->world.movers, t.layout->floor_y_m, *with_movers);
  for (std::size_t e = 1; e <= t.edits.size(); ++e)
    drawn_variants.push_back(sceneWithCrates(*with_movers, t.edits, e, t.layout->floor_y_m));
}

}  // namespace

PipelineStatus renderFrames(const PlannedTour& t, const RenderSettings& rs, int first, int last,
                            const std::string& frames_dir, VideoEncoder* video,
                            const std::function<void(int done, int total)>& progress, RenderResult& result,
                            Diagnostics& diag) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why = cameraHeightsError(t.camera_as_executed);  // framePoses gives no poses for such a plan
  if (!why.empty()) {
    diag.error(t.tour_path, 0, why);
    return PipelineStatus::Internal;
  }
  if (!fitsMemoryBudget(renderMemoryBytes(rs, t.edits.size()), why)) {  // before any renderer (or the avatar) exists
    diag.error(t.tour_path, 0, "rendering " + std::to_string(rs.width) + " x " + std::to_string(rs.height) + " frames with " +
                                   std::to_string(rs.samples) + " samples " + why +
                                   "; make render.size (--size) smaller or render.samples (--samples) fewer");
    return PipelineStatus::BadInput;
  }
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
  // The scene as it is at each time: with online.edits, a copy per box that has appeared
  // (crates added), drawn from that box's step on; a renderer per copy, made when needed.
  std::vector<Scene> variants;
  for (std::size_t e = 1; e <= t.edits.size(); ++e) variants.push_back(sceneWithCrates(*t.scene, t.edits, e, t.layout->floor_y_m));
  // What the frames draw: those scenes with world.movers as moving objects (movers.h); sight_exact
  // audits the plans' triangles and each mover's body on its own (frameSightExact).
  std::optional<Scene> with_movers;
  std::vector<Scene> drawn_variants;
  scenesWithMovers(t, with_movers, drawn_variants);
  const Scene& drawn = with_movers ? *with_movers : *t.scene;
  const std::vector<Scene>& drawn_at = with_movers ? drawn_variants : variants;
  const Bounds3f b = t.scene->bounds();
  FramePoseParams fp;
  fp.fps = rs.fps;
  fp.keep_given_poses = rs.keep_given_poses;
  fp.floor_y_m = t.layout->floor_y_m;
  fp.look_at_height_m = t.tour->camera.look_at_height_m;  // the camera's own height: each step's h_m
  fp.fov_y_rad = radians(t.tour->camera.fov_deg);
  const Vec3f size = b.size();
  fp.far_m = 2.0 * std::sqrt(size.x * size.x + size.y * size.y + size.z * size.z) + 10;
  // Every frame's pose first (interpolated and checked; cheap next to a frame), and the
  // exact audits of the scene copies they draw (within the memory budget, before any renderer).
  const std::vector<FramePose> poses = framePoses(t.walk, t.camera_as_executed, *t.sight, fp, first, last);
  const auto audit_t0 = std::chrono::steady_clock::now();
  std::vector<bool> used(variants.size() + 1, false);
  for (const FramePose& pose : poses) used[variantAt(t, pose.t_s)] = true;
  const Audit3dParams ap = audit3dParamsOf(t);
  std::vector<std::optional<TriangleAudit>> own_audits;
  std::vector<const TriangleAudit*> audits;
  if (!frameAudits(t, variants, poses, used, ap, own_audits, audits, diag)) return PipelineStatus::BadInput;
  result.sight_audit_s += secondsSince(audit_t0);
  // The GL context after the avatar's load: the loader forks, and llvmpipe starts threads.
  auto gl = GLContext::create(why);
  if (!gl) {
    diag.error(t.tour_path, 0, "cannot render: " + why);
    return PipelineStatus::Internal;
  }
  std::vector<std::unique_ptr<SceneRenderer>> renderers(variants.size() + 1);
  auto rendererFor = [&](std::size_t v) -> SceneRenderer* {
    if (!renderers[v]) {
      renderers[v] = std::make_unique<SceneRenderer>(v == 0 ? drawn : drawn_at[v - 1], rs.width, rs.height, rs.samples, diag);
      if (!renderers[v]->ok()) {
        diag.error(t.tour_path, 0, "cannot render: " + renderers[v]->error());
        return nullptr;
      }
    }
    return renderers[v].get();
  };
  if (!rendererFor(0)) return PipelineStatus::Internal;
  if (rs.ids) {  // the values' names once, whole or absent like a frame
    const std::string path = frames_dir + "/" + kIdObjectsFile;
    // writeIdObjects opens by name: it writes through the temporary's /proc/self/fd name,
    // which reaches the file made here whatever happens to its name meanwhile.
    AtomicFile file;
    bool ok = file.open(path, why);
    if (ok) {
      const std::string via = file.procPath().empty() ? file.tempPath() : file.procPath();
      // The last copy holds every object (crates are added after the model's own).
      if (!writeIdObjects(via, idObjectsOf(drawn_at.empty() ? drawn : drawn_at.back()), why)) ok = false, why = "cannot write " + path;
      ok = ok && file.commit(why);
    }
    if (!ok) {
      diag.error(frames_dir, 0, "cannot write " + std::string(kIdObjectsFile) + ": " + why);
      return PipelineStatus::BadInput;
    }
  }
  PngWriter png;
  std::vector<uint8_t> rgb;
  char row[128];
  for (std::size_t q = 0; q < poses.size(); ++q) {
    const int frame = first + static_cast<int>(q);
    const FramePose& pose = poses[q];
    const AvatarMesh mesh = avatarMeshAt(avatar_model, pose.guide);
    const std::size_t variant = variantAt(t, pose.t_s);
    SceneRenderer* r = rendererFor(variant);
    if (!r) return PipelineStatus::Internal;
    SceneRenderer& renderer = *r;
    // The model's own animation at the frame's world time (tour time + world.time_offset):
    // a function of the frame alone, so shards and ranges draw the frames a whole run does.
    renderer.setWorldTime(pose.t_s + t.tour->world.time_offset_s);
    const FrameStats st = renderer.draw(pose.camera, &mesh, rgb);
    if (rs.ids) {
      std::vector<uint16_t> ids, edges;
      if (!renderer.drawIds(pose.camera, &mesh, ids, &edges)) {
        diag.error(t.tour_path, 0, "cannot render the ID pass: " + renderer.error());
        return PipelineStatus::Internal;
      }
      png.push(frames_dir + "/" + idImageName(frameName(frame)), {}, std::move(ids), rs.width, rs.height);
      png.push(frames_dir + "/" + idEdgeImageName(frameName(frame)), {}, std::move(edges), rs.width, rs.height);
    }
    const double vis = st.visibleFraction();
    result.frames++, result.snapped += pose.snapped, result.illegal += pose.illegal, result.below_half += vis < 0.5;
    result.min_visible = std::min(result.min_visible, vis), result.sum_visible += vis;
    const auto check_t0 = std::chrono::steady_clock::now();
    const bool sight_exact = frameSightExact(*audits[variant], pose, ap, t.tour->world);
    result.sight_audit_s += secondsSince(check_t0);
    result.sight_blocked += !sight_exact;
    std::snprintf(row, sizeof row, "%d,%.4f,%.4f,%.3f,%d\n", frame, pose.t_s, vis, pose.camera_h_m, sight_exact ? 1 : 0);
    result.csv += row;
    if (video && !video->addFrame(rgb.data(), static_cast<std::size_t>(rs.width) * 3, why)) {
      diag.error(t.tour_path, 0, "cannot encode the video: " + why);
      return PipelineStatus::BadInput;
    }
    png.push(frames_dir + "/" + frameName(frame), std::move(rgb), {}, rs.width, rs.height);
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
                                      {"frames_below_half", r.below_half}}},
          {"sight_exact", {{"frames_blocked", r.sight_blocked}, {"seconds", r.sight_audit_s}}}};
}

std::string renderPartReportError(const nlohmann::json& info) {
  if (info.is_discarded() || !info.is_object()) return "is not the JSON report tourgen writes beside a render part";
  const auto whole = [](const nlohmann::json& v, long lo, long hi) {
    return v.is_number_integer() && v.get<long>() >= lo && v.get<long>() <= hi;
  };
  if (!info.contains("frames_total") || !whole(info["frames_total"], 1, 1000000000))
    return "frames_total: must be a whole number 1 .. 1000000000";
  const nlohmann::json* size = info.contains("size") ? &info["size"] : nullptr;
  if (!size || !size->is_array() || size->size() != 2 || !whole((*size)[0], 1, 8192) || !whole((*size)[1], 1, 8192))
    return "size: must be [WIDTH, HEIGHT] in whole pixels, each 1 .. 8192";
  if (info.contains("fps")) {
    const nlohmann::json& f = info["fps"];
    if (!f.is_number() || !(f.get<double>() >= 1 && f.get<double>() <= 240)) return "fps: must be a number 1 .. 240";
  }
  return "";
}

}  // namespace tourgen
