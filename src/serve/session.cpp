// One page's session of tourgen serve (session.h): the edited tour, its plan, the player.
#include "tourgen/serve/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "tourgen/base/output_folder.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/layout/audit.h"
#include "tourgen/observer/executor.h"
#include "tourgen/observer/receding.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/pipeline/world_edits.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/serve/render_job.h"
#include "tourgen/tour/tour_write.h"
#include "tourgen/video/jpeg_io.h"

namespace tourgen::serve {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// ---- FileRegistry --------------------------------------------------------------------

void FileRegistry::putBytes(const std::string& name, std::string bytes, const std::string& content_type) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_[name] = Entry{content_type, std::make_shared<const std::string>(std::move(bytes)), ""};
}

void FileRegistry::putFile(const std::string& name, const std::string& path, const std::string& content_type) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_[name] = Entry{content_type, nullptr, path};
}

void FileRegistry::remove(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(name);
}

bool SaveNames::claim(const std::string& name, int id) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto [it, fresh] = owners_.emplace(name, id);
  return fresh || it->second == id;
}

int SaveNames::owner(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = owners_.find(name);
  return it == owners_.end() ? 0 : it->second;
}

std::optional<FileRegistry::Entry> FileRegistry::get(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = entries_.find(name);
  if (it == entries_.end()) return std::nullopt;
  return it->second;
}

namespace {

// Lines given to the edited tour's parts, so that the planner's one message (which names
// a line) tells the page which stop or window it is about.
constexpr int kStartLine = 900, kStopsLine = 950, kStopLine0 = 1000, kPreferenceLine0 = 2000;

std::string fieldOfLine(int line) {
  if (line == kStartLine) return "start";
  if (line == kStopsLine) return "stops";  // the stops as a whole (checkTourWork's estimate)
  if (line >= kStopLine0 && line < kStopLine0 + static_cast<int>(kMaxStops)) return "stops[" + std::to_string(line - kStopLine0) + "]";
  if (line >= kPreferenceLine0 && line < kPreferenceLine0 + static_cast<int>(kMaxPreferences))
    return "preferences[" + std::to_string(line - kPreferenceLine0) + "]";
  return "";
}

double round3(double v) { return std::round(v * 1000) / 1000; }

Json xz(double u_m, double v_m) { return Json::array({round3(u_m), round3(-v_m)}); }

}  // namespace

// ---- The session ------------------------------------------------------------------------

struct Session::Impl {
  const ServeContext& ctx;
  std::shared_ptr<Connection> conn;
  int id;

  // Shared between the network thread and the worker (under mu).
  std::mutex mu;
  std::condition_variable cv;
  std::deque<ClientMessage> queue;  // in arrival order; consecutive drags coalesced
  bool stopping = false;
  bool failed = false;  // the session ended on an error of its own (its connection closes)
  int refusals = 0;
  std::thread worker;

  // The worker's own state.
  Tour tour;
  std::string online = "off";
  PlannedTour plan;
  bool planned = false;
  std::string map_name;
  // Player
  bool playing = false;
  double speed = 1;
  double t_s = 0;  // the tour's clock where playback stands
  Clock::time_point play_wall;
  double play_t0 = 0;
  int last_frame = -1;
  std::vector<Clock::time_point> sent_times;  // for frames per second achieved
  // Rendering (made on the worker thread when first needed)
  std::unique_ptr<GLContext> gl;
  std::unique_ptr<SceneRenderer> renderer;
  // online.edits: the scene with the boxes that have appeared by then (as render draws it),
  // one renderer each, made when first shown; variant 0 is `renderer`.
  std::vector<Scene> variants;
  std::vector<std::unique_ptr<SceneRenderer>> variant_renderers;
  std::string renderer_world, audit_world;  // the world (PlannedTour::world_key) each was made for
  JpegEncoder jpeg;
  // On-line execution during playback
  std::unique_ptr<OnlineExecutor> exec;
  CameraPlan camera_as_dragged;  // executed + safe path, with view angles
  double drag_dx = 0, drag_dy = 0;
  bool dragging = false;
  int pushes = 0;
  OnlineStepResult last_result;
  std::size_t executed_sent = 0;
  // Steering: the guide walked by the arrow keys (unknown in advance), the receding camera
  // following it, one step per time step of the tour's clock.
  bool steering = false;
  double key_forward = 0, key_turn = 0;
  TargetState steer_guide{0, 0, 0};
  double steer_speed = 0, steer_walked = 0;
  std::unique_ptr<ConstantTurnPredictor> predictor;
  std::unique_ptr<RecedingCamera> steer_cam;
  std::unique_ptr<ObstacleAudit> walk_audit;
  Clock::time_point steer_next;
  int steer_step = 0, lost_steps = 0, lost_moments = 0, lost_run = 0, longest_lost = 0;
  double steer_us_max = 0, steer_us_last = 0;
  CameraStep steer_camera;  // the camera at the last steering step
  // Render job
  std::unique_ptr<RenderJob> job;
  int job_done_sent = -1;  // the progress last said
  std::string saved_path, saved_name;
  std::optional<std::string> saved_text;  // the saved file's bytes, as written

  Impl(const ServeContext& c, std::shared_ptr<Connection> k, int i) : ctx(c), conn(std::move(k)), id(i), tour(c.base) {
    if (tour.online_mode != "none") online = tour.online_mode;
    tour.online_mode = "none";  // the session's executor runs the drags (below), not the pipeline's
    tour.online_commands.clear();
  }

  // Every reply is dumped with bytes that are not UTF-8 replaced (a label, a file name or a
  // parser's message could hold some): dump()'s strict handler throws on them.
  void send(const Json& j) { conn->sendText(jsonText(j, -1)); }
  void sendError(const std::string& message, const std::string& field = "") { conn->sendText(errorReply(message, field)); }

  double duration() const { return planned && !plan.walk.samples.empty() ? plan.walk.samples.back().t_s : 0; }
  int frames() const { return planned ? frameCount(plan.walk, tour.render.fps) : 0; }

  // -- tour as JSON ---------------------------------------------------------------------
  Json tourJson() const {
    Json stops = Json::array();
    for (const TourStop& s : tour.guide.stops)
      stops.push_back({{"x", s.x_m}, {"z", s.z_m}, {"dwell", s.dwell_s}, {"label", s.label}});
    Json prefs = Json::array();
    for (const PreferenceWindow& w : tour.preferences)
      prefs.push_back({{"from", w.from_s}, {"to", w.to_s}, {"l0", w.l0_m}, {"alpha0", w.alpha0_deg},
                       {"w", {w.w[0], w.w[1], w.w[2], w.w[3]}}});
    return {{"name", tour.name},
            {"file", tour.file},
            {"stops", stops},
            {"start", {{"x", tour.guide.start_x_m}, {"z", tour.guide.start_z_m}, {"heading", tour.guide.start_heading_deg}}},
            {"preferences", prefs},
            {"planner", tour.planner},
            {"online", online},
            {"camera", {{"l_min", tour.camera.l_min_m}, {"l_max", tour.camera.l_max_m}, {"l_neutral", tour.camera.l_neutral_m},
                        {"angle_range", tour.camera.angle_range_deg}}},
            {"fps", tour.render.fps}};
  }

  // -- editing --------------------------------------------------------------------------
  void edit(const ClientMessage& m) {
    if (m.stops) {
      std::vector<TourStop> next;
      for (std::size_t k = 0; k < m.stops->size(); ++k) {
        const StopEdit& e = (*m.stops)[k];
        TourStop s;
        s.x_m = e.x_m, s.z_m = e.z_m, s.dwell_s = e.dwell_s;
        s.label = e.label.empty() ? "Stop " + std::to_string(k + 1) : e.label;
        s.line = kStopLine0 + static_cast<int>(k);
        // A stop left where it was keeps the point it faces; a moved one faces its way.
        if (k < tour.guide.stops.size() && tour.guide.stops[k].x_m == e.x_m && tour.guide.stops[k].z_m == e.z_m)
          s.face_xz_m = tour.guide.stops[k].face_xz_m;
        next.push_back(std::move(s));
      }
      tour.guide.stops = std::move(next);
      tour.guide.stops_line = kStopsLine;
    }
    if (m.start) {
      tour.guide.start_x_m = m.start->x_m, tour.guide.start_z_m = m.start->z_m;
      if (m.start->heading_given) tour.guide.start_heading_deg = std::remainder(m.start->heading_deg, 360.0);
      tour.guide.start_line = kStartLine;
    }
    if (m.preferences) {
      tour.preferences.clear();
      for (std::size_t k = 0; k < m.preferences->size(); ++k) {
        const PreferenceEdit& e = (*m.preferences)[k];
        PreferenceWindow w;
        w.from_s = e.from_s, w.to_s = e.to_s;
        w.l0_m = e.l0_m.value_or(tour.camera.l_neutral_m), w.alpha0_deg = e.alpha0_deg.value_or(0);
        std::copy(e.w, e.w + 4, w.w);
        w.line = kPreferenceLine0 + static_cast<int>(k);
        tour.preferences.push_back(w);
      }
    }
    if (m.planner) tour.planner = *m.planner;
    if (m.online) online = *m.online;
    stopPlaying();
    exec.reset();
    send({{"type", "edited"}, {"tour", tourJson()}});
  }

  // -- planning -------------------------------------------------------------------------
  void planNow() {
    stopPlaying();
    variants.clear(), variant_renderers.clear();
    if (steering) steer(false);
    exec.reset();
    const auto t0 = Clock::now();
    // The server's world, copied once: planWalk keeps it while the world key is the same,
    // so no session ever loads a model (see ServeWorld).
    if (worldKeyOf(tour) != ctx.world->key) return sendError("internal error: the tour asks for another model or layout");
    if (!plan.scene || plan.world_key != ctx.world->key) {
      plan.dm.reset(), plan.sight.reset();
      plan.scene = ctx.world->scene, plan.layout = ctx.world->layout, plan.world_key = ctx.world->key, plan.dm_key.clear();
    }
    keepWorldOnly(plan);
    plan.tour_path = tour.file;
    plan.t_all = t0;
    plan.tour = tour;
    plan.inputs = {tour.file, tour.model};
    PipelineOptions opts;
    opts.frame_width_px = ctx.preview_w, opts.frame_height_px = ctx.preview_h;
    // The page's edits estimated like a tour file's before any leg is planned (tour_setup.h).
    const PipelineStatus status =
        checkTourWork(tour, opts.planner, false, plan.diag) ? planTour(opts, plan) : PipelineStatus::BadInput;
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    planned = status == PipelineStatus::Ok;
    t_s = 0, last_frame = -1;
    if (!planned) {
      const Diagnostic* e = plan.diag.firstError();
      Json j = {{"type", "plan_error"},
                {"status", status == PipelineStatus::Infeasible ? "infeasible" : status == PipelineStatus::BadInput ? "bad input" : "internal"},
                {"message", e ? e->message : "the plan failed"},
                {"field", e ? fieldOfLine(e->line) : ""},
                {"seconds", seconds}};
      // The guide's walk, when only the camera failed: the page still shows it.
      send(j);
      return;
    }
    sendPlanned(seconds);
  }

  void sendPlanned(double seconds) {
    const GuidePlan& w = plan.walk;
    const std::size_t n = w.samples.size();
    const std::size_t stride = std::max<std::size_t>(1, n / 4000);  // at most ~4,000 points a path
    Json guide = Json::array(), camera = Json::array(), sight = Json::array();
    for (std::size_t k = 0; k < n; k += stride) {
      guide.push_back(xz(w.samples[k].u_m, w.samples[k].v_m));
      if (k < plan.camera_as_executed.steps.size()) camera.push_back(xz(plan.camera_as_executed.steps[k].u_m, plan.camera_as_executed.steps[k].v_m));
    }
    // Lines of sight every two seconds.
    const std::size_t every = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(2.0 / plan.op.dt_s)));
    for (std::size_t k = 0; k < n && k < plan.camera_as_executed.steps.size(); k += every)
      sight.push_back({xz(plan.camera_as_executed.steps[k].u_m, plan.camera_as_executed.steps[k].v_m), xz(w.samples[k].u_m, w.samples[k].v_m)});
    Json stops = Json::array();
    for (std::size_t s = 0; s < w.stops.size(); ++s)
      stops.push_back({{"label", w.stops[s].label},
                       {"at", xz(w.stops[s].u_m, w.stops[s].v_m)},
                       {"arrival", s < w.arrival_s.size() ? w.arrival_s[s] : -1.0},
                       {"departure", s < w.departure_s.size() ? w.departure_s[s] : -1.0}});
    Json warnings = Json::array();
    for (const Diagnostic& d : plan.diag.items())
      if (d.severity == Severity::Warning) warnings.push_back(d.message);
    const CameraPlan& c = plan.camera_as_executed;
    Json report = {{"guide", {{"length_m", w.length_m}, {"duration_s", w.duration_s}, {"stops", w.stops.size()}}},
                   {"camera", {{"planner", plan.planner},
                               {"steps", c.steps.size()},
                               {"cells_visited", c.cells_visited},
                               {"cost", c.cost.total},
                               {"occluded_steps", c.occluded_steps},
                               {"smoothed", plan.smoothed}}},
                   {"seconds", {{"total", seconds}, {"load", plan.load_s}, {"layout", plan.layout_s},
                                {"distance_map", plan.distance_map_s}, {"guide", w.plan_s}, {"camera", c.plan_s},
                                {"smoothing", plan.smoothed ? plan.smoothing.seconds : 0.0}}},
                   {"warnings", warnings}};
    send({{"type", "planned"},
          {"guide", guide},
          {"camera", camera},
          {"sight", sight},
          {"stops", stops},
          {"dt", plan.op.dt_s * static_cast<double>(stride)},
          {"duration", duration()},
          {"frames", frames()},
          {"report", report}});
    if (map_name.empty()) sendMap();
  }

  void sendMap() {
    MapPicture pic;
    pic.title = tour.name;
    pic.max_size_px = 1400;
    for (const PlannedTour::AppearingBox& b : plan.edits) {  // online.edits, as map.svg draws them
      char label[160];
      std::snprintf(label, sizeof label, "%s from %.1f s", b.label.c_str(), b.at_s);
      pic.boxes.push_back({b.u0_m, b.v0_m, b.u1_m, b.v1_m, label});
    }
    std::string svg, why;
    if (!mapSvg(*plan.layout, pic, svg, why)) {
      sendError(why);
      return;
    }
    const MapView v = mapViewOf(*plan.layout, pic);
    map_name = "map-" + std::to_string(id) + ".svg";
    ctx.files->putBytes(map_name, std::move(svg), "image/svg+xml");
    send({{"type", "map"},
          {"url", "/files/" + map_name},
          {"view", {{"scale", v.scale_px_per_m}, {"left", v.left_px}, {"top", v.top_px}, {"u0", v.u0_m}, {"v_top", v.v_top_m},
                    {"width", v.width_px}, {"height", v.height_px}}}});
  }

  // -- playing --------------------------------------------------------------------------
  void sendState() {
    send({{"type", "state"}, {"playing", playing}, {"t", t_s}, {"speed", speed}, {"duration", duration()},
          {"online", online}, {"frames", frames()}, {"steering", steering}});
  }

  void stopPlaying() {
    if (playing) {
      t_s = clockNow();
      playing = false;
      sendState();
    }
  }

  double clockNow() const {
    if (!playing) return t_s;
    return std::min(duration(), play_t0 + speed * std::chrono::duration<double>(Clock::now() - play_wall).count());
  }

  /// Drags go through the executor: a plan made in advance by best-first or optimal, in a
  /// world that does not change (as `tourgen plan` refuses online.mode with online.edits).
  bool onlineActive() const {
    return online != "off" && planned && plan.camera_as_executed.kind != PlannerKind::Reactive && plan.camera_as_executed.kind != PlannerKind::Receding &&
           plan.edits.empty();
  }

  /// The executor for the current plan, fast-forwarded (no pushes) to step `k`; the camera
  /// the frames show is its executed path and then its safe path.
  bool ensureExecutor(int k) {
    if (exec && exec->currentStep() > k) exec.reset();  // seeking back: start again from the plan
    if (!exec) {
      const CameraPlan& raw = plan.smoothed ? plan.camera_before_smoothing : plan.camera_as_executed;
      exec = std::make_unique<OnlineExecutor>(raw, *plan.sight, plan.target, plan.op, preferencesOf(*plan.tour),
                                              online == "viability" ? OnlineMode::Viability : OnlineMode::Paper);
      if (!exec->ready()) {
        sendError("the on-line executor refuses the plan: " + exec->message());
        exec.reset();
        online = "off";
        return false;
      }
      executed_sent = 0, pushes = 0;
      last_result = OnlineStepResult{};
    }
    while (exec->currentStep() < k && exec->currentStep() < exec->steps() - 1) last_result = exec->step({0, 0});
    rebuildExecCam();
    return true;
  }

  void rebuildExecCam() {
    camera_as_dragged = plan.smoothed ? plan.camera_before_smoothing : plan.camera_as_executed;
    std::vector<CameraStep> steps = exec->executedPath();
    const std::vector<CameraStep> safe = exec->safePath();
    for (std::size_t k = 1; k < safe.size(); ++k) steps.push_back(safe[k]);
    camera_as_dragged.steps = std::move(steps);
    const double max_beta = maxViewAngle(tour, ctx.preview_w, ctx.preview_h);
    viewAngles(camera_as_dragged, plan.target, plan.op, max_beta, radians(tour.camera.framing_deg), false);
  }

  /// One execution step with the drag's command (paper §5: horizontal = l, vertical = α).
  void executeStep() {
    OnlineCommand u;
    const double dead = 0.02;  // the page times a drag from its first message beyond this
    if (dragging) {
      u.dl_m = (drag_dx > dead ? 1 : drag_dx < -dead ? -1 : 0) * plan.op.l_step_m;
      u.dalpha_rad = (drag_dy < -dead ? 1 : drag_dy > dead ? -1 : 0) * plan.op.alpha_step_rad;
    }
    if (u.dl_m != 0 || u.dalpha_rad != 0) ++pushes;
    last_result = exec->step(u);
    rebuildExecCam();
  }

  void play(double new_speed) {
    if (!planned) return sendError("plan the tour first");
    if (steering) steer(false);
    if (t_s >= duration() - 1e-9) t_s = 0, last_frame = -1;
    speed = new_speed;
    play_t0 = t_s, play_wall = Clock::now(), playing = true;
    if (onlineActive() && !ensureExecutor(static_cast<int>(std::floor(t_s / plan.op.dt_s)))) return;
    sendState();
    playTick(true);
  }

  void seek(double t) {
    if (!planned) return sendError("plan the tour first");
    t = std::clamp(t, 0.0, duration());
    const bool was = playing;
    playing = false;
    t_s = t, last_frame = -1;
    if (onlineActive()) ensureExecutor(static_cast<int>(std::floor(t / plan.op.dt_s)));
    if (was) play_t0 = t_s, play_wall = Clock::now(), playing = true;
    sendState();
    playTick(true);
  }

  /// Renders the frame the tour's clock is at (when it is a new one) and sends it.
  void playTick(bool force) {
    if (!planned) return;
    const double now = clockNow();
    const double fps = tour.render.fps;
    const int n_frames = frames();
    int frame = std::min(n_frames - 1, static_cast<int>(std::floor(now * fps + 1e-9)));
    if (frame < 0) frame = 0;
    if (frame == last_frame && !force) {
      if (playing && now >= duration() - 1e-9) finish();
      return;
    }
    const CameraPlan* cam = &plan.camera_as_executed;
    if (onlineActive() && exec) {
      // Without a drag the steps are decided as the clock reaches them: the frames between
      // step k and k + 1 go towards the safe path's k + 1, which is what a step without a
      // push executes. During a drag the step after the frame's time is decided before the
      // frame is drawn, with the drag's push: a drag that starts between two steps changes
      // the very next frame (handle(Drag) draws it at once).
      const int now_step = static_cast<int>(std::floor(frame / fps / plan.op.dt_s + 1e-9));
      const int need = std::min(exec->steps() - 1, now_step + (dragging ? 1 : 0));
      while (exec->currentStep() < need) executeStep();
      cam = &camera_as_dragged;
    }
    renderAndSend(frame, *cam);
    last_frame = frame;
    if (playing && now >= duration() - 1e-9) finish();
  }

  void finish() {
    t_s = duration();
    playing = false;
    sendState();
  }

  /// The renderer, made on this thread when first needed; false (with an error sent) when
  /// there is no GL.
  bool ensureRenderer() {
    if (!gl) {
      std::string why;
      gl = GLContext::create(why);
      if (!gl) return sendError("cannot render: " + why), playing = steering = false, false;
    }
    if (renderer && renderer_world != plan.world_key) renderer.reset();  // the model changed
    if (!renderer) {
      renderer_world = plan.world_key;
      Diagnostics d;
      renderer = std::make_unique<SceneRenderer>(*plan.scene, ctx.preview_w, ctx.preview_h, 1, d);
      if (!renderer->ok()) {
        sendError("cannot render: " + renderer->error());
        renderer.reset(), playing = steering = false;
        return false;
      }
    }
    return true;
  }

  /// The renderer of the scene as it is at tour time t_s (online.edits' boxes that have
  /// appeared by then); nullptr (with an error sent) when there is none.
  SceneRenderer* rendererAt(double t_s) {
    if (!ensureRenderer()) return nullptr;
    std::size_t v = 0;
    while (v < plan.edits.size() && t_s >= plan.edits[v].step * plan.op.dt_s - 1e-9) ++v;
    if (v == 0) return renderer.get();
    if (variants.size() != plan.edits.size() || variant_renderers.size() != plan.edits.size()) {  // a new plan's boxes
      variants.clear(), variant_renderers.clear();
      for (std::size_t e = 1; e <= plan.edits.size(); ++e)
        variants.push_back(sceneWithCrates(*plan.scene, plan.edits, e, plan.layout->floor_y_m));
      variant_renderers.resize(variants.size());
    }
    std::unique_ptr<SceneRenderer>& r = variant_renderers[v - 1];
    if (!r) {
      Diagnostics d;
      r = std::make_unique<SceneRenderer>(variants[v - 1], ctx.preview_w, ctx.preview_h, 1, d);
      if (!r->ok()) return sendError("cannot render: " + r->error()), r.reset(), nullptr;
    }
    return r.get();
  }

  FramePoseParams poseParams() const {
    FramePoseParams fp;
    fp.fps = tour.render.fps;
    fp.floor_y_m = plan.layout->floor_y_m;
    fp.camera_height_m = tour.camera.height_m, fp.look_at_height_m = tour.camera.look_at_height_m;
    fp.fov_y_rad = radians(tour.camera.fov_deg);
    const Vec3f size = plan.scene->bounds().size();
    fp.far_m = 2.0 * std::sqrt(size.x * size.x + size.y * size.y + size.z * size.z) + 10;
    return fp;
  }

  /// Draws the scene from `cam` with the guide at `guide`, encodes it and sends `meta` (with
  /// the guide's visible share and the frames per second achieved) and then the JPEG.
  void drawAndSend(const RenderCamera& cam, const AvatarPose& guide, double t_s, Json meta) {
    SceneRenderer* r = rendererAt(t_s);
    if (!r) return;
    const auto t0 = Clock::now();
    const AvatarMesh mesh = buildAvatar(guide);
    std::vector<uint8_t> rgb;
    const FrameStats st = r->draw(cam, &mesh, rgb);
    const auto t1 = Clock::now();
    std::vector<uint8_t> jpg;
    std::string why;
    if (!jpeg.encode(rgb.data(), ctx.preview_w, ctx.preview_h, ctx.jpeg_quality, jpg, why)) return sendError("cannot encode a frame: " + why);
    const auto now = Clock::now();
    sent_times.push_back(now);
    while (!sent_times.empty() && now - sent_times.front() > std::chrono::seconds(1)) sent_times.erase(sent_times.begin());
    meta["type"] = "frame";
    meta["visible"] = round3(st.visibleFraction());
    meta["fps"] = playing || steering ? static_cast<double>(sent_times.size()) : 0.0;
    meta["render_ms"] = round3(std::chrono::duration<double, std::milli>(t1 - t0).count());
    meta["encode_ms"] = round3(std::chrono::duration<double, std::milli>(now - t1).count());
    conn->sendText(meta.dump());
    conn->sendBinary(jpg);
  }

  void renderAndSend(int frame, const CameraPlan& cam) {
    const std::vector<FramePose> poses = framePoses(plan.walk, cam, *plan.sight, poseParams(), frame, frame + 1);
    if (poses.empty()) return;
    const FramePose& pose = poses[0];
    Json j = {{"n", frame},
              {"t", pose.t_s},
              {"guide", xz(pose.guide_u_m, pose.guide_v_m)},
              {"camera", xz(pose.camera_u_m, pose.camera_v_m)},
              {"playing", playing}};
    if (onlineActive() && exec) {
      const OnlineCounts& c = exec->counts();
      Json executed = Json::array();
      const std::vector<CameraStep>& path = exec->executedPath();
      for (; executed_sent < path.size(); ++executed_sent) executed.push_back(xz(path[executed_sent].u_m, path[executed_sent].v_m));
      j["online"] = {{"mode", online},
                     {"step", exec->currentStep()},
                     {"pushes", pushes},
                     {"accepted", c.accepted - c.zero},
                     {"refused", c.collision + c.no_return + c.speed + c.out_of_range},
                     {"collision", c.collision},
                     {"no_return", c.no_return},
                     {"speed", c.speed},
                     {"out_of_range", c.out_of_range},
                     {"last", last_result.accepted ? "accepted" : toString(last_result.reason)},
                     {"last_zero", last_result.zero_command},
                     {"executed", executed},
                     {"micros", last_result.micros}};
    }
    drawAndSend(pose.camera, pose.guide, pose.t_s, std::move(j));
  }

  // -- steering -------------------------------------------------------------------------
  /// The most steps one steering run takes (an hour at 0.1 s): the receding camera keeps
  /// the guide's states seen.
  static constexpr int kMaxSteerSteps = 36000;

  void steer(bool on) {
    if (!on) {
      if (steering) steering = false, steer_cam.reset(), sendState();
      return;
    }
    if (!planned) return sendError("plan the tour first: steering walks its map");
    stopPlaying();
    exec.reset();
    // The guide starts where the tour's clock stands, facing its way.
    const std::vector<GuideSample>& w = plan.walk.samples;
    const std::size_t k = std::min(w.size() - 1, static_cast<std::size_t>(std::lround(t_s / plan.op.dt_s)));
    steer_guide = {w[k].u_m, w[k].v_m, w[k].heading_rad};
    steer_speed = 0, steer_walked = 0, key_forward = key_turn = 0;
    steer_step = lost_steps = lost_moments = lost_run = longest_lost = 0;
    steer_us_max = 0;
    if (!walk_audit || audit_world != plan.world_key)
      walk_audit = std::make_unique<ObstacleAudit>(plan.layout->walk_grid), audit_world = plan.world_key;
    predictor = std::make_unique<ConstantTurnPredictor>();
    RecedingParams rp;
    rp.window = tour.camera.window, rp.budget_us = tour.camera.budget_us;
    steer_cam = std::make_unique<RecedingCamera>(std::vector<SightChange>{{0, plan.sight.get()}}, plan.op, preferencesOf(tour), rp, *predictor);
    steering = true;
    sendState();
    steer_next = Clock::now() + std::chrono::microseconds(static_cast<long>(plan.op.dt_s * 1e6));
    if (steerStep()) steerRender();
  }

  /// One time step of steering: the guide's move from the keys held, the receding camera's
  /// step (cheap: microseconds). False when steering ended.
  bool steerStep() {
    const double dt = plan.op.dt_s;
    const GuideSpec& g = tour.guide;
    if (steer_step > 0) {  // the guide's move over the last time step, from the keys held
      const double target = key_forward >= 0 ? key_forward * g.speed_mps : key_forward * 0.5 * g.speed_mps;
      const double dv = std::clamp(target - steer_speed, -g.acceleration_mps2 * dt, g.acceleration_mps2 * dt);
      steer_speed += dv;
      steer_guide.heading_rad = std::remainder(steer_guide.heading_rad + key_turn * radians(g.turn_rate_degps) * dt, 2 * M_PI);
      const double nu = steer_guide.u_m + steer_speed * dt * std::cos(steer_guide.heading_rad);
      const double nv = steer_guide.v_m + steer_speed * dt * std::sin(steer_guide.heading_rad);
      if (walk_audit->diskClear(nu, nv, g.radius_m)) {
        steer_walked += std::fabs(steer_speed) * dt;
        steer_guide.u_m = nu, steer_guide.v_m = nv;
      } else {
        steer_speed = 0;  // bumped into something: stands
      }
    }
    const auto t0 = Clock::now();
    const std::optional<CameraStep> c = steer_cam->step(steer_guide, -1);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!c) {
      sendError("the receding camera cannot start here: " + steer_cam->message());
      steering = false;
      sendState();
      return false;
    }
    steer_camera = *c, steer_us_last = us;
    steer_us_max = std::max(steer_us_max, us);
    const bool lost = !c->legal;
    if (lost && lost_run == 0) ++lost_moments;
    lost_run = lost ? lost_run + 1 : 0;
    lost_steps += lost, longest_lost = std::max(longest_lost, lost_run);
    if (++steer_step >= kMaxSteerSteps) {
      sendError("steering stops after an hour of the tour's time; press Steer again to go on");
      steering = false, steer_cam.reset();
      sendState();
      return false;
    }
    return true;
  }

  /// The frame of the latest steering step (steps the renderer could not keep up with are
  /// not drawn: the guide walks in real time).
  void steerRender() {
    const double dt = plan.op.dt_s;
    const CameraStep* c = &steer_camera;
    const double us = steer_us_last;
    const bool lost = !c->legal;
    const FramePoseParams fp = poseParams();
    RenderCamera rc;
    rc.eye[0] = c->u_m, rc.eye[1] = fp.floor_y_m + fp.camera_height_m, rc.eye[2] = -c->v_m;
    rc.target[0] = steer_guide.u_m, rc.target[1] = fp.floor_y_m + fp.look_at_height_m, rc.target[2] = -steer_guide.v_m;
    rc.fov_y_rad = fp.fov_y_rad, rc.far_m = fp.far_m;
    AvatarPose ap;
    ap.x_m = steer_guide.u_m, ap.y_m = fp.floor_y_m, ap.z_m = -steer_guide.v_m, ap.heading_rad = steer_guide.heading_rad;
    ap.phase_rad = M_PI * steer_walked / fp.step_length_m;
    ap.stride = std::clamp(std::fabs(steer_speed) / fp.walk_speed_mps, 0.0, 1.0);
    Json j = {{"n", steer_step - 1},
              {"t", (steer_step - 1) * dt},
              {"guide", xz(steer_guide.u_m, steer_guide.v_m)},
              {"camera", xz(c->u_m, c->v_m)},
              {"playing", true},
              {"steer", {{"in_sight", !lost}, {"lost_steps", lost_steps}, {"lost_moments", lost_moments},
                         {"longest_lost_s", longest_lost * dt}, {"step_us", round3(us)}, {"step_us_max", round3(steer_us_max)},
                         {"speed", round3(steer_speed)}}}};
    drawAndSend(rc, ap, 0, std::move(j));  // steering walks the world as it is at the start
  }

  // -- saving and rendering -------------------------------------------------------------
  /// Whether OUT/<name>.yaml or OUT/<name>/ is there (a file of an earlier run, or the user's).
  bool onDisk(const std::string& name) const {
    std::error_code ec;
    return fs::exists(fs::symlink_status(fs::path(ctx.out_dir) / (name + ".yaml"), ec)) ||
           fs::exists(fs::symlink_status(fs::path(ctx.out_dir) / name, ec));
  }

  /// This page's own name to save under, not taken yet (the page shows it in its name box):
  /// "<tour>-<n>", the first n from the session's number on that no session holds and
  /// nothing on disk uses; where it saved last once it saved. "" when none of 1,000 is free.
  std::string proposedSaveName() const {
    if (!saved_name.empty()) return saved_name;
    const std::string base = validTourName(tour.name) && tour.name.size() <= 56 ? tour.name : "tour";
    for (int n = id; n < id + 1000; ++n) {
      const std::string name = base + "-" + std::to_string(n);
      if (ctx.names->owner(name) == 0 && !onDisk(name)) return name;
    }
    return "";
  }

  /// The name a save without one takes and holds from then on: the proposed one (another
  /// page may take it between the proposal and the claim: then the next).
  std::string defaultSaveName() {
    for (int tries = 0; tries < 8; ++tries) {
      const std::string name = proposedSaveName();
      if (name.empty() || name == saved_name || ctx.names->claim(name, id)) return name;
    }
    return "";
  }

  void save(const ClientMessage& m) {
    std::string name = m.name;
    if (name.empty()) {
      name = defaultSaveName();
      if (name.empty()) return sendError("cannot save: no free name; give one", "name");
    } else if (!ctx.names->claim(name, id)) {
      return sendError("cannot save as " + name + ": another page saved under that name; choose another", "name");
    }
    const std::string path = (fs::path(ctx.out_dir) / (name + ".yaml")).string();
    Tour out = tour;
    out.online_mode = online == "off" ? "none" : online;
    std::string why;
    // writeTourFile replaces only a tour file tourgen wrote (its first line says so).
    if (!writeTourFile(out, path, why)) return sendError("cannot save: " + why, "name");
    if (!addToMarker(ctx.out_dir, name + ".yaml")) return sendError("cannot save: the output folder's marker cannot be written");
    saved_text = readSmallFile(path);
    saved_path = path, saved_name = name;
    ctx.files->putFile(name + ".yaml", path, "text/yaml; charset=utf-8");
    send({{"type", "saved"}, {"file", path}, {"url", "/files/" + name + ".yaml"}, {"name", name}});
  }

  /// A saved tour's bytes (at most 1 MiB, no link followed); nullopt when unreadable.
  static std::optional<std::string> readSmallFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    struct stat st {};
    std::optional<std::string> out;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size <= (1 << 20)) {
      std::string text(static_cast<std::size_t>(st.st_size), '\0');
      if (::read(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size())) out = std::move(text);
    }
    ::close(fd);
    return out;
  }

  void render() {
    if (saved_path.empty()) return sendError("save the tour first: the video is rendered from the saved file");
    if (job && job->running()) return sendError("a render is running already");
    // Exactly what this page saved: the file must still hold the bytes it wrote.
    if (!saved_text || readSmallFile(saved_path) != saved_text)
      return sendError("the saved tour " + saved_path + " changed on disk since this page saved it: save again, then render");
    const std::string out = (fs::path(ctx.out_dir) / saved_name).string();
    std::string why;
    job = RenderJob::start(ctx.tourgen_exe, saved_path, out, ctx.preview_w, ctx.preview_h, why);
    if (!job) return sendError("cannot start the render: " + why);
    send({{"type", "render"}, {"state", "running"}, {"done", 0}, {"total", 0}});
  }

  void pollJob() {
    if (!job) return;
    const RenderJob::Progress p = job->poll();
    if (p.state == RenderJob::State::Running) {
      if (p.done != job_done_sent) send({{"type", "render"}, {"state", "running"}, {"done", p.done}, {"total", p.total}}), job_done_sent = p.done;
      return;
    }
    Json files = Json::array();
    if (p.state == RenderJob::State::Done) {
      for (const char* f : {"tour.mp4", "tour.wrl", "tour.x3d", "map.png"}) {
        const fs::path file = fs::path(job->outDir()) / f;
        std::error_code ec;
        if (!fs::is_regular_file(file, ec)) continue;
        const std::string entry = saved_name + "/" + f;
        ctx.files->putFile(entry, file.string(), contentTypeOf(f));
        files.push_back({{"name", f}, {"url", "/files/" + entry}});
      }
    }
    send({{"type", "render"}, {"state", p.state == RenderJob::State::Done ? "done" : "failed"}, {"done", p.done}, {"total", p.total},
          {"files", files}, {"message", p.message}});
    job.reset(), job_done_sent = -1;
  }
  static const char* contentTypeOf(const std::string& f) {
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".mp4") == 0) return "video/mp4";
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".wrl") == 0) return "model/vrml";
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".x3d") == 0) return "model/x3d+xml";
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0) return "image/png";
    return "application/octet-stream";
  }

  // -- the worker -----------------------------------------------------------------------
  void handle(const ClientMessage& m) {
    switch (m.type) {
      case MessageType::Hello:
        send({{"type", "tour"}, {"tour", tourJson()}, {"session", id}, {"save_name", proposedSaveName()},
              {"limits", {{"stops", kMaxStops}, {"preferences", kMaxPreferences}, {"message_bytes", kMaxMessageBytes}}},
              {"preview", {ctx.preview_w, ctx.preview_h}}});
        if (!planned) planNow();
        else sendPlanned(0), sendMap();
        break;
      case MessageType::Edit: edit(m); break;
      case MessageType::Plan: planNow(); break;
      case MessageType::Play: play(m.speed); break;
      case MessageType::Pause: stopPlaying(); break;
      case MessageType::Seek: seek(m.t_s); break;
      case MessageType::Speed:
        if (playing) play_t0 = clockNow(), play_wall = Clock::now();
        speed = m.speed;
        sendState();
        break;
      case MessageType::Drag:
        drag_dx = m.dx, drag_dy = m.dy, dragging = true;
        if (!playing) sendError("drag during playback: the camera is modified while the tour plays");
        else if (online == "off") sendError("choose an on-line mode (safe-path or viability) to drag the camera", "online");
        else if (!onlineActive())
          sendError(!plan.edits.empty() ? "the tour's online.edits change the world during the tour: drags need a plan made in advance"
                                        : "drags modify a plan made in advance: choose planner best-first or optimal",
                    "planner");
        else if (exec) playTick(true);  // the push decides the next step now, and shows in this frame
        break;
      case MessageType::DragEnd: dragging = false, drag_dx = drag_dy = 0; break;
      case MessageType::Steer: steer(m.on); break;
      case MessageType::Key:
        key_forward = m.forward, key_turn = m.turn;
        if (!steering) sendError("steering is off: the keys walk the guide in steering mode");
        break;
      case MessageType::Save: save(m); break;
      case MessageType::Render: render(); break;
    }
  }

  void run() {
    for (;;) {
      std::deque<ClientMessage> batch;
      {
        std::unique_lock<std::mutex> lock(mu);
        const auto until = steering ? steer_next
                           : playing ? nextFrameDue()
                           : job     ? Clock::now() + std::chrono::milliseconds(250)
                                     : Clock::time_point::max();
        auto ready = [&] { return stopping || !queue.empty(); };
        if (until == Clock::time_point::max()) cv.wait(lock, ready);
        else cv.wait_until(lock, until, ready);
        if (stopping) break;
        batch.swap(queue);
      }
      try {
        work(batch);
      } catch (const std::exception& e) {
        fail(e.what());
        break;
      } catch (...) {
        fail("unknown exception");
        break;
      }
    }
    if (job) job->cancel();
    if (!map_name.empty()) ctx.files->remove(map_name);
    renderer.reset();
    gl.reset();
  }

  /// An error of the session's own: said to its page, then the session and its connection
  /// end (other pages and the server go on).
  void fail(const std::string& what) {
    {
      std::lock_guard<std::mutex> lock(mu);
      failed = true;
    }
    try {
      sendError("internal error in this page's session (" + what + "): the session ends; reload the page to start again");
    } catch (...) {
    }
    conn->close();
  }

  /// The worker's turn: the messages in the order they came, then the clock's work.
  void work(const std::deque<ClientMessage>& batch) {
    for (const ClientMessage& m : batch) handle(m);
    if (playing) playTick(false);
    if (steering && Clock::now() >= steer_next) {
      // Every time step the clock passed is walked (at most 20 at once: after a stall the
      // clock starts again from now); only the last is drawn.
      const auto dt = std::chrono::microseconds(static_cast<long>(plan.op.dt_s * 1e6));
      int n = 0;
      for (; steering && Clock::now() >= steer_next && n < 20; ++n) {
        steer_next += dt;
        if (!steerStep()) break;
      }
      if (steering && Clock::now() >= steer_next) steer_next = Clock::now() + dt;
      if (steering && n) steerRender();
    }
    pollJob();
  }

  bool onText(std::string_view text);

  Clock::time_point nextFrameDue() const {
    const double fps = tour.render.fps;
    const double next_t = (last_frame + 1) / fps;
    const double wait_s = std::max(0.0, (next_t - clockNow()) / speed);
    return Clock::now() + std::chrono::microseconds(static_cast<long>(wait_s * 1e6));
  }
};

Session::Session(const ServeContext& ctx, std::shared_ptr<Connection> conn, int id)
    : impl_(std::make_unique<Impl>(ctx, std::move(conn), id)) {
  impl_->worker = std::thread([this] { impl_->run(); });
}

Session::~Session() { stop(); }

void Session::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  if (impl_->worker.joinable()) impl_->worker.join();
}

bool Session::onText(std::string_view text) {
  try {
    return impl_->onText(text);
  } catch (const std::exception& e) {
    impl_->fail(e.what());
  } catch (...) {
    impl_->fail("unknown exception");
  }
  return false;
}

bool Session::Impl::onText(std::string_view text) {
  Impl& s = *this;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    if (s.failed) return false;
  }
  if (text.size() > kMaxMessageBytes) {
    s.sendError("the message is " + std::to_string(text.size()) + " bytes; at most " + std::to_string(kMaxMessageBytes) +
                " are taken: closing the connection");
    return false;
  }
  std::string why, field;
  std::optional<ClientMessage> m = parseClientMessage(text, why, field);
  if (!m) {
    s.sendError(why, field);
    std::lock_guard<std::mutex> lock(s.mu);
    return ++s.refusals <= kMaxRefusals;
  }
  bool dropped = false, keep = true;
  const MessageType type = m->type;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    if (type == MessageType::Drag && !s.queue.empty() && s.queue.back().type == MessageType::Drag) {
      s.queue.back() = std::move(*m);  // the latest of consecutive drags: nothing overtakes
    } else if (s.queue.size() >= kMaxQueued) {
      dropped = true, keep = ++s.refusals <= kMaxRefusals;
    } else {
      s.queue.push_back(std::move(*m));
    }
  }
  if (dropped) {  // said outside the lock: a client that does not read blocks only this thread
    s.sendError(std::string("too many messages waiting (") + std::to_string(kMaxQueued) + "); this " + toString(type) +
                " was dropped" + (keep ? "" : ": closing the connection"));
    return keep;
  }
  s.cv.notify_all();
  return true;
}

}  // namespace tourgen::serve
