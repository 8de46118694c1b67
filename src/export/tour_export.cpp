#include "tourgen/base/json_text.h"
#include "tourgen/export/tour_export.h"
#include "tourgen/base/xml_text.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tourgen/base/safe_write.h"
#include "tourgen/base/units.h"

namespace tourgen {
namespace {

Eigen::Quaterniond toEigen(const std::array<double, 4>& q) { return {q[0], q[1], q[2], q[3]}; }
std::array<double, 4> fromEigen(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// Angle between two orientations [rad].
double angleBetween(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return toEigen(a).angularDistance(toEigen(b));
}

Keyframe lerpKey(const Keyframe& a, const Keyframe& b, double t) {
  Keyframe k;
  const double f = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
  k.t_s = t;
  for (int i = 0; i < 3; ++i) k.position[i] = a.position[i] + f * (b.position[i] - a.position[i]);
  // Eigen's slerp takes the shorter arc, as VRML97's OrientationInterpolator does.
  k.q = fromEigen(toEigen(a.q).slerp(f, toEigen(b.q)).normalized());
  return k;
}

/// Numbers in the files: 7 significant digits (keys, angles, axes).
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", std::fabs(v) < 5e-8 ? 0.0 : v);
  return b;
}
/// Positions to 0.1 mm.
std::string vec3(const std::array<double, 3>& v) {
  char b[96];
  auto c = [](double x) { return std::fabs(x) < 5e-5 ? 0.0 : x; };
  std::snprintf(b, sizeof b, "%.4f %.4f %.4f", c(v[0]), c(v[1]), c(v[2]));
  return b;
}
/// A colour to 4 significant digits (0.2, not 0.2000: the model's own float).
std::string rgb(const std::array<double, 3>& v) {
  char b[96];
  std::snprintf(b, sizeof b, "%.4g %.4g %.4g", v[0], v[1], v[2]);
  return b;
}
std::string rot(const std::array<double, 4>& q) {
  const std::array<double, 4> r = axisAngle(q);
  return num(r[0]) + " " + num(r[1]) + " " + num(r[2]) + " " + num(r[3]);
}

/// "key [...] keyValue [...]" parts, as lists of numbers separated for VRML or X3D.
struct Lists {
  std::string keys, positions, rotations;
};
Lists lists(const std::vector<Keyframe>& keys, double duration, const char* sep) {
  Lists l;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string s = k ? sep : "";
    l.keys += s + num(duration > 0 ? keys[k].t_s / duration : 0.0);
    l.positions += s + vec3(keys[k].position);
    l.rotations += s + rot(keys[k].q);
  }
  return l;
}

std::string header(const TourExport& e, const char* open, const char* close) {
  char b[1024];
  std::snprintf(b, sizeof b,
                "%s %s: the guided tour, written by tourgen. The tour Viewpoint (bound first) and the\n"
                "guide are animated by one TimeSensor of %.2f s (loop). Keyframes are decimated from the\n"
                "planner's steps with bounded error: at every step the interpolated camera and guide are\n"
                "within %.0f cm of the plan and their orientation within %.2f deg (camera: %zu steps -> %zu keys,\n"
                "guide: %zu -> %zu). Orientation keys are less than 180 deg apart. %s\n",
                open, e.title.c_str(), e.duration_s, 100 * e.tol.position_m, degrees(e.tol.angle_rad),
                e.camera_steps, e.camera.size(), e.guide_steps, e.guide.size(), close);
  return b;
}

/// "" when every key of the camera, the guide and the stops' views is finite, else the
/// internal error naming the first that is not (a pose no planner made: never "nan" in a file).
std::string nonFiniteKey(const TourExport& e) {
  auto finite = [](const Keyframe& k) {
    for (const double x : k.position)
      if (!std::isfinite(x)) return false;
    for (const double x : k.q)
      if (!std::isfinite(x)) return false;
    return std::isfinite(k.t_s);
  };
  for (const auto& [keys, what] : {std::pair{&e.camera, "camera"}, std::pair{&e.guide, "guide"}})
    for (std::size_t k = 0; k < keys->size(); ++k)
      if (!finite((*keys)[k]))
        return "internal error: the " + std::string(what) + "'s key " + std::to_string(k) + " at t = " +
               num((*keys)[k].t_s) + " s is not a number (a pose no planner made)";
  for (const TourStopView& s : e.stops)
    if (!finite(s.pose)) return "internal error: the view of stop \"" + s.label + "\" is not a number";
  return "";
}

/// The text made in `f` into `path`, through a unique temporary renamed over it
/// (safe_write.h): a link planted at `path` is replaced, never followed.
bool finish(std::ostringstream& f, const std::string& path, std::string& why) {
  if (!f) {
    why = "cannot write " + path;
    return false;
  }
  return writeFileAtomically(path, f.str(), why);
}

}  // namespace

std::string urlOfPath(const std::string& path) {
  std::string encoded;
  for (const unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/' || c == ':') {
      encoded += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      encoded += hex;
    }
  }
  return encoded;
}

namespace {


/// A VRML string literal: quotes and backslashes escaped.
std::string vrmlString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

/// The model's triangles, one shape per material: VRML97 (x3d = false) or X3D XML.
/// The scene's triangles as one IndexedFaceSet per material: those of `only` when given, else
/// every triangle `skip` does not mark (all when it is empty).
void writeEmbedded(std::ostream& f, const Scene& scene, bool x3d, const std::vector<uint32_t>* only = nullptr,
                   const std::vector<uint8_t>& skip = {}) {
  std::vector<std::vector<uint32_t>> by_material(std::max<std::size_t>(1, scene.materials.size()));
  const auto add = [&](std::size_t t) {
    by_material[std::min<std::size_t>(scene.material_ids[t], by_material.size() - 1)].push_back(static_cast<uint32_t>(t));
  };
  if (only) {
    for (const uint32_t t : *only) add(t);
  } else {
    for (std::size_t t = 0; t < scene.triangleCount(); ++t)
      if (skip.empty() || !skip[t]) add(t);
  }
  char b[160];
  for (std::size_t m = 0; m < by_material.size(); ++m) {
    if (by_material[m].empty()) continue;
    const Material mat = m < scene.materials.size() ? scene.materials[m] : Material{};
    std::string points, normals, index, uv;
    for (std::size_t k = 0; k < by_material[m].size(); ++k) {
      const uint32_t t = by_material[m][k];
      for (int v = 0; v < 3; ++v) {
        const float* p = &scene.positions[9 * t + 3 * v];
        const float* n = &scene.normals[9 * t + 3 * v];
        std::snprintf(b, sizeof b, "%.4f %.4f %.4f ", p[0], p[1], p[2]);
        points += b;
        std::snprintf(b, sizeof b, "%.4f %.4f %.4f ", n[0], n[1], n[2]);
        normals += b;
        if (scene.has_uvs) {
          std::snprintf(b, sizeof b, "%.5f %.5f ", scene.uvs[6 * t + 2 * v], scene.uvs[6 * t + 2 * v + 1]);
          uv += b;
        }
      }
      std::snprintf(b, sizeof b, "%zu %zu %zu -1 ", 3 * k, 3 * k + 1, 3 * k + 2);
      index += b;
    }
    const bool textured = scene.has_uvs && !mat.texture_file.empty() && mat.texture_file[0] != '*';
    const std::string colours = "diffuseColor" + std::string(x3d ? "=\"" : " ") + vec3({mat.diffuse.x, mat.diffuse.y, mat.diffuse.z}) +
                                (x3d ? "\" specularColor=\"" : " specularColor ") + vec3({mat.specular.x, mat.specular.y, mat.specular.z}) +
                                (x3d ? "\" emissiveColor=\"" : " emissiveColor ") + vec3({mat.emissive.x, mat.emissive.y, mat.emissive.z}) +
                                (x3d ? "\" shininess=\"" : " shininess ") + num(mat.shininess) +
                                (x3d ? "\" transparency=\"" : " transparency ") + num(mat.transparency) +
                                (x3d ? "\" ambientIntensity=\"" : " ambientIntensity ") + num(mat.ambient_intensity) + (x3d ? "\"" : "");
    if (!x3d) {
      f << "Shape { appearance Appearance { material Material { " << colours << " }";
      if (textured) f << " texture ImageTexture { url " << vrmlString(urlOfPath(mat.texture_file)) << " }";
      f << " } geometry IndexedFaceSet { solid FALSE coord Coordinate { point [ " << points << "] } normal Normal { vector [ "
        << normals << "] }";
      if (textured) f << " texCoord TextureCoordinate { point [ " << uv << "] }";
      f << " coordIndex [ " << index << "] } }\n";
    } else {
      f << "<Shape><Appearance><Material " << colours << "/>";
      if (textured) f << "<ImageTexture url='\"" << xmlEscape(urlOfPath(mat.texture_file)) << "\"'/>";
      f << "</Appearance><IndexedFaceSet solid=\"false\" coordIndex=\"" << index << "\"><Coordinate point=\"" << points
        << "\"/><Normal vector=\"" << normals << "\"/>";
      if (textured) f << "<TextureCoordinate point=\"" << uv << "\"/>";
      f << "</IndexedFaceSet></Shape>\n";
    }
  }
}

/// The moving parts (TourExport::moving_parts): each a DEF'd Transform (Part1, Part2, ...)
/// holding its shapes, two interpolators keyed on the tour clock's fraction, and their ROUTEs.
void writeMovingParts(std::ostream& f, const TourExport& e, bool x3d) {
  const std::string sep = x3d ? " " : ", ";
  for (std::size_t i = 0; i < e.moving_parts.size(); ++i) {
    const TourMovingPart& p = e.moving_parts[i];
    const std::string def = "Part" + std::to_string(i + 1);
    const Lists l = lists(p.keys, e.duration_s, sep.c_str());
    const Keyframe k0 = p.keys.empty() ? Keyframe{} : p.keys.front();
    const std::string colour = rgb(p.rgb);
    char shape[256];
    if (p.cylinder)
      std::snprintf(shape, sizeof shape, x3d ? "<Cylinder radius=\"%s\" height=\"%s\"/>" : "Cylinder { radius %s height %s }",
                    num(p.size_m[0]).c_str(), num(p.size_m[1]).c_str());
    else
      std::snprintf(shape, sizeof shape, x3d ? "<Box size=\"%s %s %s\"/>" : "Box { size %s %s %s }", num(p.size_m[0]).c_str(),
                    num(p.size_m[1]).c_str(), num(p.size_m[2]).c_str());
    if (!x3d) {
      f << "# " << (p.mover ? "world.movers " : "the model's moving part ") << vrmlString(p.name) << "\n";
      f << "DEF " << def << " Transform { translation " << vec3(k0.position) << " rotation " << rot(k0.q) << " children [\n";
      if (p.mover)
        f << "  Shape { appearance Appearance { material Material { diffuseColor " << colour << " } } geometry " << shape << " }\n";
      else
        writeEmbedded(f, *e.embed, false, &p.triangles);
      f << "] }\n";
      f << "DEF " << def << "Move PositionInterpolator { key [ " << l.keys << " ] keyValue [ " << l.positions << " ] }\n";
      f << "DEF " << def << "Turn OrientationInterpolator { key [ " << l.keys << " ] keyValue [ " << l.rotations << " ] }\n";
      f << "ROUTE TourClock.fraction_changed TO " << def << "Move.set_fraction\n"
        << "ROUTE TourClock.fraction_changed TO " << def << "Turn.set_fraction\n"
        << "ROUTE " << def << "Move.value_changed TO " << def << ".set_translation\n"
        << "ROUTE " << def << "Turn.value_changed TO " << def << ".set_rotation\n";
    } else {
      f << "<!-- " << (p.mover ? "world.movers " : "the model's moving part ") << xmlEscape(p.name) << " -->\n";
      f << "<Transform DEF=\"" << def << "\" translation=\"" << vec3(k0.position) << "\" rotation=\"" << rot(k0.q) << "\">\n";
      if (p.mover)
        f << "  <Shape><Appearance><Material diffuseColor=\"" << colour << "\"/></Appearance>" << shape << "</Shape>\n";
      else
        writeEmbedded(f, *e.embed, true, &p.triangles);
      f << "</Transform>\n";
      f << "<PositionInterpolator DEF=\"" << def << "Move\" key=\"" << l.keys << "\" keyValue=\"" << l.positions << "\"/>\n";
      f << "<OrientationInterpolator DEF=\"" << def << "Turn\" key=\"" << l.keys << "\" keyValue=\"" << l.rotations << "\"/>\n";
      const char* routes[][4] = {{"TourClock", "fraction_changed", "Move", "set_fraction"},
                                 {"TourClock", "fraction_changed", "Turn", "set_fraction"},
                                 {"Move", "value_changed", "", "set_translation"},
                                 {"Turn", "value_changed", "", "set_rotation"}};
      for (int r = 0; r < 4; ++r) {
        const std::string from = r < 2 ? std::string(routes[r][0]) : def + routes[r][0];
        const std::string to = r < 2 ? def + routes[r][2] : def;
        f << "<ROUTE fromNode=\"" << from << "\" fromField=\"" << routes[r][1] << "\" toNode=\"" << to << "\" toField=\""
          << routes[r][3] << "\"/>\n";
      }
    }
  }
}

/// Per triangle of the embedded scene: 1 when a moving part draws it (not the still shapes).
std::vector<uint8_t> movingTriangles(const TourExport& e) {
  std::vector<uint8_t> skip;
  if (!e.embed) return skip;
  for (const TourMovingPart& p : e.moving_parts)
    for (const uint32_t t : p.triangles) {
      if (skip.empty()) skip.assign(e.embed->triangleCount(), 0);
      if (t < skip.size()) skip[t] = 1;
    }
  return skip;
}

}  // namespace

Keyframe rigidKeyframe(double t_s, const double m[16]) {
  Eigen::Matrix3d a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a(r, c) = m[c * 4 + r];
  // The nearest rotation (polar decomposition by SVD), so a scaled part still turns right.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  if (rotation.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    rotation = u * svd.matrixV().transpose();
  }
  Keyframe k;
  k.t_s = t_s;
  k.position = {m[12], m[13], m[14]};
  k.q = fromEigen(Eigen::Quaterniond(rotation).normalized());
  return k;
}

std::array<double, 4> lookRotation(const std::array<double, 3>& eye, const std::array<double, 3>& look) {
  Eigen::Vector3d f(look[0] - eye[0], look[1] - eye[1], look[2] - eye[2]);
  if (f.norm() < 1e-12) return {1, 0, 0, 0};
  f.normalize();
  // Yaw about +Y takes -Z to the heading, pitch about +X lifts it: R = Ry(yaw) Rx(pitch).
  const double yaw = std::atan2(-f.x(), -f.z()), pitch = std::asin(std::clamp(f.y(), -1.0, 1.0));
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX());
  return fromEigen(q.normalized());
}

std::array<double, 4> yawRotation(double yaw) {
  return fromEigen(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())));
}

std::array<double, 4> axisAngle(const std::array<double, 4>& q) {
  const Eigen::AngleAxisd aa(toEigen(q).normalized());
  if (std::fabs(aa.angle()) < 1e-12) return {0, 0, 1, 0};
  return {aa.axis().x(), aa.axis().y(), aa.axis().z(), aa.angle()};
}

Keyframe interpolateKeyframes(const std::vector<Keyframe>& keys, double t) {
  if (keys.empty()) return {};
  if (t <= keys.front().t_s) return keys.front();
  if (t >= keys.back().t_s) return keys.back();
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double v, const Keyframe& k) { return v < k.t_s; });
  return lerpKey(*(it - 1), *it, t);
}

std::vector<Keyframe> decimateKeyframes(const std::vector<Keyframe>& input, const KeyframeTolerance& stated) {
  // 95 % of the stated bounds: the files' rounding (0.1 mm, 7 digits) must not take an
  // interpolated pose past them.
  KeyframeTolerance tol = stated;
  tol.position_m *= 0.95, tol.angle_rad *= 0.95;
  std::vector<Keyframe> steps = input;
  // Neighbouring quaternions on the same hemisphere: the path never flips sign.
  for (std::size_t k = 1; k < steps.size(); ++k)
    if (toEigen(steps[k].q).dot(toEigen(steps[k - 1].q)) < 0)
      for (double& c : steps[k].q) c = -c;
  std::vector<Keyframe> keys;
  if (steps.empty()) return keys;
  keys.push_back(steps[0]);
  constexpr std::size_t kWindow = 150;  // steps a key may span at most (bounds the work)
  std::size_t i = 0;
  while (i + 1 < steps.size()) {
    std::size_t best = i + 1;
    for (std::size_t j = i + 2; j < steps.size() && j <= i + kWindow; ++j) {
      if (angleBetween(steps[i].q, steps[j].q) > tol.max_key_angle_rad) break;
      bool ok = true;
      for (std::size_t k = i + 1; k < j && ok; ++k) {
        const Keyframe e = lerpKey(steps[i], steps[j], steps[k].t_s);
        const double dx = e.position[0] - steps[k].position[0], dy = e.position[1] - steps[k].position[1],
                     dz = e.position[2] - steps[k].position[2];
        ok = dx * dx + dy * dy + dz * dz <= tol.position_m * tol.position_m && angleBetween(e.q, steps[k].q) <= tol.angle_rad;
      }
      if (!ok) break;
      best = j;
    }
    keys.push_back(steps[best]);
    i = best;
  }
  return keys;
}

TourExport makeTourExport(const std::vector<TourPoseSample>& samples, const std::vector<std::string>& labels,
                          const std::vector<double>& stop_times, double fov, const std::string& model_url,
                          const std::string& title, const KeyframeTolerance& tol) {
  TourExport e;
  e.title = title, e.model_url = model_url, e.field_of_view_rad = fov, e.tol = tol;
  std::vector<Keyframe> cam, guide;
  for (const TourPoseSample& s : samples) {
    cam.push_back({s.t_s, s.camera, lookRotation(s.camera, s.look)});
    guide.push_back({s.t_s, s.guide, yawRotation(s.guide_yaw_rad)});
  }
  e.duration_s = samples.empty() ? 0 : samples.back().t_s - samples.front().t_s;
  e.camera_steps = cam.size(), e.guide_steps = guide.size();
  e.camera = decimateKeyframes(cam, tol);
  e.guide = decimateKeyframes(guide, tol);
  for (std::size_t k = 0; k < labels.size() && k < stop_times.size(); ++k) {
    TourStopView v;
    v.label = labels[k], v.t_s = stop_times[k];
    // The planned camera at that time (the nearest step).
    std::size_t best = 0;
    for (std::size_t q = 0; q < cam.size(); ++q)
      if (std::fabs(cam[q].t_s - v.t_s) < std::fabs(cam[best].t_s - v.t_s)) best = q;
    if (!cam.empty()) v.pose = cam[best];
    e.stops.push_back(v);
  }
  return e;
}

bool writeTourVrml(const TourExport& e, const std::string& path, std::string& why) {
  if (const std::string bad = nonFiniteKey(e); !bad.empty()) return why = bad, false;  // no file
  std::ostringstream f;
  const Lists c = lists(e.camera, e.duration_s, ", "), g = lists(e.guide, e.duration_s, ", ");
  std::string h = header(e, "#", "");
  for (std::size_t p = 0; (p = h.find('\n', p)) != std::string::npos && p + 1 < h.size(); ++p) h.insert(p + 1, "# ");
  f << "#VRML V2.0 utf8\n" << h;
  f << "WorldInfo { title " << vrmlString(e.title) << " info [ \"written by tourgen\" ] }\n";
  f << "NavigationInfo { type [ \"EXAMINE\", \"ANY\" ] headlight " << (e.headlight == 0 ? "FALSE" : "TRUE") << " }\n";
  if (e.has_background) f << "Background { skyColor [ " << rgb(e.background_rgb) << " ] }\n";
  const Keyframe start = e.camera.empty() ? Keyframe{} : e.camera.front();
  f << "DEF TourCamera Viewpoint { description \"Tour\" fieldOfView " << num(e.field_of_view_rad) << " position "
    << vec3(start.position) << " orientation " << rot(start.q) << " jump TRUE }\n";
  for (std::size_t k = 0; k < e.stops.size(); ++k)
    f << "DEF Stop" << k + 1 << " Viewpoint { description " << vrmlString("Stop " + std::to_string(k + 1) + ": " + e.stops[k].label)
      << " fieldOfView " << num(e.field_of_view_rad) << " position " << vec3(e.stops[k].pose.position) << " orientation "
      << rot(e.stops[k].pose.q) << " }\n";
  f << "DEF TourClock TimeSensor { cycleInterval " << num(std::max(e.duration_s, 0.001)) << " loop TRUE startTime 0 }\n";
  f << "DEF CameraPath PositionInterpolator { key [ " << c.keys << " ] keyValue [ " << c.positions << " ] }\n";
  f << "DEF CameraTurn OrientationInterpolator { key [ " << c.keys << " ] keyValue [ " << c.rotations << " ] }\n";
  f << "DEF GuidePath PositionInterpolator { key [ " << g.keys << " ] keyValue [ " << g.positions << " ] }\n";
  f << "DEF GuideTurn OrientationInterpolator { key [ " << g.keys << " ] keyValue [ " << g.rotations << " ] }\n";
  // The guide: legs, a high-visibility vest, a head, and a nose towards its facing (+X).
  const Keyframe gs = e.guide.empty() ? Keyframe{} : e.guide.front();
  f << "DEF Guide Transform { translation " << vec3(gs.position) << " rotation " << rot(gs.q) << " children [\n"
    << "  Transform { translation 0 0.45 0 children Shape { appearance Appearance { material Material { diffuseColor 0.04 0.05 0.08 } } geometry Cylinder { radius 0.13 height 0.9 } } }\n"
    << "  Transform { translation 0 1.2 0 children Shape { appearance Appearance { material Material { diffuseColor 1 0.52 0.02 } } geometry Cylinder { radius 0.19 height 0.62 } } }\n"
    << "  Transform { translation 0 1.63 0 children Shape { appearance Appearance { material Material { diffuseColor 0.6 0.33 0.21 } } geometry Sphere { radius 0.12 } } }\n"
    << "  Transform { translation 0.13 1.63 0 rotation 0 0 1 -1.5708 children Shape { appearance Appearance { material Material { diffuseColor 0.6 0.33 0.21 } } geometry Cone { bottomRadius 0.03 height 0.06 } } }\n"
    << "] }\n";
  if (e.embed) writeEmbedded(f, *e.embed, false, nullptr, movingTriangles(e));
  else f << "Inline { url [ " << vrmlString(e.model_url) << " ] }\n";
  writeMovingParts(f, e, false);
  f << "ROUTE TourClock.fraction_changed TO CameraPath.set_fraction\n"
    << "ROUTE TourClock.fraction_changed TO CameraTurn.set_fraction\n"
    << "ROUTE TourClock.fraction_changed TO GuidePath.set_fraction\n"
    << "ROUTE TourClock.fraction_changed TO GuideTurn.set_fraction\n"
    << "ROUTE CameraPath.value_changed TO TourCamera.set_position\n"
    << "ROUTE CameraTurn.value_changed TO TourCamera.set_orientation\n"
    << "ROUTE GuidePath.value_changed TO Guide.set_translation\n"
    << "ROUTE GuideTurn.value_changed TO Guide.set_rotation\n";
  return finish(f, path, why);
}

bool writeTourX3d(const TourExport& e, const std::string& path, std::string& why) {
  if (const std::string bad = nonFiniteKey(e); !bad.empty()) return why = bad, false;  // no file
  std::ostringstream f;
  const Lists c = lists(e.camera, e.duration_s, " "), g = lists(e.guide, e.duration_s, " ");
  const Lists cr = lists(e.camera, e.duration_s, ", "), gr = lists(e.guide, e.duration_s, ", ");
  const Keyframe start = e.camera.empty() ? Keyframe{} : e.camera.front();
  const Keyframe gs = e.guide.empty() ? Keyframe{} : e.guide.front();
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!DOCTYPE X3D PUBLIC \"ISO//Web3D//DTD X3D 3.3//EN\" \"http://www.web3d.org/specifications/x3d-3.3.dtd\">\n"
    << "<!--\n" << xmlEscape(header(e, "", "")) << "-->\n"
    << "<X3D profile=\"Immersive\" version=\"3.3\" xmlns:xsd=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsd:noNamespaceSchemaLocation=\"http://www.web3d.org/specifications/x3d-3.3.xsd\">\n"
    << "<head><meta name=\"title\" content=\"" << xmlEscape(e.title) << "\"/><meta name=\"generator\" content=\"tourgen\"/></head>\n"
    << "<Scene>\n"
    << "<NavigationInfo type='\"EXAMINE\" \"ANY\"' headlight=\"" << (e.headlight == 0 ? "false" : "true") << "\"/>\n"
    << (e.has_background ? "<Background skyColor=\"" + rgb(e.background_rgb) + "\"/>\n" : std::string())
    << "<Viewpoint DEF=\"TourCamera\" description=\"Tour\" fieldOfView=\"" << num(e.field_of_view_rad) << "\" position=\""
    << vec3(start.position) << "\" orientation=\"" << rot(start.q) << "\"/>\n";
  for (std::size_t k = 0; k < e.stops.size(); ++k)
    f << "<Viewpoint DEF=\"Stop" << k + 1 << "\" description=\""
      << xmlEscape("Stop " + std::to_string(k + 1) + ": " + e.stops[k].label) << "\" fieldOfView=\""
      << num(e.field_of_view_rad) << "\" position=\"" << vec3(e.stops[k].pose.position) << "\" orientation=\""
      << rot(e.stops[k].pose.q) << "\"/>\n";
  f << "<TimeSensor DEF=\"TourClock\" cycleInterval=\"" << num(std::max(e.duration_s, 0.001)) << "\" loop=\"true\" startTime=\"0\"/>\n"
    << "<PositionInterpolator DEF=\"CameraPath\" key=\"" << c.keys << "\" keyValue=\"" << cr.positions << "\"/>\n"
    << "<OrientationInterpolator DEF=\"CameraTurn\" key=\"" << c.keys << "\" keyValue=\"" << cr.rotations << "\"/>\n"
    << "<PositionInterpolator DEF=\"GuidePath\" key=\"" << g.keys << "\" keyValue=\"" << gr.positions << "\"/>\n"
    << "<OrientationInterpolator DEF=\"GuideTurn\" key=\"" << g.keys << "\" keyValue=\"" << gr.rotations << "\"/>\n"
    << "<Transform DEF=\"Guide\" translation=\"" << vec3(gs.position) << "\" rotation=\"" << rot(gs.q) << "\">\n"
    << "  <Transform translation=\"0 0.45 0\"><Shape><Appearance><Material diffuseColor=\"0.04 0.05 0.08\"/></Appearance><Cylinder radius=\"0.13\" height=\"0.9\"/></Shape></Transform>\n"
    << "  <Transform translation=\"0 1.2 0\"><Shape><Appearance><Material diffuseColor=\"1 0.52 0.02\"/></Appearance><Cylinder radius=\"0.19\" height=\"0.62\"/></Shape></Transform>\n"
    << "  <Transform translation=\"0 1.63 0\"><Shape><Appearance><Material diffuseColor=\"0.6 0.33 0.21\"/></Appearance><Sphere radius=\"0.12\"/></Shape></Transform>\n"
    << "  <Transform translation=\"0.13 1.63 0\" rotation=\"0 0 1 -1.5708\"><Shape><Appearance><Material diffuseColor=\"0.6 0.33 0.21\"/></Appearance><Cone bottomRadius=\"0.03\" height=\"0.06\"/></Shape></Transform>\n"
    << "</Transform>\n"
    ;
  if (e.embed) writeEmbedded(f, *e.embed, true, nullptr, movingTriangles(e));
  else f << "<Inline url='\"" << xmlEscape(e.model_url) << "\"'/>\n";
  writeMovingParts(f, e, true);
  const char* routes[][4] = {{"TourClock", "fraction_changed", "CameraPath", "set_fraction"},
                             {"TourClock", "fraction_changed", "CameraTurn", "set_fraction"},
                             {"TourClock", "fraction_changed", "GuidePath", "set_fraction"},
                             {"TourClock", "fraction_changed", "GuideTurn", "set_fraction"},
                             {"CameraPath", "value_changed", "TourCamera", "set_position"},
                             {"CameraTurn", "value_changed", "TourCamera", "set_orientation"},
                             {"GuidePath", "value_changed", "Guide", "set_translation"},
                             {"GuideTurn", "value_changed", "Guide", "set_rotation"}};
  for (const auto& r : routes)
    f << "<ROUTE fromNode=\"" << r[0] << "\" fromField=\"" << r[1] << "\" toNode=\"" << r[2] << "\" toField=\"" << r[3] << "\"/>\n";
  f << "</Scene>\n</X3D>\n";
  return finish(f, path, why);
}

bool writeCameraKeyframesJson(const TourExport& e, const std::string& path, std::string& why) {
  if (const std::string bad = nonFiniteKey(e); !bad.empty()) return why = bad, false;  // no file
  nlohmann::json j;
  j["title"] = e.title;
  j["duration_s"] = e.duration_s;
  j["field_of_view_rad"] = e.field_of_view_rad;
  j["frame"] = "world: +Y up, metres; orientation rotates the default view (looking down -Z, +Y up)";
  j["tolerance"] = {{"position_m", e.tol.position_m}, {"angle_deg", degrees(e.tol.angle_rad)}};
  j["planner_steps"] = e.camera_steps;
  j["keyframes"] = nlohmann::json::array();
  for (const Keyframe& k : e.camera) {
    const auto aa = axisAngle(k.q);
    j["keyframes"].push_back({{"t_s", k.t_s},
                              {"position", k.position},
                              {"axis_angle", {aa[0], aa[1], aa[2], aa[3]}},
                              {"quaternion_wxyz", k.q},
                              {"field_of_view_rad", e.field_of_view_rad}});
  }
  j["stops"] = nlohmann::json::array();
  for (const TourStopView& s : e.stops) j["stops"].push_back({{"label", s.label}, {"t_s", s.t_s}, {"position", s.pose.position},
                                                               {"quaternion_wxyz", s.pose.q}});
  std::ostringstream f;
  f << jsonText(j, 1) << "\n";
  return finish(f, path, why);
}

}  // namespace tourgen
