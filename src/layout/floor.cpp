// Floor height (issue 3): histogram of upward-facing horizontal area over height (1 cm
// bins, geometric normals), then the lowest height whose area — summed over +-1 bin —
// covers kFloorMinShare of the model's footprint; its height is the mean height of the
// largest bin of that window (floor markings 1 cm up do not lift the floor).
#include <algorithm>
#include <cmath>
#include <map>

#include "tourgen/layout/layout.h"

namespace tourgen {

std::optional<FloorEstimate> findFloor(const Scene& scene) {
  const Bounds3f b = scene.bounds();
  const double footprint = static_cast<double>(b.size().x) * b.size().z;
  if (!(footprint > 0)) return std::nullopt;
  constexpr double kBin_m = 0.01;
  constexpr double kMinUpCos = 0.99;  // within about 8 degrees of horizontal
  std::map<long, double> area;  // height bin -> projected area [m^2]
  std::map<long, double> height_sum;  // area-weighted heights, for the mean
  const float* p = scene.positions.data();
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const float* q = p + 9 * t;
    const double e1[3] = {q[3] - q[0], q[4] - q[1], q[5] - q[2]};
    const double e2[3] = {q[6] - q[0], q[7] - q[1], q[8] - q[2]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0) || n[1] < kMinUpCos * len) continue;
    const double y = (q[1] + q[4] + q[7]) / 3.0;
    const long bin = std::lround(y / kBin_m);
    const double projected = 0.5 * n[1];  // area of the triangle seen from above
    area[bin] += projected;
    height_sum[bin] += projected * y;
  }
  for (const auto& [bin, a] : area) {
    double sum = 0;
    long peak = bin;
    for (long k = bin - 1; k <= bin + 1; ++k) {
      auto it = area.find(k);
      if (it == area.end()) continue;
      sum += it->second;
      if (it->second > area[peak]) peak = k;
    }
    if (sum >= kFloorMinShare * footprint) return FloorEstimate{height_sum[peak] / area[peak], sum};
  }
  return std::nullopt;
}

}  // namespace tourgen
