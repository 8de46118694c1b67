// Waits for world.movers: find the first conflict, stand aside on the path before it, wait the
// fewest whole time steps that let the guide pass, re-time, repeat.
#include "tourgen/pipeline/guide_waits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/pipeline/movers.h"

namespace tourgen {
namespace {

struct Scan {
  const std::vector<MoverSpec>* movers;
  double world_offset_s;  // world time = tour time + this
  double need_m;          // footprint distance the guide's centre keeps
  double step_m;
  double* work;           // path points evaluated so far (shared by copies of the scan)
  double max_work;
};

constexpr int kOverBudget = -2;

/// The first check on the chord from (x0, z0) at t0 to (x1, z1) at t1 (tour times) at which a
/// mover is nearer than need: its index and the fraction along the chord, or -1.
int chordConflict(const Scan& sc, double t0, double x0, double z0, double t1, double x1, double z1, double& f_out) {
  const double move_g = std::hypot(x1 - x0, z1 - z0);
  for (std::size_t i = 0; i < sc.movers->size(); ++i) {
    const MoverSpec& m = (*sc.movers)[i];
    const double move_m = m.speed_mps * (t1 - t0);
    const double points = static_cast<double>(m.path_xz_m.size());
    if ((*sc.work += points) > sc.max_work) return kOverBudget;
    // Centre distances change no faster than the two motions: skip a pair that cannot meet.
    const MoverPose c = moverPose(m, t0 + sc.world_offset_s);
    if (std::hypot(c.x_m - x0, c.z_m - z0) - move_g - move_m > sc.need_m + moverReach_m(m)) continue;
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(move_g, move_m) / sc.step_m)));
    if ((*sc.work += points * (n + 1)) > sc.max_work) return kOverBudget;
    for (int j = 0; j <= n; ++j) {
      const double f = static_cast<double>(j) / n;
      const double t = t0 + f * (t1 - t0);
      if (moverFootprintDistance(m, t + sc.world_offset_s, x0 + f * (x1 - x0), z0 + f * (z1 - z0)) < sc.need_m) {
        f_out = f;
        return static_cast<int>(i);
      }
    }
  }
  return -1;
}

MoverConflict scanSamples(const GuidePlan& walk, const Scan& sc, std::size_t from_k, std::size_t to_k) {
  MoverConflict out;
  const std::vector<GuideSample>& g = walk.samples;
  if (g.empty()) return out;
  to_k = std::min(to_k, g.size() - 1);
  const bool have_s = walk.sample_path_s_m.size() == g.size();
  for (std::size_t k = from_k; k <= to_k; ++k) {
    const std::size_t k1 = k < to_k ? k + 1 : k;
    double f = 0;
    const int hit = chordConflict(sc, g[k].t_s, g[k].u_m, -g[k].v_m, g[k1].t_s, g[k1].u_m, -g[k1].v_m, f);
    if (hit == kOverBudget) {
      out.over_budget = true;
      return out;
    }
    if (hit < 0) continue;
    out.any = true, out.mover = hit;
    out.t_s = g[k].t_s + f * (g[k1].t_s - g[k].t_s);
    out.x_m = g[k].u_m + f * (g[k1].u_m - g[k].u_m);
    out.z_m = -(g[k].v_m + f * (g[k1].v_m - g[k].v_m));
    if (have_s) out.path_s_m = walk.sample_path_s_m[k] + f * (walk.sample_path_s_m[k1] - walk.sample_path_s_m[k]);
    return out;
  }
  return out;
}

/// Whether the guide standing at (x, z) from tour time t0 to t1 keeps clear of every mover.
bool standingClear(const Scan& sc, double x, double z, double t0, double t1) {
  double f = 0;
  return chordConflict(sc, t0, x, z, t1, x, z, f) == -1;  // over budget counts as not clear
}

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

/// One wait that clears `c`, added to walk (re-timed); false when none within the bounds.
bool addWaitFor(GuidePlan& walk, const GuideParams& gp, const std::vector<MoverSpec>& movers, const Scan& sc,
                const MoverConflict& c, const WaitParams& wp, std::string& failure) {
  const double dt = gp.time_step_s;
  const double s_min = walk.waits.empty() ? 0.0 : walk.waits.back().path_s_m;
  const double pass_s = c.path_s_m + 2 * (sc.need_m + moverReach_m(movers[static_cast<std::size_t>(c.mover)]));
  const long max_steps = std::lround(std::floor(wp.max_wait_s / dt + 1e-9));
  // After every once-mover has stopped (and with no looped one), waiting longer changes nothing.
  double still_from = -1e300;  // world time
  for (const MoverSpec& m : movers) still_from = std::max(still_from, m.loop ? 1e300 : m.start_s + moverCycle_s(m));
  for (double back = sc.need_m;; back += 0.25) {
    const double s_w = std::max(s_min, c.path_s_m - back);
    GuidePlan tentative = walk;
    tentative.waits.push_back({s_w, 0.0, movers[static_cast<std::size_t>(c.mover)].label});
    retimeGuide(tentative, gp);
    if (tentative.status == GuideStatus::TooLong) {
      failure = "waiting for world.movers makes the walk too long: " + tentative.too_long;
      return false;
    }
    const GuideWait w = tentative.waits.back();
    const std::size_t k_arr = static_cast<std::size_t>(std::ceil(w.t_s / dt - 1e-9));
    // The approach to the waiting place, slowing down for it, must itself be clear.
    const MoverConflict approach = scanSamples(tentative, sc, 0, k_arr);
    if (approach.over_budget) break;
    if (!approach.any) {
      std::size_t k_pass = k_arr;
      while (k_pass + 1 < tentative.samples.size() && tentative.sample_path_s_m[k_pass] < pass_s) ++k_pass;
      const double x = w.u_m, z = -w.v_m;
      for (long n = 0; n <= max_steps; ++n) {
        if (n > 0 && !standingClear(sc, x, z, w.t_s + (n - 1) * dt, w.t_s + n * dt)) break;  // in its way while waiting
        Scan shifted = sc;
        shifted.world_offset_s += n * dt;
        const std::size_t k_from = k_arr == 0 ? 0 : k_arr - 1;
        const MoverConflict passing = scanSamples(tentative, shifted, k_from, k_pass);
        if (passing.over_budget) break;
        if (passing.any) {
          if (tentative.samples[k_from].t_s + shifted.world_offset_s > still_from) break;  // nothing moves any more
        } else {
          walk.waits.push_back({s_w, n * dt, w.reason});
          retimeGuide(walk, gp);
          if (walk.status == GuideStatus::TooLong) {
            failure = "waiting for world.movers makes the walk too long: " + walk.too_long;
            return false;
          }
          return true;
        }
      }
    }
    if (s_w <= s_min || back >= wp.max_back_m) break;
  }
  if (*sc.work > sc.max_work) return false;  // planMoverWaits says why
  const MoverSpec& m = movers[static_cast<std::size_t>(c.mover)];
  failure = "the guide cannot keep clear of mover " + m.label +
            fmt(": at t = %.1f s it would come within %.2f m of it at (%.2f, %.2f)", c.t_s, sc.need_m, c.x_m, c.z_m) +
            fmt(" (its radius %.2f m and %.2f m of room)", sc.need_m - wp.margin_m, wp.margin_m) +
            fmt(", and no wait of up to %.0f s anywhere on the %.0f m of its path before there lets it pass", wp.max_wait_s,
                std::min(wp.max_back_m, c.path_s_m - s_min)) +
            "; move the mover's path or start, or the stops";
  return false;
}

}  // namespace

MoverConflict firstMoverConflict(const GuidePlan& walk, const std::vector<MoverSpec>& movers, double time_offset_s,
                                 double radius_m, const WaitParams& wp, std::size_t from_k, std::size_t to_k) {
  double work = 0;
  const Scan sc{&movers, time_offset_s, radius_m + wp.margin_m, wp.check_step_m, &work, wp.max_work};
  return scanSamples(walk, sc, from_k, to_k);
}

WaitOutcome planMoverWaits(GuidePlan& walk, const GuideParams& gp, const std::vector<MoverSpec>& movers,
                           double time_offset_s, const WaitParams& wp) {
  WaitOutcome out;
  if (movers.empty() || walk.samples.empty()) return out;
  double work = 0;
  const Scan sc{&movers, time_offset_s, gp.radius_m + wp.margin_m, wp.check_step_m, &work, wp.max_work};
  const GuidePlan before = walk;
  std::size_t points = 0;
  for (const MoverSpec& m : movers) points += m.path_xz_m.size();
  for (int round = 0;; ++round) {
    const MoverConflict c = scanSamples(walk, sc, 0, walk.samples.size() - 1);
    if (!c.any && !c.over_budget) return out;
    out.conflict = c;
    std::string failure;
    if (c.over_budget || work > wp.max_work) {
      walk = before;
      out.ok = false, out.too_much_work = true, out.conflict = MoverConflict{};
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "checking the guide's walk (%zu steps) against world.movers (%zu movers, %zu path points) takes "
                    "more than %.3g path-point evaluations; use fewer path points or movers, or a shorter tour",
                    walk.samples.size(), movers.size(), points, wp.max_work);
      out.message = buf;
      return out;
    }
    if (round >= wp.max_waits)
      failure = "the guide would wait more than " + std::to_string(wp.max_waits) + " times for world.movers (the next for " +
                movers[static_cast<std::size_t>(c.mover)].label + fmt(" at t = %.1f s); move the movers or the stops", c.t_s);
    else if (addWaitFor(walk, gp, movers, sc, c, wp, failure))
      continue;
    if (work > wp.max_work) continue;  // the next round says so
    walk = before;
    out.ok = false, out.message = failure;
    return out;
  }
}

}  // namespace tourgen
