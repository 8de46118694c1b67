// The exact 3D audit with CGAL: an AABB tree of the proper triangles and one of the
// degenerate ones (as segments), queried with Epick, whose do_intersect on boxes,
// segments, points and triangles are exact (filtered) predicates; the camera body with
// exact rational arithmetic (the slab clip of a triangle constructs new points, which
// Epick would round).
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_tree/internal/AABB_node.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tourgen/base/limits.h"
#include "tourgen/layout/audit3d.h"

namespace tourgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Segments = std::vector<K::Segment_3>;
using TriPrimitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using TriTraits = CGAL::AABB_traits<K, TriPrimitive>;
using TriTree = CGAL::AABB_tree<TriTraits>;
using SegPrimitive = CGAL::AABB_segment_primitive<K, Segments::const_iterator>;
using SegTraits = CGAL::AABB_traits<K, SegPrimitive>;
using SegTree = CGAL::AABB_tree<SegTraits>;
using FT = CGAL::Exact_rational;

/// A point in exact rational coordinates, for the slab clip.
struct QPoint {
  FT x, y, z;
};
QPoint exact(const K::Point_3& p) { return {FT(p.x()), FT(p.y()), FT(p.z())}; }

/// Keeps the part of the closed convex polygon `in` (1 vertex: a point, 2: a segment)
/// on the side keep(y) of the plane y = c (Sutherland-Hodgman; exact, may repeat points).
template <class Keep>
std::vector<QPoint> clipY(const std::vector<QPoint>& in, const FT& c, Keep keep) {
  std::vector<QPoint> out;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const QPoint& p = in[k];
    const QPoint& n = in[(k + 1) % in.size()];
    const bool kp = keep(p.y), kn = keep(n.y);
    if (kp) out.push_back(p);
    if (kp != kn) {  // the edge crosses the plane strictly between its ends
      const FT t = (c - p.y) / (n.y - p.y);
      out.push_back({p.x + t * (n.x - p.x), c, p.z + t * (n.z - p.z)});
    }
  }
  return out;
}

/// Whether the convex polygon `poly`, projected onto the floor (x, z), comes within
/// radius r of (cx, cz): a vertex or edge at distance <= r, or the centre strictly inside.
bool polygonNearAxis(const std::vector<QPoint>& poly, const FT& cx, const FT& cz, const FT& r2) {
  int sign = 0;
  bool inside = !poly.empty();
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const QPoint& p = poly[k];
    const QPoint& n = poly[(k + 1) % poly.size()];
    const FT dx = n.x - p.x, dz = n.z - p.z, px = cx - p.x, pz = cz - p.z;
    const FT len2 = dx * dx + dz * dz;
    const FT along = px * dx + pz * dz;  // projection of the centre on the edge, times |d|
    FT d2;
    if (len2 == 0 || along <= 0) {
      d2 = px * px + pz * pz;
    } else if (along >= len2) {
      const FT qx = cx - n.x, qz = cz - n.z;
      d2 = qx * qx + qz * qz;
    } else {
      const FT cross = dx * pz - dz * px;
      if (cross * cross <= r2 * len2) return true;  // distance^2 = cross^2 / len2
      d2 = r2 + 1;                                  // not within r
    }
    if (d2 <= r2) return true;
    if (len2 == 0) continue;  // a repeated vertex has no side
    const FT cross = dx * pz - dz * px;
    const int s = cross > 0 ? 1 : (cross < 0 ? -1 : 0);
    if (s == 0 || (sign != 0 && s != sign)) inside = false;
    sign = s;
  }
  return inside && sign != 0;
}

bool finite(const WorldPoint& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

struct TriangleAudit::Impl {
  Triangles triangles;           // proper triangles
  Segments segments;             // collinear triangles: the segment between the outer two
  std::vector<K::Point_3> points;  // triangles with three equal vertices
  TriTree tri_tree;
  SegTree seg_tree;
  bool ranged = false;
  double y_lo = 0, y_hi = 0;
  double bytes = 0;

  bool inRange(double y0, double y1) const { return !ranged || (y0 >= y_lo && y1 <= y_hi); }

  /// The exact body test for one element (1, 2 or 3 vertices).
  static bool bodyMeets(std::vector<QPoint> poly, const FT& cx, const FT& cz, const FT& r2, const FT& lo,
                        const FT& hi) {
    poly = clipY(poly, lo, [&](const FT& y) { return y >= lo; });
    poly = clipY(poly, hi, [&](const FT& y) { return y <= hi; });
    return !poly.empty() && polygonNearAxis(poly, cx, cz, r2);
  }
};

TriangleAudit::TriangleAudit(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TriangleAudit::TriangleAudit(TriangleAudit&&) noexcept = default;
TriangleAudit& TriangleAudit::operator=(TriangleAudit&&) noexcept = default;
TriangleAudit::~TriangleAudit() = default;

std::size_t TriangleAudit::triangleCount() const { return impl_->triangles.size(); }
std::size_t TriangleAudit::degenerateCount() const { return impl_->segments.size() + impl_->points.size(); }
double TriangleAudit::memoryBytes() const { return impl_->bytes; }

double triangleAuditBytes(std::size_t triangles) {
  const double per = sizeof(K::Triangle_3) + 2.0 * sizeof(TriPrimitive) + sizeof(CGAL::AABB_node<TriTraits>);
  return per * static_cast<double>(triangles);
}

bool TriangleAudit::segmentClear(const WorldPoint& from, const WorldPoint& to) const {
  const Impl& m = *impl_;
  if (!finite(from) || !finite(to) || !m.inRange(std::min(from.y, to.y), std::max(from.y, to.y))) return false;
  const K::Point_3 a(from.x, from.y, from.z), b(to.x, to.y, to.z);
  if (a == b) {  // a point: a zero-length Segment_3 is outside do_intersect's contract
    if (!m.triangles.empty() && m.tri_tree.do_intersect(a)) return false;
    if (!m.segments.empty() && m.seg_tree.do_intersect(a)) return false;
    for (const K::Point_3& p : m.points)
      if (p == a) return false;
    return true;
  }
  const K::Segment_3 s(a, b);
  if (!m.triangles.empty() && m.tri_tree.do_intersect(s)) return false;
  if (!m.segments.empty() && m.seg_tree.do_intersect(s)) return false;
  for (const K::Point_3& p : m.points)
    if (s.has_on(p)) return false;
  return true;
}

bool TriangleAudit::cylinderClear(double x, double z, double r, double y_lo, double y_hi) const {
  const Impl& m = *impl_;
  if (!std::isfinite(x) || !std::isfinite(z) || !std::isfinite(r) || !std::isfinite(y_lo) || !std::isfinite(y_hi) ||
      r < 0 || y_lo > y_hi || !m.inRange(y_lo, y_hi))
    return false;
  // The body's box, widened by a few ulps so the rounding of x +- r cannot shrink it:
  // only a filter, the exact test below decides.
  const double slack = 4 * std::numeric_limits<double>::epsilon() * (std::abs(x) + std::abs(z) + r) + 1e-300;
  const CGAL::Bbox_3 box(x - r - slack, y_lo, z - r - slack, x + r + slack, y_hi, z + r + slack);
  const FT cx(x), cz(z), r2 = FT(r) * FT(r), lo(y_lo), hi(y_hi);
  std::vector<TriPrimitive::Id> tris;
  if (!m.triangles.empty()) m.tri_tree.all_intersected_primitives(box, std::back_inserter(tris));
  for (const auto& t : tris)
    if (Impl::bodyMeets({exact(t->vertex(0)), exact(t->vertex(1)), exact(t->vertex(2))}, cx, cz, r2, lo, hi))
      return false;
  std::vector<SegPrimitive::Id> segs;
  if (!m.segments.empty()) m.seg_tree.all_intersected_primitives(box, std::back_inserter(segs));
  for (const auto& s : segs)
    if (Impl::bodyMeets({exact(s->source()), exact(s->target())}, cx, cz, r2, lo, hi)) return false;
  for (const K::Point_3& p : m.points)
    if (CGAL::do_overlap(p.bbox(), box) && Impl::bodyMeets({exact(p)}, cx, cz, r2, lo, hi)) return false;
  return true;
}

std::optional<TriangleAudit> buildTriangleAudit(const Scene& scene, const TriangleAuditOptions& o, Diagnostics& diag) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string& file = scene.source_path;
  auto impl = std::make_unique<TriangleAudit::Impl>();
  TriangleAudit::Impl& m = *impl;
  if (o.y_lo_m.has_value() != o.y_hi_m.has_value() ||
      (o.y_lo_m && (!std::isfinite(*o.y_lo_m) || !std::isfinite(*o.y_hi_m) || *o.y_lo_m > *o.y_hi_m))) {
    diag.error(file, 0, "the exact audit's height range must give both ends, finite, the lower one first");
    return std::nullopt;
  }
  m.ranged = o.y_lo_m.has_value();
  if (m.ranged) m.y_lo = *o.y_lo_m, m.y_hi = *o.y_hi_m;
  const std::size_t n = scene.triangleCount();
  const float* pos = scene.positions.data();
  std::size_t kept = 0;
  for (std::size_t t = 0; t < n; ++t) {
    const float* v = pos + 9 * t;
    for (int k = 0; k < 9; ++k)
      if (!std::isfinite(v[k])) {
        diag.error(file, 0, "triangle " + std::to_string(t) + " has a vertex that is not a finite number");
        return std::nullopt;
      }
    const double lo = std::min({v[1], v[4], v[7]}), hi = std::max({v[1], v[4], v[7]});
    if (!m.ranged || (hi >= m.y_lo && lo <= m.y_hi)) ++kept;
  }
  m.bytes = triangleAuditBytes(kept);
  std::string why;
  if (!fitsMemoryBudget(m.bytes, why)) {
    diag.error(file, 0, "the exact 3D audit of " + std::to_string(kept) + " triangles " + why);
    return std::nullopt;
  }
  m.triangles.reserve(kept);
  for (std::size_t t = 0; t < n; ++t) {
    const float* v = pos + 9 * t;
    const double lo = std::min({v[1], v[4], v[7]}), hi = std::max({v[1], v[4], v[7]});
    if (m.ranged && (hi < m.y_lo || lo > m.y_hi)) continue;
    const K::Point_3 a(v[0], v[1], v[2]), b(v[3], v[4], v[5]), c(v[6], v[7], v[8]);
    if (!CGAL::collinear(a, b, c)) {
      m.triangles.emplace_back(a, b, c);
    } else if (a == b && b == c) {
      m.points.push_back(a);
    } else if (CGAL::collinear_are_ordered_along_line(a, b, c)) {  // b between a and c
      m.segments.emplace_back(a, c);
    } else if (CGAL::collinear_are_ordered_along_line(b, a, c)) {
      m.segments.emplace_back(b, c);
    } else {
      m.segments.emplace_back(a, b);
    }
  }
  m.tri_tree.insert(m.triangles.begin(), m.triangles.end());
  m.tri_tree.do_not_accelerate_distance_queries();
  m.tri_tree.build();
  m.seg_tree.insert(m.segments.begin(), m.segments.end());
  m.seg_tree.do_not_accelerate_distance_queries();
  m.seg_tree.build();
  TriangleAudit audit(std::move(impl));
  audit.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return audit;
}

}  // namespace tourgen
