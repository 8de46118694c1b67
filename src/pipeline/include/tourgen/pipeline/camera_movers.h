#pragma once
// world.movers for the camera: what its planners see (observer.h MovingObstacles, conservative
// disks) and the exact audit of a planned path against the movers' true shapes.
#include <string>
#include <vector>

#include "tourgen/observer/observer.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

/// The movers at each of target's steps (tour time k · dt, world time + time_offset_s) as
/// MovingDisks (observer.h: the footprint's circumscribed disk grown by speed · dt / 2, top its
/// height), keeping only those whose disk comes within reach_m of the guide at that step (a
/// camera and its lines of sight lie within the largest view distance and the camera's grown
/// radius of the guide). Counted first, then allocated once; false (out untouched, why says the
/// size) when that would not fit the memory budget, or the work (steps × path points ×
/// the poses a step asks) is over kMaxMovingObstacleWork.
constexpr double kMaxMovingObstacleWork = 2e9;  ///< path points evaluated, at most (movingObstaclesOf)
bool movingObstaclesOf(const std::vector<MoverSpec>& movers, const std::vector<TargetState>& target, double dt_s,
                       double time_offset_s, double reach_m, MovingObstacles& out, std::string& why);

/// Exact: whether the segment from (u0, v0) at height y0 to (u1, v1) at y1 above the floor
/// (map frame) passes through mover m's body at world time t: its box (length along its
/// heading, width across, from the floor to its height) or its upright cylinder.
bool segmentHitsMover(const MoverSpec& m, double world_t_s, double u0, double v0, double y0, double u1, double v1,
                      double y1);

/// A camera path's record against the movers at its steps' times.
struct MoverCameraAudit {
  int body_steps = 0;   ///< steps whose camera disk (radius r) overlaps a mover's footprint
  int sight_steps = 0;  ///< steps where a mover's body cuts a line of sight (camera to chest or head)
  int first_step = -1;  ///< the first such step, -1 none
  std::string first_mover;
};

/// Every step k of `steps` (camera at (u_m, v_m) and h_m above the floor; NaN height: one_h_m)
/// against every mover at world time k · dt + time_offset_s: the camera's disk of camera_r_m
/// against the footprint (moverFootprintDistance), its lines of sight to the guide's chest and
/// head (segmentHitsMover). Exact at the steps; between steps the report's closestApproach says
/// how near the camera came.
MoverCameraAudit auditCameraAgainstMovers(const std::vector<MoverSpec>& movers, const std::vector<TargetState>& target,
                                          const std::vector<CameraStep>& steps, double dt_s, double time_offset_s,
                                          double camera_r_m, double one_h_m, double chest_m, double head_m);

}  // namespace tourgen
