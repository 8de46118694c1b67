// The swept occupancy of the moving parts (moving_occupancy.h): breakpoints of the window,
// samples chosen per piece by the chord and turn bounds, each sample's moved triangles
// rasterised into one scratch grid widened by the dilation, then the scratch dilated by
// ceil(r / cell) cells into the caller's grid.
#include "tourgen/layout/moving_occupancy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rasterize_parts.h"
#include "tourgen/base/limits.h"

namespace tourgen {

namespace {

constexpr int kMaxDilationCells = 64;  // chord_m at most this many cells

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

/// What is wrong with the arguments, or "".
std::string checkArguments(double t0, double t1, double y_lo, double y_hi, const OccupancyGrid& g,
                           const SweepOptions& o) {
  if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0)
    return format("the time window [%g, %g] s must be finite with t0 <= t1", t0, t1);
  if (!std::isfinite(y_lo) || !std::isfinite(y_hi) || y_hi < y_lo)
    return format("the height band [%g, %g] m must be finite with lo <= hi", y_lo, y_hi);
  if (g.width <= 0 || g.height <= 0 || !(g.cell_m > 0) ||
      g.blocked.size() != static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height))
    return format("the grid is not sized (%g x %g cells, %g bytes)", g.width, g.height, double(g.blocked.size()));
  if (!(o.chord_m > 0) || !std::isfinite(o.chord_m) || o.chord_m > kMaxDilationCells * g.cell_m)
    return format("chord_m %g m must be > 0 and at most %g cells of %g m", o.chord_m, kMaxDilationCells, g.cell_m);
  if (!(o.max_turn_rad > 0) || !(o.max_turn_rad < M_PI))
    return format("max_turn_rad %g must be in (0, pi)", o.max_turn_rad);
  return "";
}

/// A moving object: its node, its triangles (indices into `tris` [first, first + count)) and
/// its rest bounding box's 8 corners.
struct Mover {
  std::size_t node = 0;
  std::uint32_t object = 0;
  std::size_t first = 0, count = 0;
  double corners[24] = {};
};

/// The moving objects with triangles, and their triangles grouped by object.
void collectMovers(const Scene& scene, std::vector<Mover>& movers, std::vector<std::uint32_t>& tris) {
  const std::vector<int>& on = scene.animation.object_node;
  std::vector<std::size_t> count(on.size(), 0);
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const std::uint32_t o = scene.object_ids[t];
    if (o < on.size() && on[o] >= 0) ++count[o];
  }
  std::vector<std::size_t> slot(on.size(), 0);
  std::size_t total = 0;
  for (std::size_t o = 0; o < on.size(); ++o) {
    if (count[o] == 0) continue;
    Mover m;
    m.node = static_cast<std::size_t>(on[o]);
    m.object = static_cast<std::uint32_t>(o);
    m.first = total;
    slot[o] = total;
    total += count[o];
    movers.push_back(m);
  }
  tris.resize(total);
  std::vector<float> box(6 * on.size(), 0.0f);
  for (std::size_t o = 0; o < on.size(); ++o)
    for (int k = 0; k < 3; ++k) box[6 * o + k] = 1e30f, box[6 * o + 3 + k] = -1e30f;
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const std::uint32_t o = scene.object_ids[t];
    if (o >= on.size() || on[o] < 0) continue;
    tris[slot[o]++] = static_cast<std::uint32_t>(t);
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) {
        const float p = scene.positions[9 * t + 3 * v + k];
        box[6 * o + k] = std::min(box[6 * o + k], p), box[6 * o + 3 + k] = std::max(box[6 * o + 3 + k], p);
      }
  }
  for (Mover& m : movers) {
    m.count = count[m.object];
    for (int c = 0; c < 8; ++c)
      for (int k = 0; k < 3; ++k) m.corners[3 * c + k] = box[6 * m.object + ((c >> k) & 1 ? 3 : 0) + k];
  }
}

/// A clock's active span [start, end) in world time (end infinite for a loop without stop).
void activeSpan(const AnimClock& c, double& start, double& end) {
  start = c.start_s;
  end = c.stop_s > c.start_s ? c.stop_s : INFINITY;
  if (!c.loop) end = std::min(end, c.start_s + c.cycle_s);
}

/// The cycles of clock c that overlap [t0, t1]: n in [n0, n1].
bool cyclesIn(const AnimClock& c, double t0, double t1, double& n0, double& n1) {
  double start, end;
  activeSpan(c, start, end);
  const double lo = std::max(t0, start), hi = std::min(t1, end);
  if (hi < lo) return false;
  n0 = std::floor((lo - start) / c.cycle_s);
  n1 = c.loop ? std::floor((hi - start) / c.cycle_s) : 0;
  return true;
}

/// How many breakpoints the window may hold (before any is made): per clock, its cycles in
/// the window times (its curves' keys + 1), + 2.
double countBreakpoints(const AnimationSet& a, double t0, double t1) {
  std::vector<double> keys(a.clocks.size(), 1.0);
  for (const AnimCurve& c : a.curves)
    if (c.clock >= 0) keys[static_cast<std::size_t>(c.clock)] += c.key_count;
  double n = 0;
  for (std::size_t i = 0; i < a.clocks.size(); ++i) {
    double n0, n1;
    if (cyclesIn(a.clocks[i], t0, t1, n0, n1)) n += (n1 - n0 + 1) * keys[i];
    n += 2;
  }
  return n;
}

/// The breakpoints strictly inside (t0, t1), sorted, unique.
void collectBreakpoints(const AnimationSet& a, double t0, double t1, std::vector<double>& out) {
  auto add = [&](double t) {
    if (t > t0 && t < t1) out.push_back(t);
  };
  for (std::size_t i = 0; i < a.clocks.size(); ++i) {
    const AnimClock& c = a.clocks[i];
    double start, end, n0, n1;
    activeSpan(c, start, end);
    add(start);
    add(end);
    if (!cyclesIn(c, t0, t1, n0, n1)) continue;
    for (double n = n0; n <= n1; ++n) {
      add(start + n * c.cycle_s);
      for (const AnimCurve& cv : a.curves) {
        if (cv.clock != static_cast<int>(i)) continue;
        for (std::uint32_t k = 0; k < cv.key_count; ++k) {
          const double t = start + (n + a.keys[cv.key_first + k]) * c.cycle_s;
          if (t <= end) add(t);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

double edge(double t) { return kEdgeS * std::max(1.0, std::fabs(t)); }

/// Sample i of m + 1 in piece [a, b] of a window [t0, t1]: evenly spaced, the ends that are
/// breakpoints moved inward by edge(); a piece too short for that gives its midpoint.
double sampleTime(double a, double b, double t0, double t1, std::size_t i, std::size_t m) {
  const double lo = a == t0 ? a : a + edge(a), hi = b == t1 ? b : b - edge(b);
  if (hi <= lo) return 0.5 * (a + b);
  return i == m ? hi : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(m);
}

/// Quaternion (w, x, y, z) of an axis-angle (axis need not be unit; zero: none).
void quaternion(const double* r, double* q) {
  const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (!(n > 0)) {
    q[0] = 1, q[1] = q[2] = q[3] = 0;
    return;
  }
  const double s = std::sin(0.5 * r[3]) / n;
  q[0] = std::cos(0.5 * r[3]), q[1] = r[0] * s, q[2] = r[1] * s, q[3] = r[2] * s;
}

/// The poses the sample choice compares: moved corners and node rotations at one time.
struct Probe {
  std::vector<double> corners;  // 24 per mover
  std::vector<double> quats;    // 8 per node: rotation, scale orientation
};

void probe(const AnimationSet& a, const std::vector<Mover>& movers, double t, AnimPose& pose, Probe& p) {
  evaluateAt(a, t, pose);
  for (std::size_t i = 0; i < movers.size(); ++i) {
    const Mat4d& d = pose.node_delta[movers[i].node];
    for (int c = 0; c < 8; ++c) {
      const double* x = movers[i].corners + 3 * c;
      for (int k = 0; k < 3; ++k)
        p.corners[24 * i + 3 * c + k] = d.m[k] * x[0] + d.m[4 + k] * x[1] + d.m[8 + k] * x[2] + d.m[12 + k];
    }
  }
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    quaternion(pose.node_fields.data() + n * kNodeFields + 3, p.quats.data() + 8 * n);
    quaternion(pose.node_fields.data() + n * kNodeFields + 10, p.quats.data() + 8 * n + 4);
  }
}

/// The largest corner move and node turn from p to q.
void compare(const Probe& p, const Probe& q, double& chord, double& turn) {
  chord = 0, turn = 0;
  for (std::size_t i = 0; i < p.corners.size(); i += 3)
    chord = std::max(chord, std::hypot(q.corners[i] - p.corners[i], q.corners[i + 1] - p.corners[i + 1],
                                       q.corners[i + 2] - p.corners[i + 2]));
  for (std::size_t i = 0; i < p.quats.size(); i += 4) {
    double dot = 0;
    for (int k = 0; k < 4; ++k) dot += p.quats[i + k] * q.quats[i + k];
    turn = std::max(turn, 2 * std::acos(std::min(1.0, std::fabs(dot))));
  }
}

/// The sampling: the window cut at its breakpoints, m per piece (m + 1 samples), the
/// largest chord between two consecutive samples of a piece.
struct Plan {
  std::vector<double> cuts;         // t0, breakpoints, t1
  std::vector<std::size_t> steps;   // m per piece
  std::size_t samples = 0;
  double chord_m = 0;
};

/// Per piece the smallest power of two m whose samples meet the chord and turn bounds;
/// false (with `why`) when the samples would pass the limit.

bool choosePieces(const AnimationSet& a, const std::vector<Mover>& movers, const SweepOptions& o, Plan& plan,
                  std::string& why) {
  AnimPose pose;
  Probe prev{std::vector<double>(24 * movers.size()), std::vector<double>(8 * a.nodes.size())}, cur = prev;
  const double t0 = plan.cuts.front(), t1 = plan.cuts.back();
  plan.steps.assign(plan.cuts.size() - 1, 0);
  for (std::size_t p = 0; p + 1 < plan.cuts.size(); ++p) {
    const double ta = plan.cuts[p], tb = plan.cuts[p + 1];
    double piece_chord = 0;
    std::size_t m = 1;
    for (;; m *= 2) {
      if (plan.samples + m + 1 > o.max_samples) {
        why = format("the moving parts need more than %g samples (the limit) to move at most %g m between two; "
                     "at %g s of the window",
                     double(o.max_samples), o.chord_m, ta);
        return false;
      }
      bool fine = true;
      piece_chord = 0;
      probe(a, movers, sampleTime(ta, tb, t0, t1, 0, m), pose, prev);
      for (std::size_t i = 1; i <= m && fine; ++i) {
        probe(a, movers, sampleTime(ta, tb, t0, t1, i, m), pose, cur);
        double chord, turn;
        compare(prev, cur, chord, turn);
        fine = chord <= o.chord_m && turn <= o.max_turn_rad;
        piece_chord = std::max(piece_chord, chord);
        std::swap(prev, cur);
      }
      if (fine) break;
    }
    plan.steps[p] = m;
    plan.samples += m + 1;
    plan.chord_m = std::max(plan.chord_m, piece_chord);
  }
  return true;
}

bool nearIdentity(const Mat4d& d) {
  const Mat4d id;
  for (int k = 0; k < 16; ++k)
    if (std::fabs(d.m[k] - id.m[k]) > 1e-12) return false;
  return true;
}

/// Rasterises every sample of the plan into `scratch` (the grid widened by k cells a side).
void rasterisePlan(const Scene& scene, const std::vector<Mover>& movers, const std::vector<std::uint32_t>& tris,
                   const Plan& plan, double y_lo, double y_hi, OccupancyGrid& scratch, std::vector<double>* times) {
  const AnimationSet& a = scene.animation;
  AnimPose pose;
  raster::P2 flat[8];
  float q[9];
  auto markRow = [&scratch](int j, int i0, int i1) {
    std::uint8_t* row = scratch.blocked.data() + static_cast<std::size_t>(j) * scratch.width;
    for (int i = i0; i <= i1; ++i) row[i] = 1;
  };
  const double t0 = plan.cuts.front(), t1 = plan.cuts.back();
  for (std::size_t p = 0; p < plan.steps.size(); ++p) {
    const double ta = plan.cuts[p], tb = plan.cuts[p + 1];
    for (std::size_t i = 0; i <= plan.steps[p]; ++i) {
      const double t = sampleTime(ta, tb, t0, t1, i, plan.steps[p]);
      if (times) times->push_back(t);
      evaluateAt(a, t, pose);
      for (const Mover& m : movers) {
        if (!objectVisible(pose, m.object)) continue;
        const Mat4d& d = pose.node_delta[m.node];
        const bool still = nearIdentity(d);
        for (std::size_t k = m.first; k < m.first + m.count; ++k) {
          const float* r = &scene.positions[9 * static_cast<std::size_t>(tris[k])];
          if (!still)
            for (int v = 0; v < 3; ++v)
              for (int c = 0; c < 3; ++c)
                q[3 * v + c] = static_cast<float>(d.m[c] * r[3 * v] + d.m[4 + c] * r[3 * v + 1] +
                                                  d.m[8 + c] * r[3 * v + 2] + d.m[12 + c]);
          const int n = raster::clipTriangleToSlab(still ? r : q, y_lo, y_hi, flat);
          if (n > 0) raster::forEachTouchedRow(flat, n, scratch, markRow);
        }
      }
    }
  }
}

/// grid |= scratch dilated by k cells (a square), scratch being grid widened by k a side.
std::size_t dilateInto(const OccupancyGrid& scratch, int k, OccupancyGrid& grid) {
  const int w = grid.width, h = grid.height, ws = scratch.width, hs = scratch.height;
  std::vector<std::uint8_t> across(static_cast<std::size_t>(hs) * w, 0);  // rows of scratch, cols of grid
  for (int j = 0; j < hs; ++j) {
    const std::uint8_t* in = scratch.blocked.data() + static_cast<std::size_t>(j) * ws;
    std::uint8_t* out = across.data() + static_cast<std::size_t>(j) * w;
    int run = 0;  // blocked cells of in[i .. i + 2k]
    for (int x = 0; x < 2 * k; ++x) run += in[x];
    for (int i = 0; i < w; ++i) {
      run += in[i + 2 * k];
      out[i] = run > 0;
      run -= in[i];
    }
  }
  std::size_t fresh = 0;
  std::vector<int> run(static_cast<std::size_t>(w), 0);
  for (int y = 0; y < 2 * k; ++y)
    for (int i = 0; i < w; ++i) run[i] += across[static_cast<std::size_t>(y) * w + i];
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* top = across.data() + static_cast<std::size_t>(j + 2 * k) * w;
    const std::uint8_t* bottom = across.data() + static_cast<std::size_t>(j) * w;
    std::uint8_t* g = grid.blocked.data() + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      run[i] += top[i];
      if (run[i] > 0 && !g[i]) g[i] = 1, ++fresh;
      run[i] -= bottom[i];
    }
  }
  return fresh;
}

}  // namespace

SweepResult sweepMovingParts(const Scene& scene, double t0_s, double t1_s, double y_lo_m, double y_hi_m,
                             OccupancyGrid& grid, const SweepOptions& o) {
  SweepResult r;
  r.message = checkArguments(t0_s, t1_s, y_lo_m, y_hi_m, grid, o);
  const AnimationSet& a = scene.animation;
  if (r.message.empty() && !a.object_node.empty()) {
    const std::vector<std::string> problems = animationProblems(a, scene.objects.size(), scene.materials.size());
    if (!problems.empty()) r.message = "the animation is not valid: " + problems.front();
  }
  if (!r.message.empty()) return r;
  std::vector<Mover> movers;
  std::vector<std::uint32_t> tris;
  if (!a.object_node.empty()) collectMovers(scene, movers, tris);
  r.moving_objects = movers.size();
  r.moving_triangles = tris.size();
  if (movers.empty()) {
    r.ok = true;
    return r;
  }
  const double estimate = countBreakpoints(a, t0_s, t1_s);
  if (estimate > static_cast<double>(o.max_samples)) {
    r.message = format("the window [%g, %g] s holds about %g breakpoints (curves' keys x cycles), ", t0_s, t1_s,
                       estimate) +
                format("more than the limit of %g samples", double(o.max_samples));
    return r;
  }
  Plan plan;
  plan.cuts.reserve(static_cast<std::size_t>(estimate) + 2);
  plan.cuts.push_back(t0_s);
  collectBreakpoints(a, t0_s, t1_s, plan.cuts);  // all > t0: t0 stays first
  r.breakpoints = plan.cuts.size() - 1;
  plan.cuts.push_back(t1_s);
  if (!choosePieces(a, movers, o, plan, r.message)) return r;
  r.samples = plan.samples;
  r.work = static_cast<double>(plan.samples) * static_cast<double>(tris.size());
  r.chord_m = plan.chord_m;
  if (r.work > o.max_work) {
    r.message = format("sweeping the moving parts needs %g samples x %g moving triangles = ", double(plan.samples),
                       double(tris.size())) +
                format("%g, more than the limit of %g", r.work, o.max_work);
    return r;
  }
  const int k = plan.chord_m > 0 ? static_cast<int>(std::ceil(plan.chord_m / grid.cell_m)) : 0;
  OccupancyGrid scratch;
  scratch.cell_m = grid.cell_m;
  scratch.origin_u_m = grid.origin_u_m - k * grid.cell_m;
  scratch.origin_v_m = grid.origin_v_m - k * grid.cell_m;
  scratch.width = grid.width + 2 * k;
  scratch.height = grid.height + 2 * k;
  const double bytes = double(scratch.width) * scratch.height + double(scratch.height) * grid.width;
  if (!fitsMemoryBudget(bytes, r.message)) {
    r.message = "the swept occupancy's scratch grids: " + r.message;
    return r;
  }
  scratch.blocked.assign(static_cast<std::size_t>(scratch.width) * static_cast<std::size_t>(scratch.height), 0);
  if (o.sample_times) o.sample_times->clear(), o.sample_times->reserve(plan.samples);
  rasterisePlan(scene, movers, tris, plan, y_lo_m - plan.chord_m, y_hi_m + plan.chord_m, scratch, o.sample_times);
  r.dilation_cells = k;
  r.cells_blocked = dilateInto(scratch, k, grid);
  r.ok = true;
  return r;
}

}  // namespace tourgen
