// The guide's walk re-timed with seeded speed changes and pauses (see perturb.h).
#include "tourgen/guide/perturb.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "tourgen/base/units.h"
#include "tourgen/base/limits.h"

namespace tourgen {
namespace {

/// The planned walk at its own time t (linear between samples; heading the short way).
GuideSample sampleAt(const std::vector<GuideSample>& s, double t) {
  if (t <= s.front().t_s) return s.front();
  if (t >= s.back().t_s) return s.back();
  const auto it = std::upper_bound(s.begin(), s.end(), t, [](double x, const GuideSample& g) { return x < g.t_s; });
  const GuideSample &b = *it, &a = *(it - 1);
  const double f = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0;
  return {t, a.u_m + f * (b.u_m - a.u_m), a.v_m + f * (b.v_m - a.v_m),
          a.heading_rad + f * wrapAngle(b.heading_rad - a.heading_rad), a.speed_mps + f * (b.speed_mps - a.speed_mps)};
}

}  // namespace

GuidePlan perturbWalk(const GuidePlan& walk, const GuidePerturbation& q, double dt) {
  GuidePlan out = walk;
  if (walk.samples.empty() || !q.any()) return out;
  const double T = walk.samples.back().t_s;
  std::mt19937 rng(q.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The warp, as knots (planned time t, walked time tau) joined by straight pieces: a
  // stretch at factor f walks planned time dt in dt / f; a pause stands still for pause_s.
  std::vector<double> pause_at;
  for (int k = 0; k < q.pauses; ++k) pause_at.push_back(unit(rng) * T);
  std::sort(pause_at.begin(), pause_at.end());
  std::vector<std::pair<double, double>> knots{{0.0, 0.0}};
  double t = 0, tau = 0;
  std::size_t next_pause = 0;
  while (t < T) {
    const double len = q.change_every_s * (0.5 + unit(rng));
    const double factor = q.speed_scale * (1.0 + q.speed_change * (2 * unit(rng) - 1));
    double end = std::min(T, t + len);
    while (next_pause < pause_at.size() && pause_at[next_pause] <= end) {  // pauses inside the stretch
      const double at = std::max(t, pause_at[next_pause++]);
      tau += (at - t) / factor, t = at;
      knots.push_back({t, tau});
      tau += q.pause_s;
      knots.push_back({t, tau});
    }
    tau += (end - t) / factor, t = end;
    knots.push_back({t, tau});
  }
  // Planned time at walked time tau (the warp is monotone; pauses are flat in t).
  auto plannedAt = [&](double w, double& factor) {
    const auto it = std::upper_bound(knots.begin(), knots.end(), w, [](double x, const auto& k) { return x < k.second; });
    if (it == knots.end()) {
      factor = 1;
      return T;
    }
    const auto& b = *it;
    const auto& a = *(it - 1);
    factor = b.second > a.second ? (b.first - a.first) / (b.second - a.second) : 0;
    return a.first + factor * (w - a.second);
  };
  const double total = knots.back().second;
  // Bounded work, as planGuide's: the steps every later stage keeps, estimated first.
  const double steps_estimate = total / dt + 2;
  std::string why;
  if (!(steps_estimate <= kMaxGuideSteps) || !fitsMemoryBudget(steps_estimate * kBytesPerStep, why)) {
    out.status = GuideStatus::TooLong;
    out.samples.clear();
    char buf[160];
    std::snprintf(buf, sizeof buf, "the perturbed walk lasts %.4g s, %.4g steps of %g s", total, steps_estimate, dt);
    out.too_long = std::string(buf) + (why.empty() ? ", more than a plan takes" : "; that " + why);
    return out;
  }
  const long n = static_cast<long>(std::floor(total / dt + 1e-9));
  out.samples.clear();
  out.sample_path_s_m.clear();  // a warped clock: the planned walk's arc lengths do not apply per sample
  out.samples.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) {
    double factor = 1;
    const double w = k * dt, at = plannedAt(w, factor);
    GuideSample g = sampleAt(walk.samples, at);
    g.t_s = w, g.speed_mps *= factor;
    out.samples.push_back(g);
  }
  if (out.samples.back().t_s < total - 1e-9) {  // the walk's last pose, on the next step
    GuideSample g = walk.samples.back();
    g.t_s = (n + 1) * dt, g.speed_mps = 0;
    out.samples.push_back(g);
  }
  // Stops' times through the warp (the first walked time at which the planned one is reached).
  auto walkedAt = [&](double planned) {
    for (std::size_t k = 1; k < knots.size(); ++k)
      if (knots[k].first >= planned && knots[k].first > knots[k - 1].first) {
        const double f = (planned - knots[k - 1].first) / (knots[k].first - knots[k - 1].first);
        return knots[k - 1].second + std::clamp(f, 0.0, 1.0) * (knots[k].second - knots[k - 1].second);
      }
    return total;
  };
  for (double& a : out.arrival_s) a = walkedAt(a);
  for (double& d : out.departure_s) d = walkedAt(d);
  out.duration_s = out.samples.back().t_s;
  return out;
}

}  // namespace tourgen
