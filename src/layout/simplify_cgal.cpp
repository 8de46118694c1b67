// The one CGAL translation unit of src/layout: simplification of the traced obstacle
// outlines with CGAL's Polyline_simplification_2 (Dyken, Dæhlen, Sevaldrud: "Simultaneous
// curve simplification"), which keeps each polygon-with-holes free of self-intersections.
// Never union raw triangles with CGAL: the grid is traced first (trace.cpp).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/Polyline_simplification_2/Squared_distance_cost.h>
#include <CGAL/Polyline_simplification_2/Stop_above_cost_threshold.h>
#include <CGAL/Polyline_simplification_2/simplify.h>

#include "tourgen/layout/polygons.h"

namespace tourgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;
namespace PS = CGAL::Polyline_simplification_2;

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
    PolygonWithHoles simple =
        PS::simplify(pwh, PS::Squared_distance_cost(), PS::Stop_above_cost_threshold(max_error_m * max_error_m));
    mp.outer = fromCgal(simple.outer_boundary());
    mp.holes.clear();
    for (auto h = simple.holes_begin(); h != simple.holes_end(); ++h) mp.holes.push_back(fromCgal(*h));
  }
  return polys;
}

}  // namespace tourgen
