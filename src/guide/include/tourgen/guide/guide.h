#pragma once
// The guide's motion (paper §3.1, §5.1: the target's path is known before the camera is
// planned). The guide is a disk in the walk layout; it walks forward only, along lines
// and arcs of at least its turning radius (continuous heading, curvature <= 1/R), stops
// at each stop for its dwell and may turn in place there.
// All positions here are map coordinates (u, v) [m]; headings in radians,
// counter-clockwise from +u.
#include <optional>
#include <string>
#include <vector>

#include "tourgen/layout/clearance.h"
#include "tourgen/layout/grid.h"

namespace tourgen {

/// The guide's body and motion. The limits are the tour file's (tours/README.md), which
/// the tour reader checks; planGuide takes them as given.
struct GuideParams {
  double radius_m = 0.3;            ///< a disk of this radius in the walk layout [m] [Limit: 0.05..5]
  double speed_mps = 1.2;           ///< top walking speed [m/s] [Limit: 0.05..20]
  double acceleration_mps2 = 0.8;   ///< speeding up, slowing down and sideways in turns [m/s²] [Limit: 0.05..100]
  double turning_radius_m = 0.5;    ///< smallest radius of a turn while walking [m] [Limit: 0..100]
  double turn_rate_radps = 1.5708;  ///< turning in place [rad/s] [Limit: 1..3600 °/s]
  double time_step_s = 0.1;         ///< the walk's sampling [s] [Limit: 0.001..10]
};

struct GuideStop {
  double u_m = 0, v_m = 0;
  double dwell_s = 0;
  std::optional<std::pair<double, double>> face_uv_m;
  std::string label;
};

/// One piece of the path: a line (curvature 0) or an arc, from (u0, v0) heading h0.
struct PathPiece {
  double u0_m, v0_m, heading0_rad;
  double length_m;
  double curvature_per_m;  ///< 0 for a line; +-1/R for a left/right arc
  int leg;                 ///< the stop it leads to (0-based)
};

struct GuideSample {
  double t_s, u_m, v_m, heading_rad, speed_mps;
};

/// A wait on the way (for a mover crossing the path): the guide comes to rest at arc length
/// path_s_m along its whole path (from the start, over every leg), holds there duration_s,
/// then goes on; slowing down and speeding up keep the acceleration limit, as at a stop. A wait
/// at a stop's arc length holds after that stop's dwell, before the next leg.
struct GuideWait {
  double path_s_m = 0;
  double duration_s = 0;
  std::string reason;  ///< what it waits for (a mover's label), for the report and map
  // Filled by the timing (timeParameterise / retimeGuide):
  double t_s = 0;             ///< when the guide comes to rest there
  double u_m = 0, v_m = 0;    ///< where
};

/// Why a walk could not be planned. StartTooNarrow: the start is free, but no point the
/// guide's disk fits in lies within reach of it in a straight line (a pocket narrower
/// than the guide); NoRoom: no point of the walk layout fits the guide's disk at all;
/// TooLong: the walk was planned, but its time steps (samples, and what every later stage
/// keeps per step, kBytesPerStep) would be more than kMaxGuideSteps or the memory budget
/// (GuidePlan::too_long says how many); nothing was sampled.
enum class GuideStatus { Ok, StopInObstacle, StopUnreachable, NoPath, StartTooNarrow, NoRoom, TooLong };

/// Memory a time step costs through the pipeline [bytes]: its guide sample, target state,
/// camera step, CSV rows and frame poses (a generous sum).
constexpr double kBytesPerStep = 1024;
/// Time steps a plan takes at most (an int indexes them): 200 days at 0.1 s.
constexpr double kMaxGuideSteps = 2e8;

struct GuidePlan {
  GuideStatus status = GuideStatus::Ok;
  int failed_stop = -1;                       ///< which stop (0-based), -1 the start; for the messages
  double nearest_free_u_m = 0, nearest_free_v_m = 0;  ///< suggested instead
  std::vector<std::string> warnings;          ///< e.g. stops moved away from a wall
  std::string too_long;                       ///< TooLong: the duration, steps and limit
  std::vector<GuideStop> stops;               ///< as planned (moved stops moved)
  double start_u_m = 0, start_v_m = 0;        ///< the start as planned (moved if need be)
  std::vector<PathPiece> pieces;
  std::vector<GuideSample> samples;           ///< every time_step from 0 to the end
  std::vector<double> sample_path_s_m;        ///< per sample: arc length walked so far [m]
  std::vector<GuideWait> waits;               ///< in path order; honoured by the timing
  double start_heading_rad = 0;               ///< as planned, for retimeGuide
  std::vector<double> arrival_s, departure_s; ///< per stop
  double length_m = 0, duration_s = 0;
  double min_clearance_m = 0;                 ///< audited on the path
  int pivots = 0;  ///< corners too sharp for an arc: the guide stops and turns in place
  double plan_s = 0;
};

/// Plans the walk from the start pose through the stops in order.
GuidePlan planGuide(const OccupancyGrid& walk, const GuideParams& params, double start_u_m, double start_v_m,
                    double start_heading_rad, const std::vector<GuideStop>& stops);

/// plan re-timed with plan.waits (sorted by path_s_m, each >= 0 and finite, durations >= 0;
/// their t_s, u_m, v_m filled): the same path, samples, arrival and departure times and
/// duration as planGuide's timing would give with those waits. A wait past the path's end
/// holds at the end. Status TooLong (too_long says why, nothing sampled) when the waits make
/// the walk longer than a plan takes.
void retimeGuide(GuidePlan& plan, const GuideParams& params);

/// The pose at arc length s along a piece.
void pieceAt(const PathPiece& p, double s, double& u, double& v, double& heading);

}  // namespace tourgen
