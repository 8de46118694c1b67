#pragma once
// The receding-horizon camera (paper §6): the guide's motion is not known in advance. At
// each execution step the camera knows the guide's past and present only; it predicts the
// next `window` steps (GuidePredictor), searches CT'' over that window with the planners'
// legality and equation (1) — best-first, as the paper's planner, from the camera's real
// position — executes the first move, and repeats. Visibility can then no longer be
// guaranteed (the guide may not go where predicted): a step whose line of sight to the
// real guide is blocked is recorded as occluded.
//
// What is guaranteed, whatever the guide does (exact, in the world, against the camera's
// real positions and the layout in force at each step):
//  - no move is longer than stepLimit_m(v_max, dt) (speed_limit.h, the one v_max predicate);
//  - the camera's disk is in no obstacle. Precondition: no obstacle appears over the camera
//    where it stands (SightChange). When one does, at the step k it appears the camera is
//    in it (it was moved there at k − 1, before the box existed); it then leaves at v_max
//    along a straight line — one of 64 directions — through the box only (every point
//    sampled along the line, 1/8 cell apart, is free in the layout the camera was last free
//    in: it never passes through the model's walls), to the soonest free position it can
//    reach that way (the sample after the first free one when that is free too, so that the
//    disk does not merely touch the box), one in sight of the guide when the soonest
//    include one. It is on its way out at steps k .. k + n − 1, n = ⌈d / (v_max · dt)⌉ for
//    the exit's distance d, and in an obstacle at no other step; those steps are flagged in
//    RecedingStats::escaping (step k, in the box, is occluded).
//  - when no free position can be reached that way (the box shuts the camera in against
//    walls or the map's edge), the camera stops: planReceding returns NoPath with
//    fail_step = k, and RecedingStats::caught_step = k (never a plan with the camera left
//    inside the box).
// With height levels (ObserverParams h_min_m < h_max_m; the sight index needs its height
// columns, SightIndex::setColumns) the window searches CT''(t, l, α, h) with the 27 moves,
// a level change at most one level a step, and its costs add w5 f5 and the level step to
// f4's distance; each step's h and h_m are its level. The guarantee then holds in 3D, in the
// height columns: no move is longer than stepLimit_m(v_max, dt) horizontally nor
// stepLimit_m(vz_max, dt) vertically; the camera's body (SightIndex::bodyFree3d) is free at
// every step and every move sweeps a free volume (the move radius of Legality::bodyAt, at
// both levels of a level change); a step is occluded when sight3d does not see the real
// guide. The world must not change then (one SightChange; more is a BadRequest).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tourgen/observer/observer.h"

namespace tourgen {

/// Predicts the guide's next states from the ones seen so far. One small interface, so a
/// better predictor can replace the constant-turn one.
class GuidePredictor {
 public:
  virtual ~GuidePredictor() = default;
  /// `seen`: the guide's states at steps 0..k (k = seen.size() − 1 >= 0), dt_s apart.
  /// Fills `out` with `steps` predicted states for steps k + 1 .. k + steps.
  virtual void predict(const std::vector<TargetState>& seen, int steps, double dt_s, std::vector<TargetState>& out) = 0;
};

/// Constant speed and turn rate, from the last two states seen (standing still when only
/// one is seen): the guide keeps walking the arc it is on.
class ConstantTurnPredictor : public GuidePredictor {
 public:
  void predict(const std::vector<TargetState>& seen, int steps, double dt_s, std::vector<TargetState>& out) override;
};

/// The real walk given as the prediction (tests, and the bench's upper bound): the states
/// of `walk` after the last one seen, the last state held past its end. `walk` must
/// outlive the predictor.
class KnownWalkPredictor : public GuidePredictor {
 public:
  explicit KnownWalkPredictor(const std::vector<TargetState>& walk) : walk_(walk) {}
  void predict(const std::vector<TargetState>& seen, int steps, double dt_s, std::vector<TargetState>& out) override;

 private:
  const std::vector<TargetState>& walk_;
};

struct RecedingParams {
  /// Time steps searched ahead [Limit: >= 0]; 0 = the whole rest of the tour, cut where the
  /// predicted guide would stand in an obstacle or off the map (it cannot walk there; a
  /// search past it could only spend max_expansions). The whole-tour window keeps the path
  /// it found while the prediction stays the same (RecedingStats::reused_steps).
  int window = 5;
  /// Per-step planning budget [µs], 0 = none. With a budget the window adapts (anytime):
  /// it grows by one after a step that took less than half the budget, shrinks by one after
  /// one that took more, within [1, max_window]; and each search stops expanding when the
  /// budget is spent (it then executes the best path found so far).
  double budget_us = 0;  ///< [Limit: >= 0, finite]
  int max_window = 50;  ///< the budget mode's largest window [Limit: >= 1]
  /// Expansions one step's search may make at most [Limit: >= 1]: bounds the work any
  /// step can cause (its best path so far is executed when it runs out).
  std::size_t max_expansions = 20000;
  /// End cost of a window's last slice: margin_weight × the share of its 8 neighbouring
  /// configurations that are illegal (a camera with legal configurations all round keeps
  /// its options when the guide does not go where predicted) [Limit: >= 0, finite].
  double margin_weight = 1.0;
};

struct RecedingStats {
  std::vector<double> step_us;      ///< planning time of each execution step [µs]
  std::vector<int> window_used;     ///< the window each step searched
  std::vector<uint8_t> occluded;    ///< per step of the plan: the real guide not in sight
  int occluded_steps = 0;
  int longest_occlusion_steps = 0;  ///< the longest run of occluded steps
  int fallback_steps = 0;           ///< steps where no legal window start existed (least bad taken)
  int reused_steps = 0;             ///< whole-tour window: the previous path still fitted the prediction
  std::size_t expansions = 0;
  /// Per step of the plan: 1 where the camera is inside a box that appeared over it and is
  /// leaving (see the guarantee above); escape_steps counts them.
  std::vector<uint8_t> escaping;
  int escape_steps = 0;
  /// The step a box appeared over the camera and no free position could be reached (the
  /// plan stops there: NoPath), -1 when none; the camera's position then [m].
  int caught_step = -1;
  double caught_u_m = 0, caught_v_m = 0;
};

/// Per-step planning times summed up: mean, 99th percentile (the value below which 99 % of
/// the steps lie, by rank) and largest [µs]; zeros for no steps.
struct StepTimes {
  double mean_us = 0, p99_us = 0, max_us = 0;
};
StepTimes summarizeStepTimes(std::vector<double> step_us);

/// Runs the receding-horizon camera along `actual` (the guide's real states, one per step,
/// p.dt_s apart), revealing them one step at a time to `predictor`. The plan's steps are the
/// executed camera: positions (u, v) as executed; l, α relative to the real guide; i, j the
/// nearest CT'' indices; h, h_m its level (h_min_m with one); legal false where the real
/// guide is not in sight (or the camera is escaping a box that appeared over it). status Found, or:
///  NoPath — no legal configuration at the start (fail_step 0), or a box appeared over the
///   camera at step fail_step and no free position can be reached (RecedingStats::caught_step);
///  BadRequest — no step, no layout from step 0, a parameter out of its limits (as
///   planCamera's, and the RecedingParams'), a non-finite guide state or preference, a
///   sight index built for another camera radius, or height levels without the sight
///   index's height columns, on a world that changes, or with a level step over vz_max · dt;
///  TooLarge — a window's CT'' (the largest window: the rest of the tour for `whole`,
///   max_window with a budget) over the planners' limits or the memory budget (--max-memory).
/// For the last two, plan.message says what; nothing was planned.
CameraPlan planReceding(const SightIndex& sight, const std::vector<TargetState>& actual, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs, const RecedingParams& rp, GuidePredictor& predictor,
                        RecedingStats* stats = nullptr);

/// A world that changes (online.edits): from step `from_step` on, `sight` is the layout.
struct SightChange {
  int from_step = 0;
  const SightIndex* sight = nullptr;
};
/// The receding-horizon camera one step at a time, for a guide whose walk is revealed as it
/// happens (tourgen serve's steering); planReceding is this loop over a walk given whole.
/// `predictor` must outlive the camera.
class RecedingCamera {
 public:
  RecedingCamera(std::vector<SightChange> sights, const ObserverParams& p, std::vector<ViewPreference> prefs,
                 const RecedingParams& rp, GuidePredictor& predictor);
  ~RecedingCamera();
  RecedingCamera(const RecedingCamera&) = delete;
  RecedingCamera& operator=(const RecedingCamera&) = delete;
  /// Step k = 0, 1, …: the guide's real state at k, and the steps that follow it (the window
  /// is cut to them; -1 when unknown: the window as asked, or max_window for `whole`).
  /// Returns the camera executed at k (decided at k − 1; at k = 0 the legal configuration
  /// nearest the start), legal false when the real guide is not in sight; and decides
  /// k + 1. nullopt when no legal start exists, or when a box appeared over the camera and
  /// no free position can be reached (stats().caught_step; message() says which).
  std::optional<CameraStep> step(const TargetState& guide, int steps_left);
  const RecedingStats& stats() const;
  std::size_t cellsVisited() const;
  std::size_t legalityChecks() const;
  std::size_t exactLosTests() const;
  const std::string& message() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The same on a changing world: `sights` in order of from_step, the first from step 0. The
/// camera sees a change when it happens: step k's search and checks use the layout in force
/// at k (it does not know what will appear).
CameraPlan planReceding(const std::vector<SightChange>& sights, const std::vector<TargetState>& actual, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs, const RecedingParams& rp, GuidePredictor& predictor,
                        RecedingStats* stats = nullptr);

}  // namespace tourgen
