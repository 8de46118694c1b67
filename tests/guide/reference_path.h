#pragma once
// Test-side reference for the guide's path length: the shortest path through the stops
// that keeps a clearance from the obstacle polygons, by a visibility graph whose nodes
// lie on circles of radius `clearance` around the polygons' convex corners (every
// `arc_step` radians). A segment is usable when it keeps clearance * cos(arc_step / 2)
// from every polygon edge (so the chords between neighbouring arc nodes count), which
// makes the result a lower bound of the true shortest path keeping `clearance`.
#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

#include "tourgen/layout/polygons.h"

namespace tourgen::test {

struct RefPoint {
  double u, v;
};

inline double segSegDistance(RefPoint a, RefPoint b, RefPoint c, RefPoint d) {
  auto cross = [](double ax, double ay, double bx, double by) { return ax * by - ay * bx; };
  const double r_x = b.u - a.u, r_y = b.v - a.v, s_x = d.u - c.u, s_y = d.v - c.v;
  const double den = cross(r_x, r_y, s_x, s_y);
  if (den != 0) {
    const double t = cross(c.u - a.u, c.v - a.v, s_x, s_y) / den;
    const double u = cross(c.u - a.u, c.v - a.v, r_x, r_y) / den;
    if (t >= 0 && t <= 1 && u >= 0 && u <= 1) return 0;  // they cross
  }
  auto pointSeg = [](RefPoint p, RefPoint a, RefPoint b) {
    const double dx = b.u - a.u, dy = b.v - a.v, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p.u - a.u) * dx + (p.v - a.v) * dy) / l2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.u - a.u - t * dx, p.v - a.v - t * dy);
  };
  return std::min({pointSeg(a, c, d), pointSeg(b, c, d), pointSeg(c, a, b), pointSeg(d, a, b)});
}

class ReferencePlanner {
 public:
  ReferencePlanner(const std::vector<MapPolygon>& polys, double clearance, double arc_step)
      : need_(clearance * std::cos(arc_step / 2) - 1e-9) {
    for (const MapPolygon& p : polys) {
      addRing(p.outer, clearance, arc_step, /*outer=*/true);
      for (const auto& h : p.holes) addRing(h, clearance, arc_step, false);
    }
    // Bucket the edges for the visibility tests.
    for (const auto& e : edges_) {
      min_u_ = std::min({min_u_, e.first.u, e.second.u}), max_u_ = std::max({max_u_, e.first.u, e.second.u});
      min_v_ = std::min({min_v_, e.first.v, e.second.v}), max_v_ = std::max({max_v_, e.first.v, e.second.v});
    }
    bw_ = std::max(1, static_cast<int>((max_u_ - min_u_) / kBucket) + 1);
    bh_ = std::max(1, static_cast<int>((max_v_ - min_v_) / kBucket) + 1);
    buckets_.resize(static_cast<std::size_t>(bw_) * bh_);
    for (std::size_t k = 0; k < edges_.size(); ++k) {
      const auto& e = edges_[k];
      forBuckets(std::min(e.first.u, e.second.u) - need_, std::min(e.first.v, e.second.v) - need_,
                 std::max(e.first.u, e.second.u) + need_, std::max(e.first.v, e.second.v) + need_,
                 [&](std::size_t b) { buckets_[b].push_back(static_cast<int>(k)); });
    }
    std::vector<RefPoint> kept;
    for (const RefPoint& n : nodes_)
      if (pointClear(n)) kept.push_back(n);
    nodes_ = kept;
  }

  bool pointClear(RefPoint p) const { return visible(p, p); }

  bool visible(RefPoint a, RefPoint b) const {
    ++stamp_;
    if (seen_.size() != edges_.size()) seen_.assign(edges_.size(), 0);
    bool ok = true;
    forBuckets(std::min(a.u, b.u), std::min(a.v, b.v), std::max(a.u, b.u), std::max(a.v, b.v), [&](std::size_t bk) {
      if (!ok) return;
      for (int k : buckets_[bk]) {
        if (seen_[k] == stamp_) continue;
        seen_[k] = stamp_;
        if (segSegDistance(a, b, edges_[k].first, edges_[k].second) < need_) {
          ok = false;
          return;
        }
      }
    });
    return ok;
  }

  /// Length of the shortest path a -> b (A* over the visibility graph); -1 if none.
  double shortest(RefPoint a, RefPoint b) const {
    if (visible(a, b)) return std::hypot(b.u - a.u, b.v - a.v);
    std::vector<RefPoint> nodes = nodes_;
    nodes.push_back(a);
    nodes.push_back(b);
    const std::size_t n = nodes.size(), src = n - 2, dst = n - 1;
    std::vector<double> g(n, 1e300);
    std::vector<bool> closed(n, false);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    auto h = [&](std::size_t k) { return std::hypot(nodes[k].u - b.u, nodes[k].v - b.v); };
    g[src] = 0;
    open.push({h(src), src});
    while (!open.empty()) {
      const std::size_t k = open.top().second;
      open.pop();
      if (closed[k]) continue;
      closed[k] = true;
      if (k == dst) return g[dst];
      for (std::size_t j = 0; j < n; ++j) {
        if (closed[j] || j == src) continue;
        const double d = std::hypot(nodes[j].u - nodes[k].u, nodes[j].v - nodes[k].v);
        if (g[k] + d >= g[j]) continue;
        if (!visible(nodes[k], nodes[j])) continue;
        g[j] = g[k] + d;
        open.push({g[j] + h(j), j});
      }
    }
    return -1;
  }

  std::size_t nodeCount() const { return nodes_.size(); }

 private:
  static constexpr double kBucket = 2.0;

  void addRing(const std::vector<MapPoint>& ring, double r, double step, bool outer) {
    const std::size_t n = ring.size();
    for (std::size_t k = 0; k < n; ++k) {
      const MapPoint& p = ring[(k + n - 1) % n];
      const MapPoint& c = ring[k];
      const MapPoint& q = ring[(k + 1) % n];
      edges_.push_back({{c.u_m, c.v_m}, {q.u_m, q.v_m}});
      // Outer rings run counter-clockwise around the obstacle, holes clockwise: either
      // way the obstacle is on the left, so a convex obstacle corner turns left.
      const double turn = (c.u_m - p.u_m) * (q.v_m - c.v_m) - (c.v_m - p.v_m) * (q.u_m - c.u_m);
      (void)outer;
      if (turn <= 0) continue;  // a reflex corner: no shortest path touches it
      // Outward normals of the two edges (obstacle on the left -> outside on the right).
      const double a0 = std::atan2(-(c.u_m - p.u_m), (c.v_m - p.v_m));
      double a1 = std::atan2(-(q.u_m - c.u_m), (q.v_m - c.v_m));
      while (a1 < a0) a1 += 2 * M_PI;
      for (double a = a0; a <= a1 + 1e-12; a += step) nodes_.push_back({c.u_m + r * std::cos(a), c.v_m + r * std::sin(a)});
      nodes_.push_back({c.u_m + r * std::cos(a1), c.v_m + r * std::sin(a1)});
    }
  }

  template <class F>
  void forBuckets(double u0, double v0, double u1, double v1, F f) const {
    const int i0 = std::max(0, static_cast<int>((u0 - min_u_) / kBucket)), i1 = std::min(bw_ - 1, static_cast<int>((u1 - min_u_) / kBucket));
    const int j0 = std::max(0, static_cast<int>((v0 - min_v_) / kBucket)), j1 = std::min(bh_ - 1, static_cast<int>((v1 - min_v_) / kBucket));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) f(static_cast<std::size_t>(j) * bw_ + i);
  }

  double need_;
  std::vector<std::pair<RefPoint, RefPoint>> edges_;
  std::vector<RefPoint> nodes_;
  double min_u_ = 1e300, max_u_ = -1e300, min_v_ = 1e300, max_v_ = -1e300;
  int bw_ = 1, bh_ = 1;
  std::vector<std::vector<int>> buckets_;
  mutable std::vector<unsigned> seen_;
  mutable unsigned stamp_ = 0;
};

}  // namespace tourgen::test
