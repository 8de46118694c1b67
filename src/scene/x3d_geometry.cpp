// X3D geometry VRML97 has not, written as the fields of the node x3d_tables.cpp maps it to
// (x3d_translator.h): composed geometry (triangle and quad sets, strips, fans) as an
// IndexedFaceSet's coordIndex, with its colours per vertex; LineSet as an IndexedLineSet's;
// Geometry2D's surfaces (computed by x3d_geometry2d.cpp) as IndexedFaceSets.
#include <algorithm>
#include <cstdint>
#include <initializer_list>

#include "x3d_lists.h"
#include "x3d_translator.h"

namespace tourgen::x3d_detail {

bool isComposedGeometry(const std::string& name) {
  return name == "IndexedTriangleSet" || name == "TriangleSet" || name == "IndexedQuadSet" || name == "QuadSet" ||
         name == "IndexedTriangleStripSet" || name == "IndexedTriangleFanSet" || name == "TriangleStripSet" ||
         name == "TriangleFanSet";
}

std::size_t Translator::coordinatePoints(pugi::xml_node e) const {
  std::size_t points = 0;
  for (pugi::xml_node c : e.children()) {
    const std::string cn = c.name();
    if (cn != "Coordinate" && cn != "CoordinateDouble") continue;
    if (c.attribute("USE")) {
      auto it = points_of.find(c.attribute("USE").value());
      points = it == points_of.end() ? 0 : it->second;
    } else {
      points = numberCount(c.attribute("point").value()) / 3;
    }
  }
  return points;
}

bool Translator::lineSet(pugi::xml_node e) {
  std::vector<long long> counts;
  if (!x3d::wholeNumbers(e.attribute("vertexCount").value(), counts))
    return fail(line, "<LineSet> vertexCount holds something that is not a whole number");
  const std::size_t points = coordinatePoints(e);
  std::size_t at = 0;
  std::string ci;
  for (long long n : counts) {
    if (n < 2 || static_cast<std::size_t>(n) > points - at)
      return fail(line, "<LineSet> vertexCount " + std::to_string(n) +
                            (n < 2 ? " is below 2 (a line needs two points)"
                                   : " needs more points than its Coordinate has left"));
    for (long long k = 0; k < n; ++k) ci += std::to_string(at + static_cast<std::size_t>(k)) + " ";
    ci += "-1 ";
    at += static_cast<std::size_t>(n);
  }
  emit("  coordIndex [ " + ci + "]");
  return true;
}

bool Translator::composed(pugi::xml_node e, const std::string& name) {
  std::vector<long long> index, counts;
  const bool indexed = name.rfind("Indexed", 0) == 0;
  const char* count_field = name == "TriangleStripSet" ? "stripCount" : name == "TriangleFanSet" ? "fanCount" : nullptr;
  if (indexed && !x3d::wholeNumbers(e.attribute("index").value(), index))
    return fail(line, "<" + name + "> index holds something that is not a whole number from -1 to 2147483647");
  if (count_field && !x3d::wholeNumbers(e.attribute(count_field).value(), counts))
    return fail(line, "<" + name + "> " + count_field + " holds something that is not a whole number");
  if (!indexed) {  // the points of its Coordinate, in order
    const std::size_t points = coordinatePoints(e);
    for (std::size_t i = 0; i < points; ++i) index.push_back(static_cast<long long>(i));
  }
  std::vector<std::vector<long long>> runs;  // strips or fans
  if (name == "IndexedTriangleStripSet" || name == "IndexedTriangleFanSet") {
    runs.emplace_back();
    for (long long v : index) {
      if (v < 0) runs.emplace_back();
      else runs.back().push_back(v);
    }
  } else if (count_field) {
    std::size_t at = 0;
    for (long long n : counts) {
      if (n < 3 || static_cast<std::size_t>(n) > index.size() - at)
        return fail(line, "<" + name + "> " + count_field + " " + std::to_string(n) +
                              (n < 3 ? " is below 3" : " needs more points than its Coordinate has left"));
      runs.emplace_back(index.begin() + static_cast<std::ptrdiff_t>(at), index.begin() + static_cast<std::ptrdiff_t>(at + n));
      at += static_cast<std::size_t>(n);
    }
  }
  std::string ci;
  auto face = [&](std::initializer_list<long long> vs) {
    for (long long v : vs) ci += std::to_string(v) + " ";
    ci += "-1 ";
  };
  const bool quads = name == "IndexedQuadSet" || name == "QuadSet";
  const bool fans = name == "IndexedTriangleFanSet" || name == "TriangleFanSet";
  if (runs.empty()) {
    const std::size_t k = quads ? 4 : 3;
    for (std::size_t i = 0; i + k <= index.size(); i += k) {
      if (quads) face({index[i], index[i + 1], index[i + 2], index[i + 3]});
      else face({index[i], index[i + 1], index[i + 2]});
    }
  }
  for (const std::vector<long long>& r : runs)
    for (std::size_t k = 0; k + 2 < r.size(); ++k) {
      if (fans) face({r[0], r[k + 1], r[k + 2]});
      else if (k % 2 == 0) face({r[k], r[k + 1], r[k + 2]});
      else face({r[k + 1], r[k], r[k + 2]});
    }
  emit("  coordIndex [ " + ci + "]");
  colours_per_vertex = coloursPerVertex(e, name, index);
  const std::string npv = trimmed(e.attribute("normalPerVertex").value());
  if (npv != "false" && npv != "FALSE") emit("  creaseAngle 3.1416");
  return true;
}

bool Translator::coloursPerVertex(pugi::xml_node e, const std::string& name,
                                  const std::vector<long long>& index) {
  const std::string cpv = trimmed(e.attribute("colorPerVertex").value());
  if (cpv != "false" && cpv != "FALSE") return false;
  std::size_t colours = SIZE_MAX;  // a USE'd colour node: not counted here
  for (pugi::xml_node c : e.children()) {
    const std::string cn = c.name();
    if ((cn == "Color" || cn == "ColorRGBA") && !c.attribute("USE"))
      colours = numberCount(c.attribute("color").value()) / (cn == "Color" ? 3 : 4);
  }
  const long long points = index.empty() ? 0 : *std::max_element(index.begin(), index.end()) + 1;
  if (colours < static_cast<std::size_t>(points)) {
    out.notice("<" + name + "> colorPerVertex FALSE, which X3D ignores (its colours are per vertex), kept: its "
               "colour node has fewer colours than points, so they are drawn one per face",
               line);
    return false;
  }
  out.notice("<" + name + "> colorPerVertex FALSE is ignored: X3D's triangle and quad sets take their colours per vertex",
             line);
  return true;
}

bool Translator::surface2DOf(pugi::xml_node e, const std::string& name, x3d::Surface2D& s) {
  std::string why;
  const auto field = [&](std::string_view f) { return std::string(e.attribute(std::string(f).c_str()).value()); };
  const x3d::Surface2DStatus status = x3d::surface2D(name, field, angle_unit, s, why);
  if (status == x3d::Surface2DStatus::NotANumber) return fail(line, why);
  if (status == x3d::Surface2DStatus::LeftOut) {
    out.notice("left out a Geometry2D node that has no surface: " + why, line);
    skipDefsOf(e);
    return false;
  }
  if (!why.empty()) out.notice(why, line);
  return true;
}

bool Translator::writeSurface2D(pugi::xml_node e, const std::string& name, const x3d::Surface2D& s) {
  std::string points, st, faces;
  for (std::size_t i = 0; i + 1 < s.xy.size(); i += 2) points += decimal(s.xy[i]) + " " + decimal(s.xy[i + 1]) + " 0 ";
  for (std::size_t i = 0; i + 1 < s.st.size(); i += 2) st += decimal(s.st[i]) + " " + decimal(s.st[i + 1]) + " ";
  for (std::size_t i = 0; i + 2 < s.triangles.size(); i += 3)
    faces += std::to_string(s.triangles[i]) + " " + std::to_string(s.triangles[i + 1]) + " " +
             std::to_string(s.triangles[i + 2]) + " -1 ";
  std::string solid = "FALSE";
  if (const pugi::xml_attribute a = e.attribute("solid"))
    if (!value(name, "solid", FieldType::SFBool, a.value(), solid)) return false;
  emit("  coord Coordinate { point [ " + points + "] }");
  emit("  texCoord TextureCoordinate { point [ " + st + "] }");
  emit("  coordIndex [ " + faces + "]");
  emit("  solid " + solid);
  return true;
}

}  // namespace tourgen::x3d_detail
