// The one CGAL translation unit of src/layout: simplification of the traced obstacle
// outlines with CGAL's Polyline_simplification_2 (Dyken, Dæhlen, Sevaldrud: "Simultaneous
// curve simplification"), which keeps each polygon-with-holes free of self-intersections.
// Never union raw triangles with CGAL: the grid is traced first (trace.cpp).
//
// "Within half a cell" is measured in the grid's own metric, L∞: every corner of the cell
// outline stays inside the half-cell square around some point of the simplified outline.
// (In the Euclidean metric no corner of a diagonal staircase could go: each lies 0.71
// cells from its neighbours' chord, so half a cell would only merge collinear corners.)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/Polyline_simplification_2/Stop_above_cost_threshold.h>
#include <CGAL/Polyline_simplification_2/simplify.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "tourgen/layout/polygons.h"

namespace tourgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;
namespace PS = CGAL::Polyline_simplification_2;

/// L∞ distance from point (px, py) to the segment a + t (d), t in [0, 1]: the minimum of
/// the convex piecewise-linear max(|x(t) - px|, |y(t) - py|), found among its kinks.
double chebyshevToSegment(double ax, double ay, double dx, double dy, double px, double py) {
  const double ex = ax - px, ey = ay - py;
  auto f = [&](double t) { return std::max(std::fabs(ex + t * dx), std::fabs(ey + t * dy)); };
  double best = std::min(f(0), f(1));
  auto tryT = [&](double num, double den) {
    if (den != 0) {
      const double t = num / den;
      if (t > 0 && t < 1) best = std::min(best, f(t));
    }
  };
  tryT(-ex, dx);
  tryT(-ey, dy);
  tryT(-(ex - ey), dx - dy);  // x(t) - px == y(t) - py
  tryT(-(ex + ey), dx + dy);  // x(t) - px == -(y(t) - py)
  return best;
}

/// A number in [0, 1) fixed by the point's coordinates (splitmix64 of their bits).
double pointHash(double x, double y) {
  uint64_t bx, by;
  std::memcpy(&bx, &x, 8), std::memcpy(&by, &y, 8);
  uint64_t z = bx * 0x9E3779B97F4A7C15ull ^ (by + 0x632BE59BD9B4E019ull + (bx << 6) + (bx >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// Cost of removing a vertex: the largest L∞ distance of the original points it
/// stands for from the new edge (cf. CGAL's Squared_distance_cost), plus a tie-break far
/// below the threshold fixed by the vertex's position. Without it, vertices of equal cost
/// (a staircase has many) leave CGAL's queue in the order of their memory addresses, and
/// the simplified outlines changed from run to run with the heap's layout.
struct ChebyshevCost {
  double tie_m = 0;  ///< at most this much is added to a cost
  template <class CDT>
  boost::optional<typename CDT::Geom_traits::FT> operator()(
      const CGAL::Constrained_triangulation_plus_2<CDT>& pct,
      typename CGAL::Constrained_triangulation_plus_2<CDT>::Vertices_in_constraint_iterator vicq) const {
    using Plus = CGAL::Constrained_triangulation_plus_2<CDT>;
    auto vicp = boost::prior(vicq), vicr = boost::next(vicq);
    const auto& p = (*vicp)->point();
    const auto& r = (*vicr)->point();
    double worst = 0;
    typename Plus::Points_in_constraint_iterator pp(vicp), rr(vicr);
    for (++pp; pp != rr; ++pp)
      worst = std::max(worst, chebyshevToSegment(p.x(), p.y(), r.x() - p.x(), r.y() - p.y(), pp->x(), pp->y()));
    (void)pct;
    const auto& q = (*vicq)->point();
    return typename CDT::Geom_traits::FT(worst + tie_m * pointHash(q.x(), q.y()));
  }
};

Polygon toCgal(const std::vector<MapPoint>& pts) {
  Polygon p;
  for (const MapPoint& m : pts) p.push_back(Point(m.u_m, m.v_m));
  return p;
}

std::vector<MapPoint> fromCgal(const Polygon& p) {
  std::vector<MapPoint> out;
  out.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it) out.push_back({it->x(), it->y()});
  return out;
}

}  // namespace

std::vector<MapPolygon> obstaclePolygons(const OccupancyGrid& grid, double max_error_m) {
  std::vector<MapPolygon> polys = traceBlockedRegions(grid);
  if (max_error_m <= 0) return polys;
  for (MapPolygon& mp : polys) {
    if (mp.outer.size() <= 4 && mp.holes.empty()) continue;  // a rectangle stays one
    std::vector<Polygon> holes;
    for (const auto& h : mp.holes) holes.push_back(toCgal(h));
    PolygonWithHoles pwh(toCgal(mp.outer), holes.begin(), holes.end());
    // The small slack keeps corners exactly half a cell away (floating point) removable.
    PolygonWithHoles simple =
        PS::simplify(pwh, ChebyshevCost{max_error_m * 1e-10}, PS::Stop_above_cost_threshold(max_error_m * (1 + 1e-9)));
    mp.outer = fromCgal(simple.outer_boundary());
    mp.holes.clear();
    for (auto h = simple.holes_begin(); h != simple.holes_end(); ++h) mp.holes.push_back(fromCgal(*h));
  }
  return polys;
}

}  // namespace tourgen
