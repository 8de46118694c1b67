#pragma once
// The guide waits for world.movers (movers.h): path–velocity decomposition. The guide's path is
// planned against the static walk layout as always; its timing then gains waits (guide.h
// GuideWait) so that no mover comes within the guide's radius plus a margin at any time. The
// guide cannot leave its path: a mover parked on it, or one coming head-on along the same aisle
// with nowhere to stand aside on the path, is infeasible (said where and when), not avoided.
#include <string>
#include <vector>

#include "tourgen/guide/guide.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

struct WaitParams {
  /// The room the guide keeps from a mover's footprint beyond its own radius [m].
  double margin_m = 0.1;
  /// Checks between samples: neither the guide (on the chord between two samples) nor a mover's
  /// centre moves more than this from one check to the next [m].
  double check_step_m = 0.01;
  /// How far back along the path from a conflict a wait may be placed [m].
  double max_back_m = 30;
  /// The longest single wait [s].
  double max_wait_s = 600;
  /// Waits at most, over the whole tour.
  int max_waits = 200;
  /// The work the search may do, in mover path points evaluated (a mover's pose costs its
  /// path's points): bounds what a hostile tour (many movers of long paths near a long walk)
  /// can cause.
  double max_work = 2e9;
};

/// The first time the guide of radius r comes within r + margin of a mover's footprint.
struct MoverConflict {
  bool any = false;
  int mover = -1;
  double t_s = 0;          ///< tour time
  double x_m = 0, z_m = 0; ///< the guide's world position then
  double path_s_m = 0;     ///< the guide's arc length along its path then
  bool over_budget = false;  ///< the scan stopped at WaitParams::max_work (no answer)
};

/// Scans walk's samples (tour time; world time = tour time + time_offset_s) from sample
/// `from_k` to `to_k` (inclusive, clamped to the samples), between samples on the chord with
/// checks every check_step_m of either motion. Needs walk.sample_path_s_m for path_s_m (0 when
/// it is empty).
MoverConflict firstMoverConflict(const GuidePlan& walk, const std::vector<MoverSpec>& movers, double time_offset_s,
                                 double radius_m, const WaitParams& wp, std::size_t from_k = 0,
                                 std::size_t to_k = static_cast<std::size_t>(-1));

struct WaitOutcome {
  bool ok = true;
  bool too_much_work = false;  ///< not ok because of WaitParams::max_work (bad input, not a plan)
  std::string message;   ///< when not ok: where, when, which mover, and what to change
  MoverConflict conflict;
};

/// Adds waits to `walk` (a planned walk: samples with sample_path_s_m, planGuide's Ok result)
/// and re-times it (retimeGuide) until no mover comes within radius + margin of the guide at
/// any checked time: each round finds the first conflict, then the latest point up to
/// max_back_m before it on the path where the guide, coming to rest there, is clear while it
/// waits, and the shortest wait (whole time steps, up to max_wait_s) after which the guide
/// passes the conflict's place clear of every mover. Each wait names the mover it is for. Not
/// ok (the walk as it was left, message set) when no wait works, there would be more than
/// max_waits, or a wait makes the walk too long (TooLong). Movers must be as readTourFile leaves
/// them. Deterministic.
WaitOutcome planMoverWaits(GuidePlan& walk, const GuideParams& gp, const std::vector<MoverSpec>& movers,
                           double time_offset_s, const WaitParams& wp = {});

}  // namespace tourgen
