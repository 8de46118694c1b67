// The guide planner (issue 4). Per leg between stops:
//  1. A* on the 8-connected grid of cells whose centre keeps r + cell*sqrt(2) + margin
//     from every blocked cell (so every point of those cells keeps r + margin);
//  2. string pulling: the cell path becomes the fewest segments that keep r + margin
//     (r near the stops, which may stand closer to a wall);
//  3. corners become arcs of the turning radius (continuous heading, curvature 1/R);
//     an arc cuts into its corner by R (sec(θ/2) − 1), which the margin pays for;
//  4. an exact audit of every piece against the blocked cells; a corner whose arc does
//     not fit becomes a pivot (the guide stops and turns in place), counted and warned.
// Margins are tried from generous to none, so narrow passages still work.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <queue>
#include <thread>

#include "timing.h"
#include "tourgen/base/units.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/threads.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/runs.h"
#include "tourgen/guide/guide.h"

namespace tourgen {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

struct P2 {
  double u, v;
};

double dist(P2 a, P2 b) { return std::hypot(b.u - a.u, b.v - a.v); }

/// A search state's memory per cell, when a search reaches every cell [bytes].
constexpr double kSearchBytesPerCell = sizeof(double) + sizeof(long) + sizeof(unsigned);

class LegPlanner {
 public:
  LegPlanner(const ClearanceMap& cm, const GuideParams& gp) : cm_(cm), g_(cm.grid()), gp_(gp) {}

  /// Margin level kExact: a cell is usable when its centre point keeps r + 1 cm
  /// (exactly); the segments between centres are then checked one by one.
  static constexpr double kExact = -1.0;

  /// Clearance the cell centres must keep for margin m.
  double centreNeed(double m) const { return gp_.radius_m + g_.cell_m * kSqrt2 + m; }
  bool inC(int i, int j, double m) const {
    if (!g_.inside(i, j)) return false;
    const double d = cm_.centreDistance(i, j);
    if (m != kExact) return d >= centreNeed(m);
    const double need = gp_.radius_m + 0.01;
    if (d - g_.cell_m / kSqrt2 >= need) return true;  // the nearest square is at least that far
    if (d < need) return false;
    return cm_.exactClearance(g_.centreU(i), g_.centreV(j), need + 0.01) >= need;
  }

  /// Conservative-then-exact check that the segment keeps `need` (and `need_end`
  /// within `end_zone` of either end).
  bool segmentClear(P2 a, P2 b, double need, double need_end, double end_zone) const {
    const double len = dist(a, b);
    const double step = g_.cell_m * 0.25;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    const double lip = 0.5 * len / n;  // clearance may dip this much between samples
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const P2 p{a.u + t * (b.u - a.u), a.v + t * (b.v - a.v)};
      const double from_end = std::min(t, 1 - t) * len;
      const double want = (from_end < end_zone ? need_end : need) + lip;
      const int i = g_.cellU(p.u), j = g_.cellV(p.v);
      if (g_.inside(i, j) && cm_.centreDistance(i, j) - g_.cell_m * kSqrt2 >= want) continue;
      if (cm_.exactClearance(p.u, p.v, want + 1) < want) return false;
    }
    return true;
  }

  /// The C-cell nearest to p that p reaches in a straight line keeping r.
  bool attach(P2 p, double m, int& ci, int& cj) const {
    const int pi = g_.cellU(p.u), pj = g_.cellV(p.v);
    const int max_ring = static_cast<int>(std::ceil(2.5 / g_.cell_m));
    for (int ring = 0; ring <= max_ring; ++ring) {
      double best = 1e300;
      int bi = -1, bj = -1;
      for (int dj = -ring; dj <= ring; ++dj)
        for (int di = -ring; di <= ring; ++di) {
          if (std::max(std::abs(di), std::abs(dj)) != ring) continue;
          const int i = pi + di, j = pj + dj;
          if (!inC(i, j, m)) continue;
          const P2 c{g_.centreU(i), g_.centreV(j)};
          const double d = dist(p, c);
          if (d < best && segmentClear(p, c, gp_.radius_m, gp_.radius_m, 0)) best = d, bi = i, bj = j;
        }
      if (bi >= 0) {
        ci = bi, cj = bj;
        return true;
      }
    }
    return false;
  }

  /// A* between two C-cells; the cell centres of the path, start and goal included.
  bool astar(int si, int sj, int gi, int gj, double m, std::vector<P2>& out) const {
    const int W = g_.width;
    const std::size_t N = static_cast<std::size_t>(W) * g_.height;
    if (!stamp_) {
      // Allocated, not written: the pages a search never reaches are never touched (a 700 m
      // plant has 49 M cells; a leg's search reaches a small part of them). The costs and
      // parents are read only where the stamp says this search wrote them.
      g_cost_.reset(new double[N]), parent_.reset(new long[N]);
      stamp_.reset(static_cast<unsigned*>(std::calloc(N, sizeof(unsigned))));
      if (!stamp_) throw std::bad_alloc();
    }
    ++epoch_;
    auto idx = [&](int i, int j) { return static_cast<std::size_t>(j) * W + i; };
    auto h = [&](int i, int j) {
      const double dx = std::abs(i - gi), dy = std::abs(j - gj);
      return (std::max(dx, dy) + (kSqrt2 - 1) * std::min(dx, dy));
    };
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    const std::size_t s = idx(si, sj), goal = idx(gi, gj);
    stamp_[s] = epoch_;
    g_cost_[s] = 0;
    parent_[s] = -1;
    open.push({h(si, sj), s});
    const int di[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    while (!open.empty()) {
      auto [f, k] = open.top();
      open.pop();
      const int i = static_cast<int>(k % W), j = static_cast<int>(k / W);
      if (f > g_cost_[k] + h(i, j) + 1e-9) continue;  // stale
      if (k == goal) break;
      for (int d = 0; d < 8; ++d) {
        const int ni = i + di[d], nj = j + dj[d];
        if (!inC(ni, nj, m)) continue;
        if (d >= 4 && (!inC(i + di[d], j, m) || !inC(i, j + dj[d], m))) continue;  // no corner cutting
        const std::size_t nk = idx(ni, nj);
        const double ng = g_cost_[k] + (d >= 4 ? kSqrt2 : 1.0);
        if (stamp_[nk] == epoch_ && g_cost_[nk] <= ng) continue;
        stamp_[nk] = epoch_;
        g_cost_[nk] = ng;
        parent_[nk] = static_cast<long>(k);
        open.push({ng + h(ni, nj), nk});
      }
    }
    if (stamp_[goal] != epoch_) return false;
    out.clear();
    for (long k = static_cast<long>(goal); k >= 0; k = parent_[k])
      out.push_back({g_.centreU(static_cast<int>(k % W)), g_.centreV(static_cast<int>(k / W))});
    std::reverse(out.begin(), out.end());
    return true;
  }

  /// Fewest segments through the points keeping r + m (r within 1 m of the two ends).
  /// Empty when even neighbouring points do not keep r (possible at kExact).
  std::vector<P2> pull(const std::vector<P2>& pts, double m) const {
    std::vector<P2> out{pts.front()};
    std::size_t i = 0;
    const double need = gp_.radius_m + std::max(m, 0.0), need_end = gp_.radius_m;
    const P2 first = pts.front(), last = pts.back();
    auto clear = [&](P2 a, P2 b) {
      // the end zones belong to the stops, not to every segment
      const bool near_end = dist(a, first) < 1e-9 || dist(b, last) < 1e-9;
      return segmentClear(a, b, need, need_end, near_end ? 1.0 : 0.0);
    };
    while (i + 1 < pts.size()) {
      std::size_t j = i + 1;
      if (!segmentClear(pts[i], pts[j], gp_.radius_m, gp_.radius_m, 0)) return {};
      while (j + 1 < pts.size() && clear(pts[i], pts[j + 1])) ++j;
      out.push_back(pts[j]);
      i = j;
    }
    // Greedy pulling can keep a corner it did not need: drop every vertex whose
    // neighbours see each other, until none goes.
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t k = 1; k + 1 < out.size(); ++k) {
        if (clear(out[k - 1], out[k + 1])) {
          out.erase(out.begin() + static_cast<long>(k));
          changed = true;
          break;
        }
      }
    }
    return out;
  }

 private:
  const ClearanceMap& cm_;
  const OccupancyGrid& g_;
  const GuideParams& gp_;
  struct Free {
    void operator()(unsigned* p) const { std::free(p); }
  };
  mutable std::unique_ptr<double[]> g_cost_;
  mutable std::unique_ptr<long[]> parent_;
  mutable std::unique_ptr<unsigned[], Free> stamp_;
  mutable unsigned epoch_ = 0;
};

/// Lines and arcs for the polyline; corners in `pivot` stay sharp.
std::vector<PathPiece> filletPolyline(const std::vector<P2>& w, double R, const std::vector<bool>& pivot, int leg) {
  const std::size_t n = w.size();
  std::vector<double> T(n, 0.0);
  std::vector<double> theta(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double h_in = std::atan2(w[k].v - w[k - 1].v, w[k].u - w[k - 1].u);
    const double h_out = std::atan2(w[k + 1].v - w[k].v, w[k + 1].u - w[k].u);
    theta[k] = wrapAngle(h_out - h_in);
    if (!pivot[k] && std::fabs(theta[k]) > 1e-9) T[k] = R * std::tan(std::fabs(theta[k]) / 2);
  }
  std::vector<PathPiece> out;
  P2 cur = w[0];
  for (std::size_t k = 1; k < n; ++k) {
    const double len = dist(w[k - 1], w[k]);
    const double h = std::atan2(w[k].v - w[k - 1].v, w[k].u - w[k - 1].u);
    const double end_cut = (k + 1 < n) ? T[k] : 0.0;
    const double line_len = dist(cur, w[k]) - end_cut;
    if (line_len > 1e-9) out.push_back({cur.u, cur.v, h, line_len, 0.0, leg});
    (void)len;
    if (k + 1 < n && T[k] > 0) {
      const P2 a{w[k].u - std::cos(h) * T[k], w[k].v - std::sin(h) * T[k]};
      const double kappa = (theta[k] > 0 ? 1.0 : -1.0) / R;
      out.push_back({a.u, a.v, h, R * std::fabs(theta[k]), kappa, leg});
      const double h_out = h + theta[k];
      cur = {w[k].u + std::cos(h_out) * T[k], w[k].v + std::sin(h_out) * T[k]};
    } else {
      cur = w[k];
    }
  }
  return out;
}

}  // namespace

void pieceAt(const PathPiece& p, double s, double& u, double& v, double& heading) {
  if (p.curvature_per_m == 0) {
    u = p.u0_m + std::cos(p.heading0_rad) * s;
    v = p.v0_m + std::sin(p.heading0_rad) * s;
    heading = p.heading0_rad;
    return;
  }
  const double k = p.curvature_per_m;
  heading = p.heading0_rad + k * s;
  u = p.u0_m + (std::sin(heading) - std::sin(p.heading0_rad)) / k;
  v = p.v0_m - (std::cos(heading) - std::cos(p.heading0_rad)) / k;
}

namespace {

/// Nearest cell centre to p among the cells `usable(i, j)` accepts (of equally near ones
/// the first in row-major order); false when none. Searches rings of cells around p's cell
/// outwards and stops once a ring's nearest possible centre is farther than the best found.
template <class Usable>
bool nearestCell(const OccupancyGrid& g, P2 p, Usable usable, P2& out) {
  double best = 1e300;
  std::size_t best_k = 0;
  auto consider = [&](int i, int j) {
    if (!usable(i, j)) return;
    const P2 c{g.centreU(i), g.centreV(j)};
    const double d = dist(p, c);
    const std::size_t k = static_cast<std::size_t>(j) * g.width + i;
    if (d < best || (d == best && k < best_k)) best = d, best_k = k, out = c;
  };
  const int pi = g.cellU(p.u), pj = g.cellV(p.v);
  if (!g.inside(pi, pj)) {  // no ring bound outside the grid: every cell
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) consider(i, j);
    return best < 1e300;
  }
  const int last_ring = std::max({pi, g.width - 1 - pi, pj, g.height - 1 - pj});
  for (int ring = 0; ring <= last_ring; ++ring) {
    // A centre in ring r lies at least (r - 1/2) cells from p along u or v.
    if (best < 1e300 && (ring - 1) * g.cell_m > best) break;
    const int i0 = std::max(0, pi - ring), i1 = std::min(g.width - 1, pi + ring);
    for (int j : {pj - ring, pj + ring}) {
      if (j < 0 || j >= g.height || (ring == 0 && j != pj)) continue;
      for (int i = i0; i <= i1; ++i) consider(i, j);
      if (ring == 0) break;
    }
    const int j0 = std::max(0, pj - ring + 1), j1 = std::min(g.height - 1, pj + ring - 1);
    for (int i : {pi - ring, pi + ring}) {
      if (ring == 0 || i < 0 || i >= g.width) continue;
      for (int j = j0; j <= j1; ++j) consider(i, j);
    }
  }
  return best < 1e300;
}

/// The start: inside an obstacle, or with no way out for the guide's disk -> a failed
/// plan; closer to a wall than r -> moved (with a warning). Sets the C-cell (si, sj) the
/// walk leaves from.
bool placeStart(const ClearanceMap& cm, const LegPlanner& lp, const GuideParams& gp, P2& start, int& si, int& sj,
                GuidePlan& plan) {
  const OccupancyGrid& walk = cm.grid();
  const double r = gp.radius_m;
  const double c = cm.exactClearance(start.u, start.v, r + 1);
  P2 near = start;
  const bool found = nearestCell(walk, start, [&](int i, int j) { return lp.inC(i, j, LegPlanner::kExact); }, near);
  plan.failed_stop = -1;
  if (!found) {
    plan.status = GuideStatus::NoRoom;
    return false;
  }
  if (c <= 0) {
    plan.status = GuideStatus::StopInObstacle;
    plan.nearest_free_u_m = near.u, plan.nearest_free_v_m = near.v;
    return false;
  }
  if (c >= r && !lp.attach(start, LegPlanner::kExact, si, sj)) {
    // Free, but no roomier point in a straight line: moving it would jump walls.
    plan.status = GuideStatus::StartTooNarrow;
    plan.nearest_free_u_m = near.u, plan.nearest_free_v_m = near.v;
    return false;
  }
  if (c < r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "the start is %.2f m from an obstacle, closer than the guide's radius %.2f m; moved by %.2f m to (%.2f, %.2f)",
                  c, r, dist(start, near), near.u, -near.v);
    plan.warnings.push_back(buf);
    start = near;
    if (!lp.attach(start, LegPlanner::kExact, si, sj)) {
      plan.status = GuideStatus::StartTooNarrow;
      plan.nearest_free_u_m = near.u, plan.nearest_free_v_m = near.v;
      return false;
    }
  }
  return true;
}

/// Cells a disk centre may use (the least conservative level) connected to (si, sj)
/// (4-neighbours: A* never cuts corners either), one byte per cell: the usable cells are
/// marked on the worker threads, then grouped by their rows' runs (layout/runs.h).
std::vector<uint8_t> reachableCells(const LegPlanner& lp, const OccupancyGrid& walk, int si, int sj) {
  const int W = walk.width, H = walk.height;
  OccupancyGrid usable;  // "blocked" = usable here; the walk layout's geometry
  usable.origin_u_m = walk.origin_u_m, usable.origin_v_m = walk.origin_v_m, usable.cell_m = walk.cell_m;
  usable.width = W, usable.height = H;
  usable.blocked.resize(walk.blocked.size());
  inParts(H, workerThreads(4), 64, [&](int, int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < W; ++i) usable.blocked[static_cast<std::size_t>(j) * W + i] = lp.inC(i, j, LegPlanner::kExact);
  });
  const RowRuns runs = rowRuns(usable, true);
  int count = 0;
  const std::vector<int32_t> comp = runComponents(runs, count);
  std::vector<uint8_t> reach(static_cast<std::size_t>(W) * H, 0);
  const long start = runs.find(si, sj);
  if (start < 0) return reach;
  const int32_t mine = comp[static_cast<std::size_t>(start)];
  for (int j = 0; j < H; ++j)
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r)
      if (comp[r] == mine)
        std::fill_n(reach.begin() + static_cast<long>(static_cast<std::size_t>(j) * W + runs.begin[r]),
                    runs.end[r] - runs.begin[r], uint8_t{1});
  return reach;
}

/// Stops: inside an obstacle or unreachable -> a failed plan; too close to a wall ->
/// moved to the nearest reachable point (with a warning).
bool placeStops(const ClearanceMap& cm, const LegPlanner& lp, const GuideParams& gp, const std::vector<uint8_t>& reach,
                GuidePlan& plan) {
  const OccupancyGrid& walk = cm.grid();
  const int W = walk.width;
  const double r = gp.radius_m;
  auto reachable = [&](int i, int j) { return reach[static_cast<std::size_t>(j) * W + i] != 0; };
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    GuideStop& s = plan.stops[k];
    const P2 p{s.u_m, s.v_m};
    const double c = cm.exactClearance(p.u, p.v, r + 1);
    P2 near{p.u, p.v};
    const bool found = nearestCell(walk, p, reachable, near);
    if (c <= 0) {
      plan.status = GuideStatus::StopInObstacle;
      plan.failed_stop = static_cast<int>(k);
      plan.nearest_free_u_m = near.u, plan.nearest_free_v_m = near.v;
      return false;
    }
    int ci, cj;
    if (c < r) {
      // Move to the nearest reachable point that keeps r (a reachable cell centre keeps more).
      if (!found) {
        plan.status = GuideStatus::StopUnreachable;
        plan.failed_stop = static_cast<int>(k);
        return false;
      }
      char buf[256];
      std::snprintf(buf, sizeof buf, "stop %zu \"%s\" is %.2f m from an obstacle, closer than the guide's radius %.2f m; moved by %.2f m to (%.2f, %.2f)",
                    k + 1, s.label.c_str(), c, r, dist(p, near), near.u, -near.v);
      plan.warnings.push_back(buf);
      s.u_m = near.u, s.v_m = near.v;
    } else if (!lp.attach(p, LegPlanner::kExact, ci, cj) || !reach[static_cast<std::size_t>(cj) * W + ci]) {
      plan.status = GuideStatus::StopUnreachable;
      plan.failed_stop = static_cast<int>(k);
      plan.nearest_free_u_m = near.u, plan.nearest_free_v_m = near.v;
      return false;
    }
  }
  return true;
}

/// One leg from a to b: A*, string pulling and fillets for each margin in turn, the
/// shortest leg whose corners all take their arcs kept (pivots where none fits). False
/// when no margin gives a path.
bool planLeg(const ClearanceMap& cm, const LegPlanner& lp, const GuideParams& gp, P2 a, P2 b, int leg,
             std::vector<PathPiece>& out, int& out_pivots) {
  const double r = gp.radius_m;
  // Tight margins first: they give the shortest legs, and the first leg whose corners
  // all take their arcs is kept; wider margins buy the arcs room when they do not.
  const double margins[] = {LegPlanner::kExact, 0.0, 0.05, 0.12, 0.25};
  bool done = false;
  double best_len = 1e300;
  for (double m : margins) {
    int ai, aj, bi, bj;
    if (!lp.attach(a, m, ai, aj) || !lp.attach(b, m, bi, bj)) continue;
    std::vector<P2> cells;
    if (!lp.astar(ai, aj, bi, bj, m, cells)) continue;
    std::vector<P2> pts{a};
    pts.insert(pts.end(), cells.begin(), cells.end());
    pts.push_back(b);
    if (dist(a, b) < 1e-6) pts = {a, b};
    std::vector<P2> poly = lp.pull(pts, m);
    if (poly.size() < 2) continue;
    // Fillets, turning corners whose arc does not fit into pivots.
    std::vector<bool> pivot(poly.size(), false);
    std::vector<PathPiece> pieces;
    for (int attempt = 0; attempt <= static_cast<int>(poly.size()); ++attempt) {
      pieces = filletPolyline(poly, std::max(gp.turning_radius_m, 1e-6), pivot, leg);
      // The arcs may only use the room their segments have.
      bool changed = false;
      for (std::size_t k = 1; k + 1 < poly.size() && !changed; ++k) {
        if (pivot[k]) continue;
        const double h_in = std::atan2(poly[k].v - poly[k - 1].v, poly[k].u - poly[k - 1].u);
        const double h_out = std::atan2(poly[k + 1].v - poly[k].v, poly[k + 1].u - poly[k].u);
        const double th = std::fabs(wrapAngle(h_out - h_in));
        const double T = gp.turning_radius_m * std::tan(th / 2);
        const double room_in = dist(poly[k - 1], poly[k]) * (k - 1 == 0 ? 1.0 : 0.5);
        const double room_out = dist(poly[k], poly[k + 1]) * (k + 1 == poly.size() - 1 ? 1.0 : 0.5);
        if (th > 1e-9 && (T > room_in + 1e-9 || T > room_out + 1e-9 || th > M_PI * 0.95)) pivot[k] = changed = true;
      }
      if (changed) continue;
      // Exact audit of the arcs.
      for (const PathPiece& p : pieces) {
        if (p.curvature_per_m == 0) continue;
        const int n = std::max(2, static_cast<int>(p.length_m / 0.01));
        for (int q = 0; q <= n && !changed; ++q) {
          double u, v, h;
          pieceAt(p, p.length_m * q / n, u, v, h);
          if (cm.exactClearance(u, v, r + 0.01) < r + 0.005) {
            // the arc of which corner? the one nearest to this point
            double best = 1e300;
            std::size_t bk = 0;
            for (std::size_t k = 1; k + 1 < poly.size(); ++k)
              if (!pivot[k] && dist(poly[k], {u, v}) < best) best = dist(poly[k], {u, v}), bk = k;
            if (bk) pivot[bk] = changed = true;
          }
        }
        if (changed) break;
      }
      if (!changed) break;
    }
    int pivots = 0;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) pivots += pivot[k];
    double len = 0;
    for (const PathPiece& p : pieces) len += p.length_m;
    // A pivot breaks the walk (the guide stops and turns in place): only when nothing else fits.
    const double score = len + 1000.0 * pivots;
    if (score < best_len) best_len = score, out = pieces, out_pivots = pivots;
    done = true;
    if (pivots == 0) break;
  }
  return done;
}

/// The path's length and its least clearance, audited exactly every 2 cm (a line piece
/// keeps r + margin by construction; checked anyway).
void auditPath(const ClearanceMap& cm, const GuideParams& gp, GuidePlan& plan) {
  plan.min_clearance_m = 1e9;
  for (const PathPiece& p : plan.pieces) {
    plan.length_m += p.length_m;
    const int n = std::max(2, static_cast<int>(p.length_m / 0.02));
    for (int q = 0; q <= n; ++q) {
      double u, v, h;
      pieceAt(p, p.length_m * q / n, u, v, h);
      plan.min_clearance_m = std::min(plan.min_clearance_m, cm.exactClearance(u, v, gp.radius_m + 1));
    }
  }
}

}  // namespace

GuidePlan planGuide(const OccupancyGrid& walk, const GuideParams& gp, double su, double sv, double sh,
                    const std::vector<GuideStop>& stops_in) {
  const auto t0 = std::chrono::steady_clock::now();
  GuidePlan plan;
  plan.stops = stops_in;
  const ClearanceMap cm(walk);
  LegPlanner lp(cm, gp);
  P2 start{su, sv};
  int si = -1, sj = -1;
  if (!placeStart(cm, lp, gp, start, si, sj, plan)) return plan;
  plan.start_u_m = start.u, plan.start_v_m = start.v;
  if (!placeStops(cm, lp, gp, reachableCells(lp, walk, si, sj), plan)) return plan;
  plan.status = GuideStatus::Ok;

  std::vector<P2> points{start};
  for (const GuideStop& s : plan.stops) points.push_back({s.u_m, s.v_m});
  // The legs are independent once the stops are placed: they are planned side by side, each
  // worker with its own search state, taking the next leg when done; then joined in order.
  struct Leg {
    std::vector<PathPiece> pieces;
    int pivots = 0;
    bool found = false;
  };
  const int legs = static_cast<int>(points.size()) - 1;
  std::vector<Leg> leg_plans(static_cast<std::size_t>(std::max(legs, 0)));
  std::atomic<int> next_leg{0};
  auto worker = [&](const LegPlanner& mine) {
    for (int leg; (leg = next_leg.fetch_add(1)) < legs;) {
      Leg& l = leg_plans[static_cast<std::size_t>(leg)];
      l.found = planLeg(cm, mine, gp, points[leg], points[leg + 1], leg, l.pieces, l.pivots);
    }
  };
  {
    // A leg's search may reach every cell (a maze): each extra worker's state must fit the
    // memory budget beside what the layout's estimate already holds for one (limits.h).
    int helpers = std::min(workerThreads(4), legs) - 1;
    const double cells = static_cast<double>(walk.width) * walk.height;
    std::string why;
    while (helpers > 0 && !fitsMemoryBudget(cells * (kLayoutBytesPerCell + kSearchBytesPerCell * helpers), why)) --helpers;
    std::vector<std::unique_ptr<LegPlanner>> planners;
    std::vector<std::thread> team;
    for (int h = 0; h < helpers; ++h) planners.push_back(std::make_unique<LegPlanner>(cm, gp));
    for (int h = 0; h < helpers; ++h) team.emplace_back(worker, std::cref(*planners[static_cast<std::size_t>(h)]));
    worker(lp);
    for (std::thread& t : team) t.join();
  }
  for (int leg = 0; leg < legs; ++leg) {
    Leg& l = leg_plans[static_cast<std::size_t>(leg)];
    if (!l.found) {
      plan.status = GuideStatus::NoPath;
      plan.failed_stop = leg;
      return plan;
    }
    plan.pivots += l.pivots;
    plan.pieces.insert(plan.pieces.end(), l.pieces.begin(), l.pieces.end());
  }
  auditPath(cm, gp, plan);
  if (plan.pivots > 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d corner%s too sharp for the turning radius: the guide stops and turns in place there",
                  plan.pivots, plan.pivots == 1 ? " is" : "s are");
    plan.warnings.push_back(buf);
  }
  timeParameterise(plan, gp, sh);
  plan.plan_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

}  // namespace tourgen
