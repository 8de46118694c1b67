// world.movers: the closed form of a mover's motion and the mover as an animated object of the
// scene (movers.h).
#include "tourgen/pipeline/movers.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace tourgen {
namespace {

std::size_t segmentCount(const MoverSpec& m) {
  const std::size_t n = m.path_xz_m.size();
  return n < 2 ? 0 : m.loop ? n : n - 1;
}

/// Segment i: from point i to point i + 1 (the first again for a loop's last).
std::pair<double, double> segmentVector(const MoverSpec& m, std::size_t i) {
  const auto& a = m.path_xz_m[i];
  const auto& b = m.path_xz_m[(i + 1) % m.path_xz_m.size()];
  return {b.first - a.first, b.second - a.second};
}

double segmentHeading(const MoverSpec& m, std::size_t i) {
  const auto [dx, dz] = segmentVector(m, i);
  return std::atan2(-dz, dx);
}

double segmentLength(const MoverSpec& m, std::size_t i) {
  const auto [dx, dz] = segmentVector(m, i);
  return std::hypot(dx, dz);
}

double pathLength(const MoverSpec& m) {
  double length_m = 0;
  for (std::size_t i = 0; i < segmentCount(m); ++i) length_m += segmentLength(m, i);
  return length_m;
}

MoverPose restPose(const MoverSpec& m) {
  MoverPose p;
  if (m.path_xz_m.empty()) return p;
  p.x_m = m.path_xz_m[0].first, p.z_m = m.path_xz_m[0].second;
  if (segmentCount(m) > 0) p.heading_rad = segmentHeading(m, 0);
  return p;
}

}  // namespace

double moverCycle_s(const MoverSpec& m) { return m.speed_mps > 0 ? pathLength(m) / m.speed_mps : 0; }

MoverPose moverPose(const MoverSpec& m, double world_t_s) {
  const std::size_t segments = segmentCount(m);
  if (segments == 0 || !(m.speed_mps > 0) || !std::isfinite(world_t_s) || world_t_s < m.start_s) return restPose(m);
  const double cycle_s = moverCycle_s(m);
  const double e_s = world_t_s - m.start_s;
  MoverPose p;
  if (!m.loop && e_s >= cycle_s) {  // stopped at the last point, facing along the last segment
    p.x_m = m.path_xz_m.back().first, p.z_m = m.path_xz_m.back().second;
    p.heading_rad = segmentHeading(m, segments - 1);
    return p;
  }
  p.moving = true;
  double s_m = (m.loop ? std::fmod(e_s, cycle_s) : e_s) * m.speed_mps;  // arc length into this pass
  for (std::size_t i = 0; i < segments; ++i) {
    const double len_m = segmentLength(m, i);
    if (s_m < len_m) {  // on segment i (at its start, s 0, it already faces along it)
      const auto [dx, dz] = segmentVector(m, i);
      const double u = s_m / len_m;
      p.x_m = m.path_xz_m[i].first + u * dx, p.z_m = m.path_xz_m[i].second + u * dz;
      p.heading_rad = segmentHeading(m, i);
      return p;
    }
    s_m -= len_m;
  }
  // Past the sum of the segments by rounding: a loop is back at its first point, a once path
  // at its last.
  const std::size_t end = m.loop ? 0 : m.path_xz_m.size() - 1;
  p.x_m = m.path_xz_m[end].first, p.z_m = m.path_xz_m[end].second;
  p.heading_rad = segmentHeading(m, m.loop ? 0 : segments - 1);
  return p;
}

double moverFootprintDistance(const MoverSpec& m, double world_t_s, double x_m, double z_m) {
  const MoverPose p = moverPose(m, world_t_s);
  const double dx = x_m - p.x_m, dz = z_m - p.z_m;
  if (m.shape == MoverSpec::Shape::Cylinder) return std::max(0.0, std::hypot(dx, dz) - m.size_m[0]);
  // In the box's own frame: a along its heading (map direction (cos h, sin h) = world (cos h, -sin h)).
  const double c = std::cos(p.heading_rad), s = std::sin(p.heading_rad);
  const double a = dx * c - dz * s, b = dx * s + dz * c;
  const double ea = std::max(0.0, std::fabs(a) - m.size_m[0] / 2), eb = std::max(0.0, std::fabs(b) - m.size_m[2] / 2);
  return std::hypot(ea, eb);
}

MoverApproach closestApproach(const MoverSpec& m, const std::vector<TimedPoint>& path, double radius_m, double step_m) {
  MoverApproach best;
  if (path.empty()) return best;
  // How many checks between two points: neither the body nor the mover moves more than step_m.
  double span_m = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    span_m += std::hypot(path[i].x_m - path[i - 1].x_m, path[i].z_m - path[i - 1].z_m) +
              m.speed_mps * std::max(0.0, path[i].t_s - path[i - 1].t_s);
  step_m = std::max(step_m, span_m / static_cast<double>(kMaxApproachChecks));
  const auto check = [&](double t_s, double x, double z) {
    const double c = moverFootprintDistance(m, t_s, x, z) - radius_m;
    if (!best.any || c < best.clearance_m) best.clearance_m = c, best.t_s = t_s, best.x_m = x, best.z_m = z, best.any = true;
  };
  check(path[0].t_s, path[0].x_m, path[0].z_m);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const TimedPoint& a = path[i - 1];
    const TimedPoint& b = path[i];
    const double moved_m = std::max(std::hypot(b.x_m - a.x_m, b.z_m - a.z_m), m.speed_mps * std::max(0.0, b.t_s - a.t_s));
    const int n = std::max(1, static_cast<int>(std::ceil(moved_m / step_m)));
    for (int k = 1; k <= n; ++k) {
      const double u = static_cast<double>(k) / n;
      check(a.t_s + u * (b.t_s - a.t_s), a.x_m + u * (b.x_m - a.x_m), a.z_m + u * (b.z_m - a.z_m));
    }
  }
  best.within_m = 2 * step_m;
  return best;
}

std::string moversKey(const std::vector<MoverSpec>& movers) {
  std::string key;
  char buf[64];
  const auto num = [&](double v) { std::snprintf(buf, sizeof buf, "%.17g,", v), key += buf; };
  for (const MoverSpec& m : movers) {
    key += m.label + '\x1f' + (m.shape == MoverSpec::Shape::Box ? "b" : "c");
    for (const double v : m.size_m) num(v);
    for (const auto& [x, z] : m.path_xz_m) num(x), num(z);
    num(m.speed_mps), num(m.start_s), num(m.loop), num(m.has_colour);
    for (const double v : m.colour) num(v);
    key += '\x1e';
  }
  return key;
}

std::size_t moverTriangles(const MoverSpec& m) {
  return m.shape == MoverSpec::Shape::Box ? 12 : 4 * static_cast<std::size_t>(kMoverCylinderSides);
}

std::size_t moverSceneBytes(const std::vector<MoverSpec>& movers, bool scene_has_uvs) {
  const std::size_t per_triangle = 18 * sizeof(float) + (scene_has_uvs ? 6 * sizeof(float) : 0) +
                                   2 * sizeof(std::uint32_t) + 1;  // positions, normals, uvs, ids, one_sided
  std::size_t bytes = 0;
  for (const MoverSpec& m : movers) {
    const std::size_t keys = segmentCount(m) + 1;  // Position: one a vertex; Orientation: two a segment (+1)
    bytes += moverTriangles(m) * per_triangle + sizeof(Material) + sizeof(SceneObject) + sizeof(AnimClock) +
             2 * sizeof(AnimCurve) + 2 * sizeof(AnimRoute) + sizeof(AnimNode) + sizeof(int);
    bytes += keys * 4 * sizeof(float) + (2 * keys) * 5 * sizeof(float);
  }
  return bytes;
}

namespace {

/// The triangles of the shape in the mover's own frame (x along its length, y up from the floor,
/// z across), counter-clockwise seen from outside: positions and normals, 9 floats a triangle each.
void shapeTriangles(const MoverSpec& m, std::vector<double>& pos, std::vector<double>& nrm) {
  auto vertex = [&](double x, double y, double z, double nx, double ny, double nz) {
    pos.insert(pos.end(), {x, y, z});
    nrm.insert(nrm.end(), {nx, ny, nz});
  };
  if (m.shape == MoverSpec::Shape::Box) {
    const double x0 = -m.size_m[0] / 2, x1 = m.size_m[0] / 2, y0 = 0, y1 = m.size_m[1];
    const double z0 = -m.size_m[2] / 2, z1 = m.size_m[2] / 2;
    const double c[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                            {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
    const double normals[6][3] = {{0, 0, -1}, {0, 0, 1}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}};
    for (int f = 0; f < 6; ++f)
      for (int tri = 0; tri < 2; ++tri)
        for (int v : {faces[f][0], faces[f][tri ? 2 : 1], faces[f][tri ? 3 : 2]})
          vertex(c[v][0], c[v][1], c[v][2], normals[f][0], normals[f][1], normals[f][2]);
    return;
  }
  const double r = m.size_m[0], h = m.size_m[1];
  const double kTwoPi = 6.283185307179586;
  for (int k = 0; k < kMoverCylinderSides; ++k) {
    const double a0 = kTwoPi * k / kMoverCylinderSides, a1 = kTwoPi * (k + 1) / kMoverCylinderSides;
    // Going round counter-clockwise seen from above (+y): x = r cos a, z = -r sin a.
    const double cx0 = std::cos(a0), sz0 = -std::sin(a0), cx1 = std::cos(a1), sz1 = -std::sin(a1);
    // The side: outward normals (smooth), two triangles.
    vertex(r * cx0, 0, r * sz0, cx0, 0, sz0), vertex(r * cx1, 0, r * sz1, cx1, 0, sz1), vertex(r * cx1, h, r * sz1, cx1, 0, sz1);
    vertex(r * cx0, 0, r * sz0, cx0, 0, sz0), vertex(r * cx1, h, r * sz1, cx1, 0, sz1), vertex(r * cx0, h, r * sz0, cx0, 0, sz0);
    // The caps: the top seen from above, the bottom from below.
    vertex(0, h, 0, 0, 1, 0), vertex(r * cx0, h, r * sz0, 0, 1, 0), vertex(r * cx1, h, r * sz1, 0, 1, 0);
    vertex(0, 0, 0, 0, -1, 0), vertex(r * cx1, 0, r * sz1, 0, -1, 0), vertex(r * cx0, 0, r * sz0, 0, -1, 0);
  }
}

/// The scene's triangle arrays grown once for `triangles` more (no doubling of a large model's).
void reserveTriangles(Scene& s, std::size_t triangles) {
  const std::size_t n = s.triangleCount() + triangles;
  s.positions.reserve(9 * n), s.normals.reserve(9 * n);
  if (s.has_uvs) s.uvs.reserve(6 * n);
  s.object_ids.reserve(n), s.material_ids.reserve(n);
  if (!s.one_sided.empty() || s.triangleCount() == 0) s.one_sided.reserve(n);
}

/// The mover's rest triangles into the scene: the shape turned by heading0 about +y and moved to
/// (x0, floor_y, z0), as object `object` with material `material`.
void appendRestTriangles(const MoverSpec& m, double floor_y_m, std::uint32_t object, std::uint32_t material, Scene& s) {
  std::vector<double> pos, nrm;
  shapeTriangles(m, pos, nrm);
  const MoverPose rest = restPose(m);
  const double c = std::cos(rest.heading_rad), sn = std::sin(rest.heading_rad);
  const bool one_sided = !s.one_sided.empty() || s.triangleCount() == 0;
  for (std::size_t v = 0; v < pos.size() / 3; ++v) {
    const double* p = &pos[3 * v];
    const double* n = &nrm[3 * v];
    // Rotation about +y by the heading: x' = c x + s z, z' = -s x + c z (local +x to the heading).
    s.positions.push_back(static_cast<float>(rest.x_m + c * p[0] + sn * p[2]));
    s.positions.push_back(static_cast<float>(floor_y_m + p[1]));
    s.positions.push_back(static_cast<float>(rest.z_m - sn * p[0] + c * p[2]));
    s.normals.push_back(static_cast<float>(c * n[0] + sn * n[2]));
    s.normals.push_back(static_cast<float>(n[1]));
    s.normals.push_back(static_cast<float>(-sn * n[0] + c * n[2]));
    if (s.has_uvs) s.uvs.push_back(0), s.uvs.push_back(0);
    if (v % 3 == 2) {
      s.object_ids.push_back(object);
      s.material_ids.push_back(material);
      if (one_sided) s.one_sided.push_back(1);
    }
  }
}

/// The mover's clock, curves, routes and node appended to `a`; the node's index.
int appendAnimation(const MoverSpec& m, double floor_y_m, AnimationSet& a) {
  const std::size_t segments = segmentCount(m);
  double lo_x = m.path_xz_m[0].first, hi_x = lo_x, lo_z = m.path_xz_m[0].second, hi_z = lo_z;
  for (const auto& [x, z] : m.path_xz_m) lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_z = std::min(lo_z, z), hi_z = std::max(hi_z, z);
  // The node's static matrix carries the path's centre in double: the float values are relative.
  const double cx = 0.5 * (lo_x + hi_x), cz = 0.5 * (lo_z + hi_z);
  const double length_m = pathLength(m);

  AnimClock clock;
  clock.cycle_s = length_m / m.speed_mps, clock.start_s = m.start_s, clock.stop_s = m.start_s;  // no stop
  clock.loop = m.loop, clock.name = "mover " + m.label;
  a.clocks.push_back(clock);
  const int clock_index = static_cast<int>(a.clocks.size() - 1);

  // Keys at the vertices by arc length: vertex k at (arc length to it) / length, the last at 1.
  std::vector<float> fraction(segments + 1);
  double s_m = 0;
  fraction[0] = 0;
  for (std::size_t i = 0; i < segments; ++i) {
    s_m += segmentLength(m, i);
    fraction[i + 1] = i + 1 == segments ? 1.0f : static_cast<float>(s_m / length_m);
  }
  AnimCurve position;
  position.kind = CurveKind::Position, position.clock = clock_index, position.width = 3;
  position.key_first = static_cast<std::uint32_t>(a.keys.size()), position.value_first = static_cast<std::uint32_t>(a.values.size());
  position.key_count = static_cast<std::uint32_t>(segments + 1), position.name = "mover " + m.label + " position";
  for (std::size_t k = 0; k <= segments; ++k) {
    const auto& p = m.path_xz_m[k % m.path_xz_m.size()];
    a.keys.push_back(fraction[k]);
    a.values.insert(a.values.end(), {static_cast<float>(p.first - cx), 0.0f, static_cast<float>(p.second - cz)});
  }
  // Heading: constant along each segment, a jump (two equal keys) at each vertex; a loop's
  // last key faces along the first segment again (fraction 1 is back at the first point).
  AnimCurve heading;
  heading.kind = CurveKind::Orientation, heading.clock = clock_index, heading.width = 4;
  heading.key_first = static_cast<std::uint32_t>(a.keys.size()), heading.value_first = static_cast<std::uint32_t>(a.values.size());
  heading.name = "mover " + m.label + " heading";
  auto headingKey = [&](float f, double theta) {
    a.keys.push_back(f);
    a.values.insert(a.values.end(), {0.0f, 1.0f, 0.0f, static_cast<float>(theta)});
  };
  for (std::size_t i = 0; i < segments; ++i) headingKey(fraction[i], segmentHeading(m, i)), headingKey(fraction[i + 1], segmentHeading(m, i));
  if (m.loop) headingKey(1.0f, segmentHeading(m, 0));
  heading.key_count = static_cast<std::uint32_t>(a.keys.size() - heading.key_first);
  a.curves.push_back(position);
  a.curves.push_back(heading);
  const int curve_position = static_cast<int>(a.curves.size() - 2);

  AnimNode node;
  node.above.m[12] = cx, node.above.m[13] = floor_y_m, node.above.m[14] = cz;
  node.translation[0] = m.path_xz_m[0].first - cx, node.translation[1] = 0, node.translation[2] = m.path_xz_m[0].second - cz;
  node.rotation[0] = 0, node.rotation[1] = 1, node.rotation[2] = 0, node.rotation[3] = segmentHeading(m, 0);
  node.name = m.label;
  a.nodes.push_back(node);
  const int node_index = static_cast<int>(a.nodes.size() - 1);
  a.routes.push_back({curve_position, AnimField::Translation, node_index});
  a.routes.push_back({curve_position + 1, AnimField::Rotation, node_index});
  return node_index;
}

}  // namespace

void addMoversToScene(const std::vector<MoverSpec>& movers, double floor_y_m, Scene& scene) {
  if (movers.empty()) return;
  std::size_t triangles = 0;
  for (const MoverSpec& m : movers) triangles += moverTriangles(m);
  reserveTriangles(scene, triangles);
  AnimationSet& a = scene.animation;
  // One entry per object: the model's objects that do not move (or its own nodes) as they were.
  if (a.object_node.size() < scene.objects.size()) a.object_node.resize(scene.objects.size(), -1);
  for (const MoverSpec& m : movers) {
    if (segmentCount(m) == 0 || !(m.speed_mps > 0)) continue;  // not as the reader leaves a mover
    Material material;
    material.diffuse = {static_cast<float>(m.colour[0]), static_cast<float>(m.colour[1]), static_cast<float>(m.colour[2])};
    material.specular = {0.1f, 0.1f, 0.1f};
    scene.materials.push_back(material);
    scene.objects.push_back({m.label});
    const auto object = static_cast<std::uint32_t>(scene.objects.size() - 1);
    appendRestTriangles(m, floor_y_m, object, static_cast<std::uint32_t>(scene.materials.size() - 1), scene);
    a.object_node.push_back(appendAnimation(m, floor_y_m, a));
  }
}

double moverReach_m(const MoverSpec& m) {
  if (m.shape == MoverSpec::Shape::Cylinder) return m.size_m[0];
  return std::hypot(0.5 * m.size_m[0], 0.5 * m.size_m[2]);
}

}  // namespace tourgen
