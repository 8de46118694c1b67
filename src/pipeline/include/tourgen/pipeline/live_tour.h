#pragma once
// A tour edited and played live (tourgen serve's page): its own copy of the tour as edited,
// plans made by the pipeline of `tourgen plan` on a copy of a world loaded once, the camera
// dragged through the on-line executor while the tour plays, the guide steered by hand with
// the receding camera following, frames rendered and JPEG-encoded, the tour saved. The
// caller keeps the clock: it says which frame is due and when a steering step is.
// Not thread-safe: one thread drives a LiveTour (its renderer's GL context is that thread's).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/layout/layout.h"
#include "tourgen/pipeline/frame_poses.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/tour_edit.h"
#include "tourgen/scene/scene.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

/// The model and its layouts, loaded and sliced once, before any other thread exists: the
/// model reader forks (scene/isolation.h), and a fork beside running threads can leave the
/// child waiting on a lock one of them held. Live tours copy it.
struct LiveWorld {
  Scene scene;
  Layout layout;
  std::string key;  ///< worldKeyOf(tour): a live tour must slice the same world
};

/// Loads and slices the model of `tour`; nullptr with one error in `diag`.
std::shared_ptr<const LiveWorld> loadLiveWorld(const Tour& tour, Diagnostics& diag);

/// A frame drawn and encoded (LiveTour::drawFrame, drawSteering).
struct LiveImage {
  bool ok = false;
  std::vector<uint8_t> jpeg;
  double visible = 0;  ///< the guide's visible share (FrameStats::visibleFraction)
  double render_ms = 0, encode_ms = 0;
  std::string error;            ///< when not ok: the sentence for the user
  bool no_renderer = false;     ///< not ok because there is no renderer at all: playing cannot go on
};

/// Steering's figures at the latest step (LiveTour::steerStatus).
struct SteerStatus {
  int step = 0;  ///< steps taken; the latest is step - 1, at (step - 1) * dt
  double guide_u_m = 0, guide_v_m = 0, camera_u_m = 0, camera_v_m = 0, speed_mps = 0;
  bool in_sight = true;  ///< the camera's latest step is legal
  int lost_steps = 0, lost_moments = 0, longest_lost_steps = 0;
  double step_us = 0, step_us_max = 0;  ///< the receding camera's step [µs]
};

class LiveTour {
 public:
  /// Lines given to the edited tour's parts, so that the planner's one message (which names
  /// a line) says which stop or window it is about: start, the stops as a whole, stop k at
  /// kStopLine0 + k, window k at kPreferenceLine0 + k.
  static constexpr int kStartLine = 900, kStopsLine = 950, kStopLine0 = 1000, kPreferenceLine0 = 2000;
  /// The most steps one steering run takes (an hour at 0.1 s).
  static constexpr int kMaxSteerSteps = 36000;

  /// `base` as the page starts with it; `world` its model, loaded (may be null until plan());
  /// frames of width_px x height_px at JPEG quality `jpeg_quality`.
  LiveTour(const Tour& base, std::shared_ptr<const LiveWorld> world, int width_px, int height_px, int jpeg_quality);
  ~LiveTour();
  LiveTour(const LiveTour&) = delete;
  LiveTour& operator=(const LiveTour&) = delete;

  /// The tour as edited (its online mode is none: drags go through this class's executor).
  const Tour& tour() const;
  /// The drag's executor: "none", "safe-path" or "viability" (the tour's words).
  const std::string& onlineMode() const;
  bool planned() const;
  /// The last plan (its diagnostics when it failed).
  const PlannedTour& plan() const;
  double duration_s() const;  ///< the planned walk's length in time; 0 unplanned
  int frames() const;         ///< frames of the planned walk at the tour's render.fps; 0 unplanned
  double dt_s() const;        ///< the plan's time step

  /// Replaces the parts `e` gives; a running executor is dropped.
  void edit(const TourEdit& e);

  /// Plans the tour as edited (checkTourWork, then planTour on the world's copy; the world is
  /// kept between plans). Drops the executor and the edits' renderers. nullopt with `why` when
  /// the tour asks for another world than the one given (nothing planned).
  std::optional<PipelineStatus> plan(std::string& why);

  /// The map's picture (SVG) of the plan's walk layout, with the boxes that appear, and where
  /// the map frame lies in it.
  struct Map {
    std::string svg;
    double scale_px_per_m = 1, left_px = 0, top_px = 0, u0_m = 0, v_top_m = 0, width_px = 0, height_px = 0;
  };
  bool map(Map& out, std::string& why) const;

  /// Whether drags go through the executor: an online mode, and a plan made in advance by
  /// best-first or optimal in a world that does not change (as `tourgen plan` refuses
  /// online.mode with online.edits).
  bool dragsApply() const;
  /// Why a drag does nothing ("" when dragsApply()), and the edit's field to change.
  std::string whyNoDrags(std::string& field) const;
  /// The executor placed at time t_s (made for the current plan when there is none, started
  /// again from the plan when t_s lies behind it, then stepped without pushes). True when
  /// drags do not apply; false with `why` when the executor refuses the plan (the online
  /// mode is then none).
  bool seek(double t_s, std::string& why);
  /// The drag's offset from where it began, in picture widths and heights (-1 .. 1): right =
  /// farther (l), up = more alpha; a push of one index step each way beyond a dead zone.
  /// height: up = one height level higher instead of more alpha (the page's Shift-drag; a
  /// camera with one level refuses it as out of range).
  void drag(double dx, double dy, bool height = false);
  void endDrag();
  bool executing() const;  ///< dragsApply() and an executor is made

  /// The pose of frame n of the tour (clamped to its frames). While executing, the executor
  /// steps first up to the frame's time (during a drag, one step past it, with the drag's
  /// push), and the camera is the executed path then the safe path. nullopt unplanned.
  std::optional<FramePose> playFrame(int n);
  /// The executor's figures (executing() only).
  const OnlineCounts& executorCounts() const;
  const OnlineStepResult& lastExecuted() const;
  int executorStep() const;
  int pushes() const;  ///< steps executed with a push, since the executor was made
  /// The executed path's positions not returned yet (all of them after a new executor).
  std::vector<std::pair<double, double>> takeExecuted();

  /// Starts steering from the planned walk where t_s falls, facing its way, the receding
  /// camera following; drops the executor. False with `why` when unplanned.
  bool startSteering(double t_s, std::string& why);
  void stopSteering();
  bool steering() const;
  void steerKeys(double forward, double turn);
  /// One time step: the guide moves from the keys held (guide/steering.h), the receding
  /// camera steps. False with `why` when steering ended (the camera found no start, or
  /// kMaxSteerSteps were taken).
  bool steerStep(std::string& why);
  SteerStatus steerStatus() const;
  /// The latest steering step's pose (the frame of its camera and guide).
  FramePose steeringFrame() const;

  /// Frame `pose` drawn in the scene as it is at pose.t_s (the boxes of online.edits that
  /// appeared by then) and encoded. A missing renderer stops steering too.
  LiveImage drawFrame(const FramePose& pose);
  /// A steering frame: steering walks the world as it is at the start.
  LiveImage drawSteering(const FramePose& pose);
  /// Ends the renderer and its GL context (on the thread that drew).
  void releaseRenderer();

  /// Writes the tour as edited, with its online mode, to `path` (tour/tour_write.h).
  bool save(const std::string& path, std::string& why) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tourgen
