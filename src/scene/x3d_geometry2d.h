#pragma once
// Internal: X3D's Geometry2D surfaces (ISO/IEC 19775-1, Geometry2D component) as
// triangles in the z = 0 plane, for the X3D front end (x3d_translate.h) to write as a
// VRML97 IndexedFaceSet. Rectangle2D, TriangleSet2D, Disk2D (a ring when innerRadius > 0)
// and ArcClose2D (PIE or CHORD) have a surface; Polyline2D, Polypoint2D, Arc2D and
// Circle2D are lines and points, which have none (the front end skips them with a warning).
//
// Circles are cut into kCircleSegments straight segments, as Castle Game Engine's
// default triangulation does (30 slices for a Disk2D); an arc into as many of them as its
// share of the full turn needs, rounded up. The faces' front is the +z side: every
// triangle runs counter-clockwise seen from +z.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace tourgen::x3d {

/// Segments of a whole circle (Disk2D, a full ArcClose2D) [Limit: >= 3].
constexpr int kCircleSegments = 30;

/// True for the Geometry2D nodes with a surface (Rectangle2D, TriangleSet2D, Disk2D, ArcClose2D).
bool isSurface2D(std::string_view x3d_node);

/// True for the Geometry2D nodes that are lines or points (Polyline2D, Polypoint2D, Arc2D, Circle2D).
bool isLines2D(std::string_view x3d_node);

/// A planar surface in the node's z = 0 plane.
struct Surface2D {
  std::vector<double> xy;      ///< 2 per point, in the file's length unit
  std::vector<double> st;      ///< 2 per point: texture coordinates, the bounding box mapped onto [0, 1]^2
  std::vector<int> triangles;  ///< 3 indices into the points per triangle, counter-clockwise from +z
};

enum class Surface2DStatus {
  Ok,           ///< `out` holds the surface (it may have no triangles: an empty TriangleSet2D)
  NotANumber,   ///< a field holds text that is not its number(s): bad input, `why` says which
  LeftOut,      ///< values a browser draws nothing for (a radius <= 0, an innerRadius above
                ///< the outerRadius, an unknown closureType): `why` says which
};

/// The surface of Geometry2D node `x3d_node` (isSurface2D) with the fields `field` gives
/// (its attribute text; "" for a field not given, which takes the X3D default). Angles
/// (ArcClose2D's startAngle, endAngle) are in the file's angle unit, `radians_per_unit`
/// radians each. `why` says what is wrong when the status is not Ok, and, when it is Ok,
/// what was left out of a surface that is still drawn ("" for nothing).
Surface2DStatus surface2D(std::string_view x3d_node, const std::function<std::string(std::string_view)>& field,
                          double radians_per_unit, Surface2D& out, std::string& why);

}  // namespace tourgen::x3d
