#pragma once
// A smooth camera that keeps the planners' guarantee (after planning, before the view angle).
//
// The planners move the camera one CT'' cell (0.1 m of l, 3° of α) per step, and the search
// takes any legal neighbour of equal cost, so the planned path zigzags: accelerations of
// several g at 10 Hz, shake in the video. smoothCameraPath replaces the planned positions by
// the trajectory of least squared acceleration and jerk near them (a banded least-squares
// problem per axis), then checks it with the planners' own tests: every step (distance and
// angle inside CT'', camera disk free, line of sight to the guide), every move (v_max), and
// the positions between steps where the frames interpolate the camera (cameraBetween).
// Where a check fails, the path is pulled back towards the plan there (a larger tracking
// weight in a window, the rest of the path held still), and where that does not suffice
// within the rounds, steps are pinned to the plan's own configuration, which is legal, so
// the result is never less legal than the plan: at worst the plan itself, locally.
// Where it is legal but still above the acceleration or jerk aimed at, it is smoothed
// harder there. With an ObstacleAudit, the steps are finally checked against the exact
// outlines too (what auditCameraPlan checks), and any that fail are pinned.
// Pulling towards the plan brings the plan's own cells back where the smoothed path cut an
// obstacle (a V of one CT'' cell a step round an obstacle's tip: 10 m/s² and more), so each
// stretch still above the acceleration aimed at is then solved again on its own (the rest
// of the path held): from the plan, with the steps and frames that fail pushed away from the
// obstacle (towards the nearest legal position around them, found with the same checks,
// harder each round) and solutions outside CT''s ranges pushed inside. The new stretch is
// kept only when every step, move (v_max) and frame position of it passes the same checks
// (and the exact audit), its largest acceleration is lower and it has no more reversals;
// else the stretch stays as it was. So every guarantee above holds either way.
//
// With height levels (CT''(t, l, α, h), the sight index with height columns) the camera's
// height is a third axis, smoothed the same way (its own banded problem with the same
// weights per step: tracking the plan's height, as stiff as equation (1)'s w5 term against
// w2 and w3; acceleration; jerk; and the change of height, which f4 counts as motion), and
// continuous: a step's h_m need not be a level (h is the nearest level). Every check is
// then the 3D one the planners and auditCameraPlanInColumns use: a step's body
// (SightIndex::bodyFree3d at its height) and its lines of sight to the guide's chest and head
// (sight3d); a move within v_max horizontally and vz_max vertically, and its straight 3D
// sweep free (both ends' bodies free with the move radius sqrt(r² + (d/2)²), d the move's
// horizontal length, over [min h − r, max h + r]: the volume the body sweeps lies inside);
// the positions between steps at the height interpolated linearly, as the frames are. A
// failure that another height clears is first met by moving the height alone (a step that is
// not legal at its height tracks the nearest legal height at its position; a frame, the
// heights of its move's ends shifted that way; a climb over vz_max, its ends' heights brought
// within reach of each other), a bounded number of times per step, before the position is
// pulled back towards the plan as above. The vertical axis is held to the same
// max_accel_mps2 and max_jerk_mps3 as the horizontal (on its own second and third
// differences), by the same means: smoothed harder where it is over, and stretches over it
// solved again. Like the horizontal aim this is not a hard bound where steps are pinned to
// the plan (whose level changes are jumps of one level in one step); SmoothingReport counts
// the steps still over it. The ObstacleAudit (2D outlines
// of one height) is not used with levels: audit3d checks the model's triangles afterwards.
#include <vector>

#include "tourgen/observer/observer.h"

namespace tourgen {

struct SmoothingParams {
  /// Acceleration aimed at [m/s²]: where the smoothed path exceeds it, it is smoothed harder,
  /// as far as the checks allow; with height levels the vertical acceleration is held to it
  /// too, on its own [Limit: > 0].
  double max_accel_mps2 = 3.0;
  /// Jerk aimed at [m/s³], the same way (with levels, the vertical jerk too) [Limit: > 0].
  double max_jerk_mps3 = 30.0;
  /// The time scale [s] of the motion that is damped: wiggles much faster than this go,
  /// the guide's own turns (slower) stay [Limit: 0.05..10].
  double time_scale_s = 0.4;
  /// Positions checked inside each move, the ends excluded: the frames between two steps
  /// [Limit: 0..64].
  int samples_per_step = 4;
  /// Rounds of checking and pulling back before steps are pinned [Limit: 1..1000].
  int max_rounds = 40;
  /// The frame rate the camera is rendered at [frames/s], 0: none. Every frame's own time
  /// is checked too (frame n at n / fps s, step k at k dt s, so the frame lies at fraction
  /// n / (fps dt) − k of the move from k, as the frames interpolate it), whether or not
  /// fps · dt is a whole number [Limit: 0..1000].
  double frame_rate_fps = 0;
};

/// The positions to check inside each move for frames at `fps`: n with n + 1 a multiple (at
/// least twice) of the frames per step ceil(fps dt), and n >= 4, so that when a step holds a
/// whole number of frames every frame's time is a sample, with samples between them
/// (at most 64).
int samplesBetweenSteps(double fps, double dt_s);

/// Motion figures of a camera path, from finite differences of its steps (dt apart).
/// Direction reversals: consecutive moves more than 90° apart, both faster than
/// kReversalSpeedMps (the smoother damps them like accelerations over its aim).
/// Yaw: where the camera looks (the direction to the guide turned by β).
struct CameraMotion {
  double accel_rms_mps2 = 0, accel_max_mps2 = 0;
  double jerk_max_mps3 = 0;
  double speed_max_mps = 0;
  /// Direction reversals while moving: consecutive moves more than 90° apart, both faster
  /// than kReversalSpeed.
  int reversals = 0;
  double yaw_rate_max_dps = 0, yaw_accel_max_dps2 = 0;
  /// The camera's height h_m: the largest vertical speed [m/s] and acceleration [m/s²]
  /// (0 at one height; steps whose h_m is not finite are skipped).
  double vertical_speed_max_mps = 0, vertical_accel_max_mps2 = 0;
};
constexpr double kReversalSpeedMps = 0.05;

/// Needs steps.size() == target.size() (else zeros).
CameraMotion cameraMotion(const std::vector<CameraStep>& steps, const std::vector<TargetState>& target, double dt_s);

struct SmoothingReport {
  bool smoothed = false;   ///< false: the plan was left as it was (see message)
  std::string message;     ///< why not, when not
  int rounds = 0;          ///< solve-and-check rounds
  int pulled_steps = 0;    ///< steps pulled back towards the plan (obstacles, limits)
  int pinned_steps = 0;    ///< steps left at the plan's configuration (the start included)
  int harder_steps = 0;    ///< steps smoothed harder for the acceleration or jerk aimed at
  int pushed_steps = 0;    ///< steps pushed away from an obstacle or a range limit in stretches solved again (kept)
  int exact_pinned = 0;    ///< of pinned_steps: pinned because the exact audit refused them
  /// With height levels: the steps whose vertical acceleration is still over max_accel_mps2
  /// (near pins to the plan's level changes), and the largest vertical speed [m/s] and
  /// acceleration [m/s²] of the result (0 with one height).
  int vertical_over_steps = 0;
  double vertical_speed_max_mps = 0, vertical_accel_max_mps2 = 0;
  std::vector<int> pinned; ///< the pinned steps, in order (the start is the first)
  double seconds = 0;
};

/// Smooths a found plan in place (best-first, optimal, or an executed path): the steps get
/// continuous l, α, u, v and, with height levels, h_m (i, j, h the nearest CT'' cell; the
/// start stays where it was) and the cost is summed again. sight: the index the plan was
/// made with (with levels it must have its height columns, else the plan is left as it is);
/// exact: optional, not used with levels. A plan that is not found, or the reactive
/// planner's (not legal to begin with), is left as it is.
SmoothingReport smoothCameraPath(CameraPlan& plan, const SightIndex& sight, const std::vector<TargetState>& target,
                                 const ObserverParams& p, const std::vector<ViewPreference>& prefs,
                                 const SmoothingParams& sp, const ObstacleAudit* exact = nullptr);

/// The camera between steps c0 (guide g0) and c1 (g1) at fraction f in [0, 1], as the frames
/// interpolate it: l and α linearly in the guide's frame, the guide's position and heading
/// linearly between its states. Gives the camera's and the guide's position.
void cameraBetween(const TargetState& g0, const TargetState& g1, const CameraStep& c0, const CameraStep& c1, double f,
                   double& cam_u, double& cam_v, double& guide_u, double& guide_v);

/// The view angle for a smoothed path: where the camera looks becomes the direction of least
/// squared angular acceleration and jerk near the direction to the guide (offline, so
/// without a causal filter's lag), never more than max_beta_rad from it (the guide stays in
/// the frame); time_scale_s as SmoothingParams; where it turns faster than max_yaw_accel
/// [rad/s²] it is smoothed harder while the band allows. framing_rad as smoothViewAngles.
void dampViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double dt_s, double max_beta_rad,
                    double time_scale_s, double framing_rad, double max_yaw_accel_radps2);

}  // namespace tourgen
