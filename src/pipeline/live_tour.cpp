// A tour edited and played live (live_tour.h): the page's tour, its plans, the executor its
// drags go through, the steered guide and its receding camera, the frames.
#include "tourgen/pipeline/live_tour.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/guide/steering.h"
#include "tourgen/layout/audit.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/pipeline/world_edits.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/tour/tour_write.h"
#include "tourgen/video/jpeg_io.h"

namespace tourgen {
using Clock = std::chrono::steady_clock;

std::shared_ptr<const LiveWorld> loadLiveWorld(const Tour& tour, Diagnostics& diag) {
  auto world = std::make_shared<LiveWorld>();
  std::optional<Scene> scene = loadScene(tour.model, loadOptionsOf(tour), diag);
  if (!scene) {
    if (!diag.hasErrors()) diag.error(tour.model, 0, "the model could not be loaded");
    return nullptr;
  }
  std::optional<Layout> layout = buildLayout(*scene, layoutOptionsOf(tour), diag);
  if (!layout) {
    if (!diag.hasErrors()) diag.error(tour.model, 0, "the model could not be sliced");
    return nullptr;
  }
  world->scene = std::move(*scene), world->layout = std::move(*layout), world->key = worldKeyOf(tour);
  return world;
}

struct LiveTour::Impl {
  std::shared_ptr<const LiveWorld> world;
  int width_px = 0, height_px = 0, jpeg_quality = 80;
  Tour tour;
  std::string online = "none";
  PlannedTour plan;
  bool planned = false;
  // Rendering (made on the driving thread when first needed). online.edits: the scene with
  // the boxes that have appeared by then (as render draws it), one renderer each, made when
  // first shown; variant 0 is `renderer`.
  std::unique_ptr<GLContext> gl;
  std::unique_ptr<SceneRenderer> renderer;
  std::vector<Scene> variants;
  std::vector<std::unique_ptr<SceneRenderer>> variant_renderers;
  std::string renderer_world, audit_world;  // the world (PlannedTour::world_key) each was made for
  // The model with world.movers as moving objects (movers.h), when the tour has movers: what
  // the renderers draw; made for the world and movers in drawn_key.
  std::optional<Scene> with_movers;
  std::string drawn_key;

  /// The scene the preview draws: the plan's, with the tour's movers added.
  const Scene& drawnScene() {
    const std::vector<MoverSpec>& movers = plan.tour->world.movers;
    if (movers.empty()) return with_movers.reset(), drawn_key.clear(), *plan.scene;
    const std::string key = plan.world_key + '\x1d' + moversKey(movers);
    if (!with_movers || drawn_key != key) {
      with_movers.emplace(*plan.scene);
      addMoversToScene(movers, plan.layout->floor_y_m, *with_movers);
      drawn_key = key;
    }
    return *with_movers;
  }
  JpegEncoder jpeg;
  // On-line execution during playback
  std::unique_ptr<OnlineExecutor> exec;
  CameraPlan camera_as_dragged;  // executed + safe path, with view angles
  double drag_dx = 0, drag_dy = 0;
  bool dragging = false, drag_height = false;
  int pushes = 0;
  OnlineStepResult last_result;
  std::size_t executed_taken = 0;
  // Steering: the guide walked by the keys (unknown in advance), the receding camera
  // following it, one step per time step of the tour's clock.
  bool steering = false;
  SteeringKeys keys;
  SteeredGuide guide;
  GuideParams guide_limits;
  std::unique_ptr<ConstantTurnPredictor> predictor;
  std::unique_ptr<RecedingCamera> steer_cam;
  std::unique_ptr<ObstacleAudit> walk_audit;
  int steer_step = 0, lost_steps = 0, lost_moments = 0, lost_run = 0, longest_lost = 0;
  double steer_us_max = 0, steer_us_last = 0;
  CameraStep steer_camera;  // the camera at the last steering step
  double steer_start_s = 0;  // the tour time steering started at

  bool dragsApply() const {
    return online != "none" && planned && plan.camera_as_executed.kind != PlannerKind::Reactive &&
           plan.camera_as_executed.kind != PlannerKind::Receding && plan.edits.empty();
  }

  // -- the executor ---------------------------------------------------------------------
  /// The executor for the current plan, fast-forwarded (no pushes) to step `k`.
  bool placeExecutor(int k, std::string& why) {
    if (exec && exec->currentStep() > k) exec.reset();  // seeking back: start again from the plan
    if (!exec) {
      const CameraPlan& raw = plan.smoothed ? plan.camera_before_smoothing : plan.camera_as_executed;
      exec = std::make_unique<OnlineExecutor>(raw, *plan.sight, plan.target, plan.op, preferencesOf(*plan.tour),
                                              online == "viability" ? OnlineMode::Viability : OnlineMode::Paper);
      if (!exec->ready()) {
        why = "the on-line executor refuses the plan: " + exec->message();
        exec.reset();
        online = "none";
        return false;
      }
      executed_taken = 0, pushes = 0;
      last_result = OnlineStepResult{};
    }
    while (exec->currentStep() < k && exec->currentStep() < exec->steps() - 1) last_result = exec->step({0, 0});
    rebuildDraggedCamera();
    return true;
  }

  /// The camera the frames show while executing: the executed path, then the safe path.
  void rebuildDraggedCamera() {
    camera_as_dragged = plan.smoothed ? plan.camera_before_smoothing : plan.camera_as_executed;
    std::vector<CameraStep> steps = exec->executedPath();
    const std::vector<CameraStep> safe = exec->safePath();
    for (std::size_t k = 1; k < safe.size(); ++k) steps.push_back(safe[k]);
    camera_as_dragged.steps = std::move(steps);
    const double max_beta = maxViewAngle(tour, width_px, height_px);
    viewAngles(camera_as_dragged, plan.target, plan.op, max_beta, radians(tour.camera.framing_deg), false);
  }

  /// One execution step with the drag's command (paper §5: horizontal = l, vertical = α, or
  /// with Shift the height).
  void executeStep() {
    OnlineCommand u;
    const double dead = 0.02;  // the page times a drag from its first message beyond this
    if (dragging) {
      u.dl_m = (drag_dx > dead ? 1 : drag_dx < -dead ? -1 : 0) * plan.op.l_step_m;
      const int up = drag_dy < -dead ? 1 : drag_dy > dead ? -1 : 0;
      if (drag_height) u.dh_m = up * plan.op.h_step_m;
      else u.dalpha_rad = up * plan.op.alpha_step_rad;
    }
    if (u.dl_m != 0 || u.dalpha_rad != 0 || u.dh_m != 0) ++pushes;
    last_result = exec->step(u);
    rebuildDraggedCamera();
  }

  // -- frames ---------------------------------------------------------------------------
  FramePoseParams poseParams() const {
    FramePoseParams fp;
    fp.fps = tour.render.fps;
    fp.floor_y_m = plan.layout->floor_y_m;
    fp.look_at_height_m = tour.camera.look_at_height_m;  // the camera's own height: each step's h_m
    fp.fov_y_rad = radians(tour.camera.fov_deg);
    const Vec3f size = plan.scene->bounds().size();
    fp.far_m = 2.0 * std::sqrt(size.x * size.x + size.y * size.y + size.z * size.z) + 10;
    return fp;
  }

  /// The renderer, made when first needed; nullptr (with the reason in `img`) when there is
  /// no GL or the scene cannot be drawn.
  SceneRenderer* baseRenderer(LiveImage& img) {
    if (!gl) {
      std::string why;
      gl = GLContext::create(why);
      if (!gl) return img.error = "cannot render: " + why, img.no_renderer = true, steering = false, nullptr;
    }
    const Scene& drawn = drawnScene();
    const std::string world = plan.world_key + '\x1d' + drawn_key;
    if (renderer && renderer_world != world) renderer.reset(), variants.clear(), variant_renderers.clear();  // the model or movers changed
    if (!renderer) {
      renderer_world = world;
      Diagnostics d;
      renderer = std::make_unique<SceneRenderer>(drawn, width_px, height_px, 1, d);
      if (!renderer->ok()) {
        img.error = "cannot render: " + renderer->error(), img.no_renderer = true;
        renderer.reset(), steering = false;
        return nullptr;
      }
    }
    return renderer.get();
  }

  /// The renderer of the scene as it is at tour time t_s (online.edits' boxes that have
  /// appeared by then); nullptr (with the reason in `img`) when there is none.
  SceneRenderer* rendererAt(double t_s, LiveImage& img) {
    SceneRenderer* base = baseRenderer(img);
    if (!base) return nullptr;
    std::size_t v = 0;
    while (v < plan.edits.size() && t_s >= plan.edits[v].step * plan.op.dt_s - 1e-9) ++v;
    if (v == 0) return base;
    if (variants.size() != plan.edits.size() || variant_renderers.size() != plan.edits.size()) {  // a new plan's boxes
      variants.clear(), variant_renderers.clear();
      for (std::size_t e = 1; e <= plan.edits.size(); ++e)
        variants.push_back(sceneWithCrates(drawnScene(), plan.edits, e, plan.layout->floor_y_m));
      variant_renderers.resize(variants.size());
    }
    std::unique_ptr<SceneRenderer>& r = variant_renderers[v - 1];
    if (!r) {
      Diagnostics d;
      r = std::make_unique<SceneRenderer>(variants[v - 1], width_px, height_px, 1, d);
      if (!r->ok()) return img.error = "cannot render: " + r->error(), r.reset(), nullptr;
    }
    return r.get();
  }

  /// A frame: the scene copy of tour time t_s (online.edits), the model's own animation at
  /// world time world_t_s.
  LiveImage draw(const RenderCamera& cam, const AvatarPose& guide_pose, double t_s, double world_t_s) {
    LiveImage img;
    SceneRenderer* r = rendererAt(t_s, img);
    if (!r) return img;
    const auto t0 = Clock::now();
    const AvatarMesh mesh = buildAvatar(guide_pose);
    r->setWorldTime(world_t_s);
    std::vector<uint8_t> rgb;
    const FrameStats st = r->draw(cam, &mesh, rgb);
    const auto t1 = Clock::now();
    std::string why;
    if (!jpeg.encode(rgb.data(), width_px, height_px, jpeg_quality, img.jpeg, why)) {
      img.error = "cannot encode a frame: " + why;
      return img;
    }
    const auto t2 = Clock::now();
    img.ok = true;
    img.visible = st.visibleFraction();
    img.render_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    img.encode_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    return img;
  }

  // -- steering -------------------------------------------------------------------------
  void startSteering(double t_s) {
    exec.reset();
    // The guide starts where the tour's clock stands, facing its way.
    const std::vector<GuideSample>& w = plan.walk.samples;
    const std::size_t k = std::min(w.size() - 1, static_cast<std::size_t>(std::lround(t_s / plan.op.dt_s)));
    guide = SteeredGuide{w[k].u_m, w[k].v_m, w[k].heading_rad, 0, 0};
    steer_start_s = std::isfinite(t_s) ? t_s : 0;
    keys = SteeringKeys{};
    guide_limits = guideParamsOf(tour);
    steer_step = lost_steps = lost_moments = lost_run = longest_lost = 0;
    steer_us_max = 0;
    if (!walk_audit || audit_world != plan.world_key)
      walk_audit = std::make_unique<ObstacleAudit>(plan.layout->walk_grid), audit_world = plan.world_key;
    predictor = std::make_unique<ConstantTurnPredictor>();
    RecedingParams rp;
    rp.window = tour.camera.window, rp.budget_us = tour.camera.budget_us;
    steer_cam = std::make_unique<RecedingCamera>(std::vector<SightChange>{{0, plan.sight.get()}}, plan.op, preferencesOf(tour),
                                                 rp, *predictor);
    steering = true;
  }

  bool steerStep(std::string& why) {
    if (steer_step > 0) steerGuide(guide, keys, guide_limits, plan.op.dt_s, *walk_audit);  // the keys' move over the last step
    const auto t0 = Clock::now();
    const std::optional<CameraStep> c = steer_cam->step(TargetState{guide.u_m, guide.v_m, guide.heading_rad}, -1);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!c) {
      why = "the receding camera cannot start here: " + steer_cam->message();
      steering = false;
      return false;
    }
    if (!std::isfinite(c->h_m)) {  // the frame's eye is at the step's height
      why = "internal error: the receding camera's step has no planned height (h_m is not a number)";
      steering = false, steer_cam.reset();
      return false;
    }
    steer_camera = *c, steer_us_last = us;
    steer_us_max = std::max(steer_us_max, us);
    const bool lost = !c->legal;
    if (lost && lost_run == 0) ++lost_moments;
    lost_run = lost ? lost_run + 1 : 0;
    lost_steps += lost, longest_lost = std::max(longest_lost, lost_run);
    if (++steer_step >= kMaxSteerSteps) {
      why = "steering stops after an hour of the tour's time; press Steer again to go on";
      steering = false, steer_cam.reset();
      return false;
    }
    return true;
  }

  FramePose steeringFrame() const {
    const FramePoseParams fp = poseParams();
    const CameraStep& c = steer_camera;
    FramePose p;
    p.t_s = (steer_step - 1) * plan.op.dt_s;
    RenderCamera& rc = p.camera;
    rc.eye[0] = c.u_m, rc.eye[1] = fp.floor_y_m + c.h_m, rc.eye[2] = -c.v_m;  // steerStep checked h_m
    rc.target[0] = guide.u_m, rc.target[1] = fp.floor_y_m + fp.look_at_height_m, rc.target[2] = -guide.v_m;
    rc.fov_y_rad = fp.fov_y_rad, rc.far_m = fp.far_m;
    AvatarPose& ap = p.guide;
    ap.x_m = guide.u_m, ap.y_m = fp.floor_y_m, ap.z_m = -guide.v_m, ap.heading_rad = guide.heading_rad;
    ap.phase_rad = M_PI * guide.walked_m / fp.step_length_m;
    ap.stride = std::clamp(std::fabs(guide.speed_mps) / fp.walk_speed_mps, 0.0, 1.0);
    p.camera_u_m = c.u_m, p.camera_v_m = c.v_m, p.guide_u_m = guide.u_m, p.guide_v_m = guide.v_m, p.camera_h_m = c.h_m;
    return p;
  }
};

LiveTour::LiveTour(const Tour& base, std::shared_ptr<const LiveWorld> world, int width_px, int height_px, int jpeg_quality)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.world = std::move(world);
  m.width_px = width_px, m.height_px = height_px, m.jpeg_quality = jpeg_quality;
  m.tour = base;
  m.online = m.tour.online_mode;
  m.tour.online_mode = "none";  // this class's executor runs the drags, not the pipeline's
  m.tour.online_commands.clear();
}

LiveTour::~LiveTour() = default;

const Tour& LiveTour::tour() const { return impl_->tour; }
const std::string& LiveTour::onlineMode() const { return impl_->online; }
bool LiveTour::planned() const { return impl_->planned; }
const PlannedTour& LiveTour::plan() const { return impl_->plan; }
double LiveTour::dt_s() const { return impl_->plan.op.dt_s; }

double LiveTour::duration_s() const {
  const Impl& m = *impl_;
  return m.planned && !m.plan.walk.samples.empty() ? m.plan.walk.samples.back().t_s : 0;
}

int LiveTour::frames() const { return impl_->planned ? frameCount(impl_->plan.walk, impl_->tour.render.fps) : 0; }

void LiveTour::edit(const TourEdit& e) {
  Tour& tour = impl_->tour;
  if (e.stops) {
    std::vector<TourStop> next;
    for (std::size_t k = 0; k < e.stops->size(); ++k) {
      const TourEdit::Stop& es = (*e.stops)[k];
      TourStop s;
      s.x_m = es.x_m, s.z_m = es.z_m, s.dwell_s = es.dwell_s;
      s.label = es.label.empty() ? "Stop " + std::to_string(k + 1) : es.label;
      s.line = kStopLine0 + static_cast<int>(k);
      // A stop left where it was keeps the point it faces; a moved one faces its way.
      if (k < tour.guide.stops.size() && tour.guide.stops[k].x_m == es.x_m && tour.guide.stops[k].z_m == es.z_m)
        s.face_xz_m = tour.guide.stops[k].face_xz_m;
      next.push_back(std::move(s));
    }
    tour.guide.stops = std::move(next);
    tour.guide.stops_line = kStopsLine;
  }
  if (e.start) {
    tour.guide.start_x_m = e.start->x_m, tour.guide.start_z_m = e.start->z_m;
    if (e.start->heading_given) tour.guide.start_heading_deg = std::remainder(e.start->heading_deg, 360.0);
    tour.guide.start_line = kStartLine;
  }
  if (e.preferences) {
    tour.preferences.clear();
    for (std::size_t k = 0; k < e.preferences->size(); ++k) {
      const TourEdit::Preference& ep = (*e.preferences)[k];
      PreferenceWindow w;
      w.from_s = ep.from_s, w.to_s = ep.to_s;
      w.l0_m = ep.l0_m.value_or(tour.camera.l_neutral_m), w.alpha0_deg = ep.alpha0_deg.value_or(0);
      std::copy(ep.w, ep.w + 4, w.w);
      w.h0_m = ep.h0_m.value_or(tour.camera.height_neutral_m), w.w5 = ep.w5.value_or(1);
      w.line = kPreferenceLine0 + static_cast<int>(k);
      tour.preferences.push_back(w);
    }
  }
  if (e.planner) tour.planner = *e.planner;
  if (e.online) impl_->online = *e.online;
  impl_->exec.reset();
}

std::optional<PipelineStatus> LiveTour::plan(std::string& why) {
  Impl& m = *impl_;
  m.variants.clear(), m.variant_renderers.clear();
  m.steering = false, m.steer_cam.reset();  // it follows the plan's sight index
  m.exec.reset();
  // The world, copied once: planWalk keeps it while the world key is the same, so no live
  // tour ever loads a model (see LiveWorld).
  if (!m.world || worldKeyOf(m.tour) != m.world->key) return why = "internal error: the tour asks for another model or layout", std::nullopt;
  PlannedTour& plan = m.plan;
  if (!plan.scene || plan.world_key != m.world->key) {
    plan.dm.reset(), plan.sight.reset();
    plan.scene = m.world->scene, plan.layout = m.world->layout, plan.world_key = m.world->key, plan.dm_key.clear();
  }
  keepWorldOnly(plan);
  plan.tour_path = m.tour.file;
  plan.t_all = Clock::now();
  plan.tour = m.tour;
  plan.inputs = {m.tour.file, m.tour.model};
  PipelineOptions opts;
  opts.frame_width_px = m.width_px, opts.frame_height_px = m.height_px;
  // The page's edits estimated like a tour file's before any leg is planned (tour_setup.h).
  PipelineStatus status =
      checkTourWork(m.tour, opts.planner, false, plan.diag) ? planTour(opts, plan) : PipelineStatus::BadInput;
  // The frames show the camera at its planned heights: a plan without them is not shown.
  if (const std::string bad = cameraHeightsError(plan.camera_as_executed); status == PipelineStatus::Ok && !bad.empty())
    plan.diag.error(plan.tour_path, 0, bad), status = PipelineStatus::Internal;
  m.planned = status == PipelineStatus::Ok;
  return status;
}

bool LiveTour::map(Map& out, std::string& why) const {
  const PlannedTour& plan = impl_->plan;
  MapPicture pic;
  pic.title = impl_->tour.name;
  pic.max_size_px = 1400;
  for (const PlannedTour::AppearingBox& b : plan.edits) {  // online.edits, as map.svg draws them
    char label[160];
    std::snprintf(label, sizeof label, "%s from %.1f s", b.label.c_str(), b.at_s);
    pic.boxes.push_back({b.u0_m, b.v0_m, b.u1_m, b.v1_m, label});
  }
  if (!mapSvg(*plan.layout, pic, out.svg, why)) return false;
  const MapView v = mapViewOf(*plan.layout, pic);
  out.scale_px_per_m = v.scale_px_per_m, out.left_px = v.left_px, out.top_px = v.top_px, out.u0_m = v.u0_m;
  out.v_top_m = v.v_top_m, out.width_px = v.width_px, out.height_px = v.height_px;
  return true;
}

bool LiveTour::dragsApply() const { return impl_->dragsApply(); }

std::string LiveTour::whyNoDrags(std::string& field) const {
  const Impl& m = *impl_;
  if (m.online == "none") return field = "online", "choose an on-line mode (safe-path or viability) to drag the camera";
  if (m.dragsApply()) return "";
  field = "planner";
  return !m.plan.edits.empty() ? "the tour's online.edits change the world during the tour: drags need a plan made in advance"
                               : "drags modify a plan made in advance: choose planner best-first or optimal";
}

bool LiveTour::seek(double t_s, std::string& why) {
  if (!impl_->dragsApply()) return true;
  return impl_->placeExecutor(static_cast<int>(std::floor(t_s / impl_->plan.op.dt_s)), why);
}

void LiveTour::drag(double dx, double dy, bool height) {
  impl_->drag_dx = dx, impl_->drag_dy = dy, impl_->drag_height = height, impl_->dragging = true;
}
void LiveTour::endDrag() { impl_->dragging = impl_->drag_height = false, impl_->drag_dx = impl_->drag_dy = 0; }
bool LiveTour::executing() const { return impl_->dragsApply() && impl_->exec; }

std::optional<FramePose> LiveTour::playFrame(int n) {
  Impl& m = *impl_;
  if (!m.planned) return std::nullopt;
  const CameraPlan* cam = &m.plan.camera_as_executed;
  if (executing()) {
    // Without a drag the steps are decided as the clock reaches them: the frames between
    // step k and k + 1 go towards the safe path's k + 1, which is what a step without a
    // push executes. During a drag the step after the frame's time is decided before the
    // frame is drawn, with the drag's push: a drag that starts between two steps changes
    // the very next frame.
    const int now_step = static_cast<int>(std::floor(n / m.tour.render.fps / m.plan.op.dt_s + 1e-9));
    const int need = std::min(m.exec->steps() - 1, now_step + (m.dragging ? 1 : 0));
    while (m.exec->currentStep() < need) m.executeStep();
    cam = &m.camera_as_dragged;
  }
  const std::vector<FramePose> poses = framePoses(m.plan.walk, *cam, *m.plan.sight, m.poseParams(), n, n + 1);
  if (poses.empty()) return std::nullopt;
  return poses[0];
}

const OnlineCounts& LiveTour::executorCounts() const { return impl_->exec->counts(); }
const OnlineStepResult& LiveTour::lastExecuted() const { return impl_->last_result; }
int LiveTour::executorStep() const { return impl_->exec->currentStep(); }
int LiveTour::pushes() const { return impl_->pushes; }

std::vector<std::pair<double, double>> LiveTour::takeExecuted() {
  Impl& m = *impl_;
  std::vector<std::pair<double, double>> out;
  if (!m.exec) return out;
  const std::vector<CameraStep>& path = m.exec->executedPath();
  for (; m.executed_taken < path.size(); ++m.executed_taken) out.emplace_back(path[m.executed_taken].u_m, path[m.executed_taken].v_m);
  return out;
}

bool LiveTour::startSteering(double t_s, std::string& why) {
  if (!impl_->planned) return why = "plan the tour first: steering walks its map", false;
  impl_->startSteering(t_s);
  return true;
}

void LiveTour::stopSteering() { impl_->steering = false, impl_->steer_cam.reset(); }
bool LiveTour::steering() const { return impl_->steering; }
void LiveTour::steerKeys(double forward, double turn) { impl_->keys = SteeringKeys{forward, turn}; }
bool LiveTour::steerStep(std::string& why) { return impl_->steerStep(why); }
FramePose LiveTour::steeringFrame() const { return impl_->steeringFrame(); }

SteerStatus LiveTour::steerStatus() const {
  const Impl& m = *impl_;
  SteerStatus s;
  s.step = m.steer_step;
  s.guide_u_m = m.guide.u_m, s.guide_v_m = m.guide.v_m, s.speed_mps = m.guide.speed_mps;
  s.camera_u_m = m.steer_camera.u_m, s.camera_v_m = m.steer_camera.v_m;
  s.in_sight = m.steer_camera.legal;
  s.lost_steps = m.lost_steps, s.lost_moments = m.lost_moments, s.longest_lost_steps = m.longest_lost;
  s.step_us = m.steer_us_last, s.step_us_max = m.steer_us_max;
  return s;
}

LiveImage LiveTour::drawFrame(const FramePose& pose) {
  return impl_->draw(pose.camera, pose.guide, pose.t_s, pose.t_s + impl_->tour.world.time_offset_s);
}
// Steering draws the model without online.edits' boxes; its clock runs on from the tour
// time steering started at.
LiveImage LiveTour::drawSteering(const FramePose& pose) {
  return impl_->draw(pose.camera, pose.guide, 0, impl_->steer_start_s + pose.t_s + impl_->tour.world.time_offset_s);
}

void LiveTour::releaseRenderer() {
  impl_->variant_renderers.clear();
  impl_->renderer.reset();
  impl_->gl.reset();
}

bool LiveTour::save(const std::string& path, std::string& why) const {
  Tour out = impl_->tour;
  out.online_mode = impl_->online;
  // writeTourFile replaces only a tour file tourgen wrote (its first line says so).
  return writeTourFile(out, path, why);
}

}  // namespace tourgen
