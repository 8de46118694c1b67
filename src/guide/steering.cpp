// The guide walked by hand, one time step at a time (steering.h).
#include "tourgen/guide/steering.h"

#include <algorithm>
#include <cmath>

#include "tourgen/base/units.h"

namespace tourgen {

bool steerGuide(SteeredGuide& g, const SteeringKeys& keys, const GuideParams& p, double dt_s, const ObstacleAudit& walk) {
  const double target_mps = keys.forward >= 0 ? keys.forward * p.speed_mps : keys.forward * 0.5 * p.speed_mps;
  const double dv_mps = std::clamp(target_mps - g.speed_mps, -p.acceleration_mps2 * dt_s, p.acceleration_mps2 * dt_s);
  g.speed_mps += dv_mps;
  g.heading_rad = wrapAngle(g.heading_rad + keys.turn * p.turn_rate_radps * dt_s);
  const double u_m = g.u_m + g.speed_mps * dt_s * std::cos(g.heading_rad);
  const double v_m = g.v_m + g.speed_mps * dt_s * std::sin(g.heading_rad);
  if (!walk.diskClear(u_m, v_m, p.radius_m)) {
    g.speed_mps = 0;
    return false;
  }
  g.walked_m += std::fabs(g.speed_mps) * dt_s;
  g.u_m = u_m, g.v_m = v_m;
  return true;
}

}  // namespace tourgen
