// Exact segment and disk audits with CGAL (Epick: the intersection and side tests are
// exact predicates; the disk test compares a squared distance computed in doubles).
// The obstacle edges are bucketed on a coarse grid so a query looks at the edges near it.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>

#include "tourgen/layout/audit.h"

namespace tourgen {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

struct ObstacleAudit::Impl {
  struct Ring {
    std::vector<K::Point_2> pts;
    bool hole;
    double u0, v0, u1, v1;
  };
  std::vector<Ring> rings;
  std::vector<K::Segment_2> edges;
  double map_u0, map_v0, map_u1, map_v1;
  double bucket_m;
  int bw, bh;
  std::vector<std::vector<int>> buckets;

  /// Calls f(bucket index) for every bucket the box overlaps.
  template <class F>
  void forBuckets(double u0, double v0, double u1, double v1, F f) const {
    const int i0 = std::clamp(static_cast<int>(std::floor((u0 - map_u0) / bucket_m)), 0, bw - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor((u1 - map_u0) / bucket_m)), 0, bw - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor((v0 - map_v0) / bucket_m)), 0, bh - 1);
    const int j1 = std::clamp(static_cast<int>(std::floor((v1 - map_v0) / bucket_m)), 0, bh - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) f(static_cast<std::size_t>(j) * bw + i);
  }

  /// Rings of one traced polygon: rings[first] its outer ring, rings[first + 1 .. last) its
  /// holes (the free pockets inside it, such as a room enclosed by walls).
  struct Polygon {
    int first, last;
  };
  std::vector<Polygon> polygons;

  /// Inside (or on) an obstacle: inside (or on) some polygon's outer ring and not strictly
  /// inside one of that polygon's own holes. A hole of one polygon may hold another polygon
  /// (a box standing in a walled room), so being in a hole decides only for its own polygon.
  bool inObstacle(const K::Point_2& p) const {
    auto side = [&](const Ring& r) {
      if (p.x() < r.u0 || p.x() > r.u1 || p.y() < r.v0 || p.y() > r.v1) return CGAL::ON_UNBOUNDED_SIDE;
      return CGAL::bounded_side_2(r.pts.begin(), r.pts.end(), p, K());
    };
    for (const Polygon& poly : polygons) {
      if (side(rings[poly.first]) == CGAL::ON_UNBOUNDED_SIDE) continue;
      bool in_hole = false;
      for (int h = poly.first + 1; h < poly.last && !in_hole; ++h) in_hole = side(rings[h]) == CGAL::ON_BOUNDED_SIDE;
      if (!in_hole) return true;
    }
    return false;
  }
};

ObstacleAudit::ObstacleAudit(const OccupancyGrid& g) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.map_u0 = g.origin_u_m, m.map_v0 = g.origin_v_m;
  m.map_u1 = g.origin_u_m + g.width * g.cell_m, m.map_v1 = g.origin_v_m + g.height * g.cell_m;
  for (const MapPolygon& p : traceBlockedRegions(g)) {
    auto add = [&](const std::vector<MapPoint>& ring, bool hole) {
      Impl::Ring r{{}, hole, 1e300, 1e300, -1e300, -1e300};
      for (const MapPoint& q : ring) {
        r.pts.emplace_back(q.u_m, q.v_m);
        r.u0 = std::min(r.u0, q.u_m), r.u1 = std::max(r.u1, q.u_m);
        r.v0 = std::min(r.v0, q.v_m), r.v1 = std::max(r.v1, q.v_m);
      }
      for (std::size_t k = 0; k < r.pts.size(); ++k) m.edges.emplace_back(r.pts[k], r.pts[(k + 1) % r.pts.size()]);
      m.rings.push_back(std::move(r));
    };
    const int first = static_cast<int>(m.rings.size());
    add(p.outer, false);
    for (const auto& h : p.holes) add(h, true);
    m.polygons.push_back({first, static_cast<int>(m.rings.size())});
  }
  m.bucket_m = std::max(1.0, 10 * g.cell_m);
  m.bw = std::max(1, static_cast<int>(std::ceil((m.map_u1 - m.map_u0) / m.bucket_m)));
  m.bh = std::max(1, static_cast<int>(std::ceil((m.map_v1 - m.map_v0) / m.bucket_m)));
  m.buckets.resize(static_cast<std::size_t>(m.bw) * m.bh);
  for (std::size_t k = 0; k < m.edges.size(); ++k) {
    const auto& e = m.edges[k];
    m.forBuckets(std::min(e.source().x(), e.target().x()), std::min(e.source().y(), e.target().y()),
                 std::max(e.source().x(), e.target().x()), std::max(e.source().y(), e.target().y()),
                 [&](std::size_t b) { m.buckets[b].push_back(static_cast<int>(k)); });
  }
}

ObstacleAudit::~ObstacleAudit() = default;

bool ObstacleAudit::segmentClear(double u0, double v0, double u1, double v1) const {
  const Impl& m = *impl_;
  auto inMap = [&](double u, double v) { return u > m.map_u0 && u < m.map_u1 && v > m.map_v0 && v < m.map_v1; };
  if (!inMap(u0, v0) || !inMap(u1, v1)) return false;  // the map is convex: both ends inside suffice
  const K::Segment_2 s(K::Point_2(u0, v0), K::Point_2(u1, v1));
  if (m.inObstacle(s.source())) return false;
  bool clear = true;
  m.forBuckets(std::min(u0, u1), std::min(v0, v1), std::max(u0, u1), std::max(v0, v1), [&](std::size_t b) {
    for (int k : m.buckets[b]) {
      if (!clear) return;
      if (CGAL::do_intersect(s, m.edges[k])) clear = false;  // touching counts
    }
  });
  return clear;
}

bool ObstacleAudit::diskClear(double u, double v, double r) const {
  const Impl& m = *impl_;
  if (u - r <= m.map_u0 || u + r >= m.map_u1 || v - r <= m.map_v0 || v + r >= m.map_v1) return false;
  const K::Point_2 c(u, v);
  if (m.inObstacle(c)) return false;
  bool clear = true;
  const double r2 = r * r;
  m.forBuckets(u - r, v - r, u + r, v + r, [&](std::size_t b) {
    for (int k : m.buckets[b]) {
      if (!clear) return;
      if (CGAL::compare(CGAL::squared_distance(c, m.edges[k]), r2) != CGAL::LARGER) clear = false;
    }
  });
  return clear;
}

}  // namespace tourgen
