// Velocity profile on arc length (forward/backward passes of v^2 = v0^2 + 2 a s,
// capped by v <= sqrt(a R) in arcs), then phases: turn in place, hold, move.
#include "timing.h"

#include <cstdio>
#include <string>

#include "tourgen/base/units.h"
#include "tourgen/base/limits.h"

#include <algorithm>
#include <cmath>

namespace tourgen {
namespace {

struct Run {
  std::vector<const PathPiece*> pieces;
  std::vector<double> piece_start_s;
  std::vector<double> s, v, t;  // profile samples (t relative to the run's start)
  double length = 0;
  double path_s0 = 0;           // arc length of the whole path at the run's start
  std::vector<int> waits;       // plan.waits held before the run, in order
};

struct Phase {
  enum Kind { Turn, Hold, Move } kind;
  double t0, t1;
  double u, v, h0, h1;
  int run = -1;
  double path_s = 0;  // where on the path a Turn or Hold stands
};

/// The path's pieces split at the waits' arc lengths: wait_before[i] lists the waits held
/// before piece i; at_end those at or past the path's end.
struct SplitPath {
  std::vector<PathPiece> pieces;
  std::vector<std::vector<int>> wait_before;
  std::vector<int> at_end;
};

SplitPath splitAtWaits(const std::vector<PathPiece>& pieces, const std::vector<GuideWait>& waits) {
  constexpr double kEps = 1e-9;
  SplitPath out;
  out.pieces.reserve(pieces.size() + waits.size());
  std::size_t w = 0;
  double start = 0;
  for (const PathPiece& original : pieces) {
    PathPiece p = original;
    double p_start = start;
    std::vector<int> before;
    while (w < waits.size() && waits[w].path_s_m < p_start + p.length_m - kEps) {
      const double a = waits[w].path_s_m - p_start;
      if (a > kEps) {  // split p at a: its first part ends here
        PathPiece first = p;
        first.length_m = a;
        out.pieces.push_back(first);
        out.wait_before.push_back(std::move(before));
        before.clear();
        double u, v, h;
        pieceAt(p, a, u, v, h);
        p.u0_m = u, p.v0_m = v, p.heading0_rad = h, p.length_m -= a;
        p_start += a;
      }
      before.push_back(static_cast<int>(w++));
    }
    out.pieces.push_back(p);
    out.wait_before.push_back(std::move(before));
    start += original.length_m;
  }
  for (; w < waits.size(); ++w) out.at_end.push_back(static_cast<int>(w));
  return out;
}

void endHeading(const PathPiece& p, double& h) { h = p.heading0_rad + p.curvature_per_m * p.length_m; }

void profile(Run& run, const GuideParams& gp) {
  const double L = run.length;
  const int n = std::max(2, static_cast<int>(std::ceil(L / 0.01)));
  const double ds = L / n;
  run.s.resize(n + 1);
  std::vector<double> cap(n + 1, gp.speed_mps);
  std::size_t pi = 0;
  for (int k = 0; k <= n; ++k) {
    run.s[k] = k * ds;
    while (pi + 1 < run.pieces.size() && run.s[k] > run.piece_start_s[pi + 1] + 1e-12) ++pi;
    // the arc in force at s, and at the very start of any arc touching this sample
    for (std::size_t q = (pi > 0 ? pi - 1 : 0); q <= std::min(pi + 1, run.pieces.size() - 1); ++q) {
      const PathPiece& p = *run.pieces[q];
      const double a = run.piece_start_s[q], b = a + p.length_m;
      if (p.curvature_per_m != 0 && run.s[k] >= a - ds && run.s[k] <= b + ds)
        cap[k] = std::min(cap[k], std::sqrt(gp.acceleration_mps2 / std::fabs(p.curvature_per_m)));
    }
  }
  run.v.assign(n + 1, 0.0);
  for (int k = 0; k < n; ++k)
    run.v[k + 1] = std::min(cap[k + 1], std::sqrt(run.v[k] * run.v[k] + 2 * gp.acceleration_mps2 * ds));
  run.v[n] = 0;
  for (int k = n; k > 0; --k)
    run.v[k - 1] = std::min(run.v[k - 1], std::sqrt(run.v[k] * run.v[k] + 2 * gp.acceleration_mps2 * ds));
  run.v[0] = 0;
  run.t.assign(n + 1, 0.0);
  for (int k = 0; k < n; ++k) {
    const double vs = run.v[k] + run.v[k + 1];
    run.t[k + 1] = run.t[k] + (vs > 0 ? 2 * ds / vs : 0.0);
  }
}

void runPose(const Run& run, double s, double& u, double& v, double& h) {
  std::size_t q = 0;
  while (q + 1 < run.pieces.size() && s > run.piece_start_s[q + 1]) ++q;
  const PathPiece& p = *run.pieces[q];
  pieceAt(p, std::clamp(s - run.piece_start_s[q], 0.0, p.length_m), u, v, h);
}

}  // namespace

void timeParameterise(GuidePlan& plan, const GuideParams& gp, double start_heading) {
  plan.start_heading_rad = start_heading;
  // Runs: split at legs (the stops), at heading jumps (pivots) and at waits.
  const SplitPath path = splitAtWaits(plan.pieces, plan.waits);
  std::vector<Run> runs;
  std::vector<int> run_leg;
  double prev_h = 0, path_s = 0;
  int prev_leg = -1;
  for (std::size_t i = 0; i < path.pieces.size(); ++i) {
    const PathPiece& p = path.pieces[i];
    const bool jump = !runs.empty() && std::fabs(wrapAngle(p.heading0_rad - prev_h)) > 1e-6;
    if (runs.empty() || p.leg != prev_leg || jump || !path.wait_before[i].empty()) {
      runs.emplace_back();
      run_leg.push_back(p.leg);
      runs.back().path_s0 = path_s;
      runs.back().waits = path.wait_before[i];
    }
    path_s += p.length_m;
    Run& r = runs.back();
    r.piece_start_s.push_back(r.length);
    r.pieces.push_back(&p);
    r.length += p.length_m;
    endHeading(p, prev_h);
    prev_leg = p.leg;
  }
  for (Run& r : runs) profile(r, gp);

  std::vector<Phase> phases;
  double t = 0, h = start_heading, at_s = 0;
  double u = plan.pieces.empty() ? 0 : plan.pieces.front().u0_m, v = plan.pieces.empty() ? 0 : plan.pieces.front().v0_m;
  auto turnTo = [&](double target) {
    const double d = wrapAngle(target - h);
    if (std::fabs(d) < 1e-9) return;
    const double dur = std::fabs(d) / gp.turn_rate_radps;
    phases.push_back({Phase::Turn, t, t + dur, u, v, h, h + d, -1, at_s});
    t += dur;
    h = target;
  };
  auto holdFor = [&](const std::vector<int>& waits) {
    for (const int w : waits) {
      GuideWait& gw = plan.waits[static_cast<std::size_t>(w)];
      gw.t_s = t, gw.u_m = u, gw.v_m = v;
      if (gw.duration_s > 0) phases.push_back({Phase::Hold, t, t + gw.duration_s, u, v, h, h, -1, at_s});
      t += gw.duration_s;
    }
  };
  const std::size_t nstops = plan.stops.size();
  plan.arrival_s.assign(nstops, 0.0);
  plan.departure_s.assign(nstops, 0.0);
  std::size_t ri = 0;
  for (std::size_t leg = 0; leg < nstops; ++leg) {
    for (; ri < runs.size() && run_leg[ri] == static_cast<int>(leg); ++ri) {
      const Run& r = runs[ri];
      turnTo(r.pieces.front()->heading0_rad);
      holdFor(r.waits);
      phases.push_back({Phase::Move, t, t + r.t.back(), u, v, h, h, static_cast<int>(ri), r.path_s0});
      t += r.t.back();
      double eh;
      runPose(r, r.length, u, v, eh);
      h = eh;
      at_s = r.path_s0 + r.length;
    }
    // At the stop: face its point, hold, turn towards the next leg.
    const GuideStop& s = plan.stops[leg];
    u = s.u_m, v = s.v_m;  // the path ends on the stop
    plan.arrival_s[leg] = t;
    const double t_arrive = t;
    if (s.face_uv_m) {
      const double fu = s.face_uv_m->first - u, fv = s.face_uv_m->second - v;
      if (std::hypot(fu, fv) > 1e-6) turnTo(std::atan2(fv, fu));
    }
    double next_h = h;
    if (ri < runs.size()) next_h = runs[ri].pieces.front()->heading0_rad;
    const double depart_turn = std::fabs(wrapAngle(next_h - h)) / gp.turn_rate_radps;
    const double hold = std::max(0.0, s.dwell_s - (t - t_arrive) - depart_turn);
    if (hold > 0) {
      phases.push_back({Phase::Hold, t, t + hold, u, v, h, h, -1, at_s});
      t += hold;
    }
    if (ri < runs.size()) turnTo(next_h);
    plan.departure_s[leg] = t;
  }
  holdFor(path.at_end);
  // Hold to a whole number of steps.
  const double dt = gp.time_step_s;
  const double end = std::ceil(t / dt - 1e-9) * dt;
  if (end > t) phases.push_back({Phase::Hold, t, end, u, v, h, h, -1, at_s});
  plan.duration_s = end;

  plan.samples.clear();
  plan.sample_path_s_m.clear();
  // Bounded work: the steps every later stage keeps per time step, estimated first.
  const double steps_estimate = end / dt + 1;
  std::string why;
  if (!(steps_estimate <= kMaxGuideSteps) || !fitsMemoryBudget(steps_estimate * kBytesPerStep, why)) {
    plan.status = GuideStatus::TooLong;
    char buf[160];
    std::snprintf(buf, sizeof buf, "the tour lasts %.4g s, %.4g steps of %g s", end, steps_estimate, dt);
    plan.too_long = std::string(buf) + (why.empty() ? ", more than the " + std::to_string(kMaxGuideSteps) + " a plan takes" : "; that " + why);
    return;
  }
  std::size_t ph = 0;
  const long steps = std::lround(end / dt);
  plan.samples.reserve(static_cast<std::size_t>(steps) + 1);
  plan.sample_path_s_m.reserve(static_cast<std::size_t>(steps) + 1);
  for (long k = 0; k <= steps; ++k) {
    const double tau = k * dt;
    while (ph + 1 < phases.size() && tau > phases[ph].t1 + 1e-9) ++ph;
    GuideSample smp{tau, u, v, h, 0.0};
    double smp_s = at_s;
    if (!phases.empty()) {
      const Phase& p = phases[ph];
      const double x = p.t1 > p.t0 ? std::clamp((tau - p.t0) / (p.t1 - p.t0), 0.0, 1.0) : 1.0;
      if (p.kind == Phase::Move) {
        const Run& r = runs[p.run];
        const double local = std::clamp(tau - p.t0, 0.0, r.t.back());
        const std::size_t i = std::min<std::size_t>(
            std::upper_bound(r.t.begin(), r.t.end(), local) - r.t.begin(), r.t.size() - 1);
        const std::size_t i0 = i == 0 ? 0 : i - 1;
        const double span = r.t[i] - r.t[i0];
        const double f = span > 0 ? (local - r.t[i0]) / span : 0.0;
        const double s = r.s[i0] + f * (r.s[i] - r.s[i0]);
        runPose(r, s, smp.u_m, smp.v_m, smp.heading_rad);
        smp.speed_mps = r.v[i0] + f * (r.v[i] - r.v[i0]);
        smp_s = r.path_s0 + s;
      } else {
        smp.u_m = p.u, smp.v_m = p.v;
        smp.heading_rad = p.h0 + x * (p.h1 - p.h0);
        smp_s = p.path_s;
      }
    }
    smp.heading_rad = wrapAngle(smp.heading_rad);
    plan.samples.push_back(smp);
    plan.sample_path_s_m.push_back(smp_s);
  }
}

void retimeGuide(GuidePlan& plan, const GuideParams& gp) {
  plan.status = GuideStatus::Ok;
  plan.too_long.clear();
  timeParameterise(plan, gp, plan.start_heading_rad);
}

}  // namespace tourgen
