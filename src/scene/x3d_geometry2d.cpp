// Geometry2D surfaces as triangles (x3d_geometry2d.h). Field defaults from the X3D 4.0
// unified object model: Rectangle2D size 2 2; Disk2D outerRadius 1, innerRadius 0;
// ArcClose2D radius 1, startAngle 0, endAngle pi/2, closureType PIE. The arc runs
// counter-clockwise from startAngle to endAngle; equal angles, or angles 2 pi or more
// apart, give the whole disk (X3D's rule for Arc2D and ArcClose2D).
#include "x3d_geometry2d.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace tourgen::x3d {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The numbers of an X3D attribute (blanks or commas between them); false when one is
/// not a finite number.
bool numbers(const std::string& text, std::vector<double>& out) {
  out.clear();
  const char* p = text.c_str();
  while (*p) {
    while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v) || (*end && !std::isspace(static_cast<unsigned char>(*end)) && *end != ','))
      return false;
    out.push_back(v);
    p = end;
  }
  return true;
}

/// Field `name` as `count` numbers (its default when not given); false with `why`.
bool fieldNumbers(const std::function<std::string(std::string_view)>& field, std::string_view node, const char* name,
                  std::vector<double> defaults, std::vector<double>& out, std::string& why) {
  const std::string text = field(name);
  std::vector<double> v;
  if (!numbers(text, v) || (!v.empty() && v.size() != defaults.size())) {
    why = "<" + std::string(node) + "> " + name + "=\"" + text + "\" is not " +
          (defaults.size() == 1 ? "a number" : std::to_string(defaults.size()) + " numbers");
    return false;
  }
  out = v.empty() ? std::move(defaults) : v;
  return true;
}

void point(Surface2D& s, double x, double y) {
  s.xy.push_back(x);
  s.xy.push_back(y);
}
void triangle(Surface2D& s, int a, int b, int c) {
  s.triangles.insert(s.triangles.end(), {a, b, c});
}

/// A point on the circle of radius `r` at angle `a_rad`.
void onCircle(Surface2D& s, double r, double a_rad) { point(s, r * std::cos(a_rad), r * std::sin(a_rad)); }

/// The whole disk of radius `outer`, or the ring down to `inner` (> 0), kCircleSegments around.
void disk(Surface2D& s, double outer, double inner) {
  const int n = kCircleSegments;
  for (int i = 0; i < n; ++i) onCircle(s, outer, 2 * kPi * i / n);
  if (inner <= 0) {
    point(s, 0, 0);  // the centre, point n
    for (int i = 0; i < n; ++i) triangle(s, n, i, (i + 1) % n);
    return;
  }
  for (int i = 0; i < n; ++i) onCircle(s, inner, 2 * kPi * i / n);  // points n .. 2n-1
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    triangle(s, i, j, n + j);  // each segment's quad of the ring as two triangles
    triangle(s, i, n + j, n + i);
  }
}

/// The texture coordinates: the surface's bounding box onto [0, 1] x [0, 1].
void mapTexture(Surface2D& s) {
  if (s.xy.empty()) return;
  double x0 = s.xy[0], x1 = x0, y0 = s.xy[1], y1 = y0;
  for (std::size_t i = 0; i + 1 < s.xy.size(); i += 2) {
    x0 = std::min(x0, s.xy[i]), x1 = std::max(x1, s.xy[i]);
    y0 = std::min(y0, s.xy[i + 1]), y1 = std::max(y1, s.xy[i + 1]);
  }
  const double w = x1 > x0 ? x1 - x0 : 1, h = y1 > y0 ? y1 - y0 : 1;
  for (std::size_t i = 0; i + 1 < s.xy.size(); i += 2) {
    s.st.push_back((s.xy[i] - x0) / w);
    s.st.push_back((s.xy[i + 1] - y0) / h);
  }
}

Surface2DStatus arcClose(const std::function<std::string(std::string_view)>& field, double radians_per_unit,
                         Surface2D& s, std::string& why) {
  std::vector<double> r, a0, a1;
  if (!fieldNumbers(field, "ArcClose2D", "radius", {1}, r, why) ||
      !fieldNumbers(field, "ArcClose2D", "startAngle", {0}, a0, why) ||
      !fieldNumbers(field, "ArcClose2D", "endAngle", {kPi / 2 / radians_per_unit}, a1, why))
    return Surface2DStatus::NotANumber;
  std::string closure = field("closureType");
  closure.erase(std::remove(closure.begin(), closure.end(), '"'), closure.end());
  closure.erase(std::remove_if(closure.begin(), closure.end(), [](unsigned char c) { return std::isspace(c); }),
                closure.end());
  if (closure.empty()) closure = "PIE";
  if (closure != "PIE" && closure != "CHORD") {
    why = "<ArcClose2D> closureType \"" + closure + "\" is neither PIE nor CHORD";
    return Surface2DStatus::LeftOut;
  }
  if (!(r[0] > 0)) {
    why = "<ArcClose2D> radius is not above 0";
    return Surface2DStatus::LeftOut;
  }
  const double start_rad = a0[0] * radians_per_unit;
  double sweep_rad = (a1[0] - a0[0]) * radians_per_unit;
  if (sweep_rad == 0 || std::abs(sweep_rad) >= 2 * kPi) {  // the whole disk, no chord or radius drawn
    disk(s, r[0], 0);
    return Surface2DStatus::Ok;
  }
  if (sweep_rad < 0) sweep_rad += 2 * kPi;  // counter-clockwise from start to end
  const bool chord = closure == "CHORD";
  const int n = std::max(chord ? 2 : 1, static_cast<int>(std::ceil(kCircleSegments * sweep_rad / (2 * kPi) - 1e-9)));
  for (int k = 0; k <= n; ++k) onCircle(s, r[0], start_rad + sweep_rad * k / n);  // points 0 .. n
  if (chord) {  // the arc's points as one convex polygon, fanned from the first
    for (int k = 1; k < n; ++k) triangle(s, 0, k, k + 1);
  } else {  // a slice of pie: each segment with the centre
    point(s, 0, 0);
    for (int k = 0; k < n; ++k) triangle(s, n + 1, k, k + 1);
  }
  return Surface2DStatus::Ok;
}

}  // namespace

bool isSurface2D(std::string_view n) {
  return n == "Rectangle2D" || n == "TriangleSet2D" || n == "Disk2D" || n == "ArcClose2D";
}

bool isLines2D(std::string_view n) { return n == "Polyline2D" || n == "Polypoint2D" || n == "Arc2D" || n == "Circle2D"; }

Surface2DStatus surface2D(std::string_view node, const std::function<std::string(std::string_view)>& field,
                          double radians_per_unit, Surface2D& s, std::string& why) {
  s = Surface2D();
  why.clear();
  if (node == "Rectangle2D") {
    std::vector<double> size;
    if (!fieldNumbers(field, node, "size", {2, 2}, size, why)) return Surface2DStatus::NotANumber;
    if (!(size[0] > 0 && size[1] > 0)) {
      why = "<Rectangle2D> size is not above 0 in both directions";
      return Surface2DStatus::LeftOut;
    }
    const double hx = size[0] / 2, hy = size[1] / 2;
    point(s, -hx, -hy), point(s, hx, -hy), point(s, hx, hy), point(s, -hx, hy);
    triangle(s, 0, 1, 2), triangle(s, 0, 2, 3);
  } else if (node == "TriangleSet2D") {
    const std::string text = field("vertices");
    std::vector<double> v;
    if (!numbers(text, v)) {
      why = "<TriangleSet2D> vertices holds something that is not a number";
      return Surface2DStatus::NotANumber;
    }
    if (v.size() % 6 != 0) {  // X3D: the vertices after the last whole triangle are ignored
      why = "<TriangleSet2D> vertices is not a whole number of triangles (3 points of 2 numbers each): "
            "left out the numbers after the last whole triangle";
      v.resize(v.size() - v.size() % 6);
    }
    s.xy = v;
    for (int k = 0; k + 2 < static_cast<int>(v.size() / 2); k += 3) triangle(s, k, k + 1, k + 2);
  } else if (node == "Disk2D") {
    std::vector<double> outer, inner;
    if (!fieldNumbers(field, node, "outerRadius", {1}, outer, why) ||
        !fieldNumbers(field, node, "innerRadius", {0}, inner, why))
      return Surface2DStatus::NotANumber;
    if (!(outer[0] > 0) || inner[0] < 0 || inner[0] >= outer[0]) {
      why = inner[0] == outer[0] && outer[0] > 0
                ? "<Disk2D> innerRadius equal to its outerRadius is a circle, a line without surface"
                : "<Disk2D> radii are not 0 <= innerRadius < outerRadius";
      return Surface2DStatus::LeftOut;
    }
    disk(s, outer[0], inner[0]);
  } else if (node == "ArcClose2D") {
    const Surface2DStatus st = arcClose(field, radians_per_unit, s, why);
    if (st != Surface2DStatus::Ok) return st;
  } else {
    why = "<" + std::string(node) + "> is not a Geometry2D surface";
    return Surface2DStatus::LeftOut;
  }
  mapTexture(s);
  return Surface2DStatus::Ok;
}

}  // namespace tourgen::x3d
