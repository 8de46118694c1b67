#pragma once
// The guide walked by hand (tourgen serve's steering mode): its motion is not known in
// advance but made one time step at a time from the keys held, within the guide's speed,
// acceleration and turn rate, and never into an obstacle of the walk layout.
#include "tourgen/guide/guide.h"
#include "tourgen/layout/audit.h"

namespace tourgen {

/// The keys held: forward -1 .. 1 (back .. ahead), turn -1 .. 1 (right .. left).
struct SteeringKeys {
  double forward = 0, turn = 0;
};

/// Where the steered guide stands and how fast it walks.
struct SteeredGuide {
  double u_m = 0, v_m = 0, heading_rad = 0;  ///< map frame
  double speed_mps = 0;                      ///< along the heading; negative when walking back
  double walked_m = 0;                       ///< distance walked so far, either way [m]
};

/// One time step of dt_s [s]: the speed moves toward forward * speed_mps (back: half of it)
/// by at most acceleration_mps2 * dt_s; the heading turns by turn * turn_rate_radps * dt_s
/// (wrapped into [-pi, pi]); then the guide moves speed * dt_s along the new heading unless
/// its disk (radius_m) there would touch an obstacle of `walk` or leave the map: it then
/// stands where it was, speed 0. False when it bumped so.
bool steerGuide(SteeredGuide& guide, const SteeringKeys& keys, const GuideParams& limits, double dt_s,
                const ObstacleAudit& walk);

}  // namespace tourgen
