#pragma once
// Random instances shared by the observer's tests: a room with boxes and a guide walk
// through random stops (the guide planner's, so the walk is one a tour would have).
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "tourgen/guide/guide.h"
#include "tourgen/layout/clearance.h"
#include "tourgen/observer/observer.h"
#include "observer/small_instances.h"

namespace tourgen::test {

/// The camera at (l, α) from the guide state t, by the formula of observer.h.
inline void cameraAt(const TargetState& t, double l, double alpha, double& u, double& v) {
  u = t.u_m + l * std::cos(t.heading_rad + M_PI + alpha);
  v = t.v_m + l * std::sin(t.heading_rad + M_PI + alpha);
}

/// A guide walk from `start` through `stops` in g (at most max_steps samples); empty when
/// the guide planner finds none.
inline std::vector<TargetState> walk(const OccupancyGrid& g, std::pair<double, double> start,
                                     const std::vector<std::pair<double, double>>& stops, std::size_t max_steps,
                                     double speed_mps = 1.2) {
  GuideParams gp;
  gp.turn_rate_radps = 0.5, gp.speed_mps = speed_mps;
  std::vector<GuideStop> s;
  for (const auto& p : stops) s.push_back({p.first, p.second, 0.5, std::nullopt, "stop"});
  const GuidePlan plan = planGuide(g, gp, start.first, start.second, 0.0, s);
  std::vector<TargetState> target;
  if (plan.status != GuideStatus::Ok) return target;
  for (std::size_t k = 0; k < plan.samples.size() && k < max_steps; ++k)
    target.push_back({plan.samples[k].u_m, plan.samples[k].v_m, plan.samples[k].heading_rad});
  return target;
}

/// A random instance: a w x w cell room (0.1 m cells) with boxes and a guide walk.
inline bool randomInstance(std::mt19937& rng, int w, std::size_t steps, OccupancyGrid& g,
                           std::vector<TargetState>& target) {
  g = room(w, w);
  std::uniform_int_distribution<int> pos(5, w - 15), size(2, std::max(3, w / 6));
  const int boxes = std::uniform_int_distribution<int>(2, 9)(rng);
  for (int b = 0; b < boxes; ++b) {
    const int i = pos(rng), j = pos(rng);
    block(g, i, j, std::min(w - 2, i + size(rng)), std::min(w - 2, j + size(rng)));
  }
  const ClearanceMap cm(g);
  std::uniform_real_distribution<double> P(1.0, 0.1 * w - 1.0);
  std::vector<std::pair<double, double>> pts;
  for (int tries = 0; tries < 200 && pts.size() < 3; ++tries) {
    const double u = P(rng), v = P(rng);
    if (cm.exactClearance(u, v, 2) > 0.6) pts.push_back({u, v});
  }
  if (pts.size() < 3) return false;
  target = walk(g, pts[0], {pts[1], pts[2]}, steps);
  return target.size() >= 10;
}

}  // namespace tourgen::test
