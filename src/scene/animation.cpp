// A model's own animation: matrices, clocks, curves and the stateless pose at a time.
// TimeSensor: VRML97 §6.50 without run-time events (closed form in t). Transform: VRML97 §6.52.
// Orientation keys: slerp of unit quaternions (Shoemake, "Animating rotation with quaternion
// curves", SIGGRAPH 1985) along the shorter arc.
#include "tourgen/scene/animation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tourgen {

Mat4d multiply(const Mat4d& a, const Mat4d& b) {
  Mat4d r;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[k * 4 + row] * b.m[c * 4 + k];
      r.m[c * 4 + row] = s;
    }
  return r;
}

Mat4d affineInverse(const Mat4d& a) {
  // The 3 × 3 part by its adjugate, then the translation: x = A⁻¹ (y − t).
  const double* m = a.m;
  const double c00 = m[5] * m[10] - m[9] * m[6], c01 = m[9] * m[2] - m[1] * m[10], c02 = m[1] * m[6] - m[5] * m[2];
  const double c10 = m[8] * m[6] - m[4] * m[10], c11 = m[0] * m[10] - m[8] * m[2], c12 = m[4] * m[2] - m[0] * m[6];
  const double c20 = m[4] * m[9] - m[8] * m[5], c21 = m[8] * m[1] - m[0] * m[9], c22 = m[0] * m[5] - m[4] * m[1];
  const double det = m[0] * c00 + m[4] * c01 + m[8] * c02;
  Mat4d r;
  if (!(std::fabs(det) > 1e-300) || !std::isfinite(det)) return r;
  const double k = 1.0 / det;
  // Inverse rows are the cofactors' columns: r(row, col) = c(col, row) / det, stored column-major.
  r.m[0] = c00 * k, r.m[1] = c01 * k, r.m[2] = c02 * k;
  r.m[4] = c10 * k, r.m[5] = c11 * k, r.m[6] = c12 * k;
  r.m[8] = c20 * k, r.m[9] = c21 * k, r.m[10] = c22 * k;
  for (int row = 0; row < 3; ++row)
    r.m[12 + row] = -(r.m[row] * m[12] + r.m[4 + row] * m[13] + r.m[8 + row] * m[14]);
  r.m[3] = r.m[7] = r.m[11] = 0, r.m[15] = 1;
  return r;
}


bool routeTakes(AnimField f, CurveKind k) {
  switch (f) {
    case AnimField::Translation:
    case AnimField::Scale:
    case AnimField::Center: return k == CurveKind::Position;
    case AnimField::Rotation:
    case AnimField::ScaleOrientation: return k == CurveKind::Orientation;
    case AnimField::DiffuseColor:
    case AnimField::EmissiveColor:
    case AnimField::SpecularColor: return k == CurveKind::Color;
    case AnimField::Transparency:
    case AnimField::Shininess:
    case AnimField::AmbientIntensity: return k == CurveKind::Scalar;
    case AnimField::WhichChoice: return k == CurveKind::Integer;
  }
  return false;
}

double clockFraction(const AnimClock& c, double t_s) {
  if (!c.enabled || !std::isfinite(t_s) || !(c.cycle_s > 0) || !(t_s >= c.start_s)) return -1;
  const bool stops = c.stop_s > c.start_s;
  const double t = stops ? std::min(t_s, c.stop_s) : t_s;  // frozen from stopTime on
  const double e_s = t - c.start_s;
  if (!c.loop) return e_s >= c.cycle_s ? 1.0 : e_s / c.cycle_s;
  if (e_s == 0) return 0;
  const double r_s = std::fmod(e_s, c.cycle_s);  // exact
  return r_s == 0 ? 1.0 : r_s / c.cycle_s;
}

namespace {

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};

Quat fromAxisAngle(const float* r) {
  const double ax = r[0], ay = r[1], az = r[2];
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  if (!(n > 0)) return {};
  const double h = 0.5 * static_cast<double>(r[3]);
  const double s = std::sin(h) / n;
  return {ax * s, ay * s, az * s, std::cos(h)};
}

constexpr double kHalfTurnTie = 1e-6;

/// Slerp from a to b (shorter arc) at s in [0, 1], into axis-angle out[0..4).
void slerpAxisAngle(const float* ka, const float* kb, double s, float* out) {
  const Quat a = fromAxisAngle(ka);
  Quat b = fromAxisAngle(kb);
  double d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  // q and −q are one rotation: take the nearer. A half turn between the keys (|d| within what a
  // float angle such as 3.14159274 leaves, ~1e-7) is a tie; it goes the way the keys are written,
  // so that (0 1 0 0) → (0 1 0 3.14159) turns about +y both ways in time.
  if (d < -kHalfTurnTie) b = {-b.x, -b.y, -b.z, -b.w}, d = -d;
  double wa = 1 - s, wb = s;
  if (d < 1 - 1e-12) {
    const double omega = std::acos(std::min(d, 1.0));
    const double so = std::sin(omega);
    wa = std::sin((1 - s) * omega) / so, wb = std::sin(s * omega) / so;
  }
  Quat q{wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w};
  const double qn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  q = {q.x / qn, q.y / qn, q.z / qn, q.w / qn};
  const double vn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(vn > 1e-300)) {  // no rotation: keep the first key's axis, angle 0
    out[0] = ka[0], out[1] = ka[1], out[2] = ka[2], out[3] = 0;
    return;
  }
  out[0] = static_cast<float>(q.x / vn), out[1] = static_cast<float>(q.y / vn);
  out[2] = static_cast<float>(q.z / vn);
  out[3] = static_cast<float>(2 * std::atan2(vn, q.w));
}

void normaliseTriples(float* v, std::uint32_t width) {
  for (std::uint32_t i = 0; i + 3 <= width; i += 3) {
    const double n = std::sqrt(double(v[i]) * v[i] + double(v[i + 1]) * v[i + 1] + double(v[i + 2]) * v[i + 2]);
    if (n > 0) v[i] = float(v[i] / n), v[i + 1] = float(v[i + 1] / n), v[i + 2] = float(v[i + 2] / n);
  }
}

}  // namespace

void curveValue(const AnimationSet& a, const AnimCurve& c, double f, float* out) {
  const std::uint32_t n = c.key_count, w = c.width;
  if (n == 0) return;
  const float* keys = a.keys.data() + c.key_first;
  const float* values = a.values.data() + c.value_first;
  // i: the first key > f, so keys[i - 1] <= f < keys[i]; of equal keys the last is keys[i - 1].
  const std::uint32_t i = static_cast<std::uint32_t>(std::upper_bound(keys, keys + n, f,
      [](double x, float k) { return x < static_cast<double>(k); }) - keys);
  const bool step = c.kind == CurveKind::Integer || c.kind == CurveKind::Boolean;
  if (i == 0 || i == n || step) {
    const float* v = values + std::size_t(i == 0 ? 0 : i - 1) * w;
    std::copy(v, v + w, out);
    return;
  }
  const double k0 = keys[i - 1], k1 = keys[i];
  const double s = (f - k0) / (k1 - k0);  // k1 > k0: keys[i] > f >= keys[i - 1]
  const float* v0 = values + std::size_t(i - 1) * w;
  const float* v1 = v0 + w;
  if (c.kind == CurveKind::Orientation) {
    slerpAxisAngle(v0, v1, s, out);
    return;
  }
  for (std::uint32_t j = 0; j < w; ++j) out[j] = static_cast<float>(v0[j] + s * (double(v1[j]) - v0[j]));
  if (c.kind == CurveKind::Normal) normaliseTriples(out, w);
}

namespace {

/// The rotation matrix (row-major 3 × 3) of axis-angle r; the identity for a zero axis.
void rotation3(const double* r, double* m) {
  const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (!(n > 0)) {
    for (int k = 0; k < 9; ++k) m[k] = k % 4 == 0 ? 1 : 0;
    return;
  }
  const double x = r[0] / n, y = r[1] / n, z = r[2] / n;
  const double c = std::cos(r[3]), s = std::sin(r[3]), t = 1 - c;  // Rodrigues
  m[0] = t * x * x + c, m[1] = t * x * y - s * z, m[2] = t * x * z + s * y;
  m[3] = t * x * y + s * z, m[4] = t * y * y + c, m[5] = t * y * z - s * x;
  m[6] = t * x * z - s * y, m[7] = t * y * z + s * x, m[8] = t * z * z + c;
}

}  // namespace

Mat4d transformMatrix(const double* f) {
  const double* tr = f;
  const double* rot = f + 3;
  const double* sc = f + 7;
  const double* so = f + 10;
  const double* ce = f + 14;
  double r[9], q[9];
  rotation3(rot, r);
  rotation3(so, q);
  // M = R · SR · S · SR^T (3 × 3): (R·Q)·diag(S)·Q^T.
  double rq[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rq[i * 3 + j] = r[i * 3] * q[j] + r[i * 3 + 1] * q[3 + j] + r[i * 3 + 2] * q[6 + j];
  Mat4d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += rq[i * 3 + k] * sc[k] * q[j * 3 + k];
      out.m[j * 4 + i] = s;
    }
  // P' = T + C + M (P − C): the translation column is T + C − M · C.
  for (int i = 0; i < 3; ++i)
    out.m[12 + i] = tr[i] + ce[i] - (out.m[i] * ce[0] + out.m[4 + i] * ce[1] + out.m[8 + i] * ce[2]);
  return out;
}

namespace {

void restFields(const AnimNode& n, double* f) {
  std::copy(n.translation, n.translation + 3, f);
  std::copy(n.rotation, n.rotation + 4, f + 3);
  std::copy(n.scale, n.scale + 3, f + 7);
  std::copy(n.scale_orientation, n.scale_orientation + 4, f + 10);
  std::copy(n.center, n.center + 3, f + 14);
}

/// Where field f of a node sits in its kNodeFields doubles, and how many.
std::pair<int, int> nodeFieldSlot(AnimField f) {
  switch (f) {
    case AnimField::Translation: return {0, 3};
    case AnimField::Rotation: return {3, 4};
    case AnimField::Scale: return {7, 3};
    case AnimField::ScaleOrientation: return {10, 4};
    case AnimField::Center: return {14, 3};
    default: return {0, 0};
  }
}

bool isNodeField(AnimField f) { return f <= AnimField::Center; }

/// Sizes the pose for the set (allocates only when a size changes) and its curve offsets.
void sizePose(const AnimationSet& a, AnimPose& p) {
  const std::size_t nn = a.nodes.size(), nc = a.curves.size();
  p.node_world.resize(nn);
  p.node_delta.resize(nn);
  p.node_fields.resize(nn * kNodeFields);
  p.curve_offset.resize(nc);
  p.curve_started.resize(nc);
  std::uint32_t total = 0;
  for (std::size_t i = 0; i < nc; ++i) p.curve_offset[i] = total, total += a.curves[i].width;
  p.curve_value.resize(total);
  p.switch_choice.resize(a.switches.size());
  std::size_t objects = 0;
  if (!a.switches.empty()) {
    objects = a.object_node.size();
    if (objects == 0)
      for (const AnimSwitch& s : a.switches)
        for (const auto& m : s.members) objects = std::max<std::size_t>(objects, std::size_t(m.second) + 1);
  }
  p.object_visible.resize(objects);
}

void evaluateCurves(const AnimationSet& a, double t_s, AnimPose& p) {
  for (std::size_t i = 0; i < a.curves.size(); ++i) {
    const AnimCurve& c = a.curves[i];
    float* out = p.curve_value.data() + p.curve_offset[i];
    const double f = c.clock >= 0 ? clockFraction(a.clocks[std::size_t(c.clock)], t_s) : -1;
    const bool started = f >= 0 && c.key_count > 0;
    p.curve_started[i] = started ? 1 : 0;
    if (started)
      curveValue(a, c, f, out);
    else
      std::fill(out, out + c.width, 0.0f);  // no value; zeros keep the pose's bytes a function of t
  }
}

void applyRoutes(const AnimationSet& a, AnimPose& p) {
  for (std::size_t i = 0; i < a.nodes.size(); ++i) restFields(a.nodes[i], p.node_fields.data() + i * kNodeFields);
  for (std::size_t i = 0; i < a.switches.size(); ++i) p.switch_choice[i] = a.switches[i].rest_choice;
  for (const AnimRoute& r : a.routes) {
    if (!p.curve_started[std::size_t(r.curve)]) continue;
    const float* v = p.curve_value.data() + p.curve_offset[std::size_t(r.curve)];
    if (isNodeField(r.field)) {
      const auto [at, count] = nodeFieldSlot(r.field);
      double* f = p.node_fields.data() + std::size_t(r.target) * kNodeFields + at;
      for (int k = 0; k < count; ++k) f[k] = v[k];
    } else if (r.field == AnimField::WhichChoice) {
      const double c = v[0];
      p.switch_choice[std::size_t(r.target)] =
          std::isfinite(c) && std::fabs(c) < 2e9 ? static_cast<int>(std::lround(c)) : -1;
    }
  }
}

void evaluateNodes(const AnimationSet& a, AnimPose& p) {
  const std::size_t nn = a.nodes.size();
  // First node_delta holds W(rest), then W(t) · W(rest)⁻¹; parents precede children.
  for (std::size_t i = 0; i < nn; ++i) {
    const AnimNode& n = a.nodes[i];
    double rest[kNodeFields];
    restFields(n, rest);
    const Mat4d local = multiply(n.above, transformMatrix(rest));
    p.node_delta[i] = n.parent < 0 ? local : multiply(p.node_delta[std::size_t(n.parent)], local);
  }
  for (std::size_t i = 0; i < nn; ++i) {
    const AnimNode& n = a.nodes[i];
    const Mat4d local = multiply(n.above, transformMatrix(p.node_fields.data() + i * kNodeFields));
    p.node_world[i] = n.parent < 0 ? local : multiply(p.node_world[std::size_t(n.parent)], local);
    p.node_delta[i] = multiply(p.node_world[i], affineInverse(p.node_delta[i]));
  }
}

void evaluateSwitches(const AnimationSet& a, AnimPose& p) {
  if (p.object_visible.empty()) return;
  std::fill(p.object_visible.begin(), p.object_visible.end(), std::uint8_t{1});
  for (std::size_t i = 0; i < a.switches.size(); ++i)
    for (const auto& [choice, object] : a.switches[i].members)
      if (object < p.object_visible.size()) p.object_visible[object] = choice == p.switch_choice[i] ? 1 : 0;
}

}  // namespace

void evaluateAt(const AnimationSet& a, double t_s, AnimPose& pose) {
  pose.t_s = t_s;
  sizePose(a, pose);
  evaluateCurves(a, t_s, pose);
  applyRoutes(a, pose);
  evaluateNodes(a, pose);
  evaluateSwitches(a, pose);
}

namespace {

float clamp01(float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f; }

}  // namespace

void materialsAt(const AnimationSet& a, const AnimPose& pose, const std::vector<Material>& rest,
                 std::vector<Material>& out) {
  out = rest;
  for (const AnimRoute& r : a.routes) {
    if (isNodeField(r.field) || r.field == AnimField::WhichChoice) continue;
    if (r.curve < 0 || std::size_t(r.curve) >= pose.curve_started.size() || !pose.curve_started[std::size_t(r.curve)])
      continue;
    if (r.target < 0 || std::size_t(r.target) >= out.size()) continue;
    const float* v = pose.curve_value.data() + pose.curve_offset[std::size_t(r.curve)];
    Material& m = out[std::size_t(r.target)];
    const auto colour = [v] { return Vec3f{clamp01(v[0]), clamp01(v[1]), clamp01(v[2])}; };
    switch (r.field) {
      case AnimField::DiffuseColor: m.diffuse = colour(); break;
      case AnimField::EmissiveColor: m.emissive = colour(); break;
      case AnimField::SpecularColor: m.specular = colour(); break;
      case AnimField::Transparency: m.transparency = clamp01(v[0]); break;
      case AnimField::Shininess: m.shininess = clamp01(v[0]); break;
      case AnimField::AmbientIntensity: m.ambient_intensity = clamp01(v[0]); break;
      default: break;
    }
  }
}


namespace {

const char* kindName(CurveKind k) {
  switch (k) {
    case CurveKind::Position: return "PositionInterpolator";
    case CurveKind::Orientation: return "OrientationInterpolator";
    case CurveKind::Scalar: return "ScalarInterpolator";
    case CurveKind::Color: return "ColorInterpolator";
    case CurveKind::Coordinate: return "CoordinateInterpolator";
    case CurveKind::Normal: return "NormalInterpolator";
    case CurveKind::Integer: return "IntegerSequencer";
    case CurveKind::Boolean: return "BooleanSequencer";
  }
  return "curve";
}

const char* fieldName(AnimField f) {
  switch (f) {
    case AnimField::Translation: return "translation";
    case AnimField::Rotation: return "rotation";
    case AnimField::Scale: return "scale";
    case AnimField::ScaleOrientation: return "scaleOrientation";
    case AnimField::Center: return "center";
    case AnimField::DiffuseColor: return "diffuseColor";
    case AnimField::EmissiveColor: return "emissiveColor";
    case AnimField::SpecularColor: return "specularColor";
    case AnimField::Transparency: return "transparency";
    case AnimField::Shininess: return "shininess";
    case AnimField::AmbientIntensity: return "ambientIntensity";
    case AnimField::WhichChoice: return "whichChoice";
  }
  return "field";
}

std::string named(const char* what, const std::string& name, std::size_t i) {
  return std::string(what) + " " + (name.empty() ? "#" + std::to_string(i) : "\"" + name + "\"");
}

/// The floats a key of kind k has: 0 for Coordinate and Normal, whose width is any positive
/// multiple of 3.
std::uint32_t kindWidth(CurveKind k) {
  switch (k) {
    case CurveKind::Position:
    case CurveKind::Color: return 3;
    case CurveKind::Orientation: return 4;
    case CurveKind::Coordinate:
    case CurveKind::Normal: return 0;
    default: return 1;
  }
}

bool allFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

void clockProblems(const AnimationSet& a, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < a.clocks.size(); ++i) {
    const AnimClock& c = a.clocks[i];
    const std::string who = named("TimeSensor", c.name, i);
    if (!(c.cycle_s > 0) || !std::isfinite(c.cycle_s))
      out.push_back(who + ": cycleInterval " + std::to_string(c.cycle_s) + " is not > 0");
    if (!std::isfinite(c.start_s) || !std::isfinite(c.stop_s))
      out.push_back(who + ": startTime or stopTime is not a finite number");
  }
}

/// The first of a curve's problems (one line), or empty.
std::string curveProblem(const AnimationSet& a, const AnimCurve& c) {
  if (c.clock < -1 || (c.clock >= 0 && std::size_t(c.clock) >= a.clocks.size()))
    return "its clock " + std::to_string(c.clock) + " does not exist";
  const std::uint32_t kw = kindWidth(c.kind);
  if (kw ? c.width != kw : (c.width == 0 || c.width % 3 != 0))
    return std::to_string(c.width) + " floats a key, not " + (kw ? std::to_string(kw) : "a positive multiple of 3");
  if (c.width > std::max<std::size_t>(a.values.size(), 4))  // bounds the pose a keyless curve sizes
    return std::to_string(c.width) + " floats a key, more than the " + std::to_string(a.values.size()) + " values held";
  if (std::uint64_t(c.key_first) + c.key_count > a.keys.size())
    return std::to_string(c.key_count) + " keys from " + std::to_string(c.key_first) + " run past the " +
           std::to_string(a.keys.size()) + " keys held";
  if (std::uint64_t(c.value_first) + std::uint64_t(c.key_count) * c.width > a.values.size())
    return "its " + std::to_string(c.key_count) + " keys need " + std::to_string(std::uint64_t(c.key_count) * c.width) +
           " values from " + std::to_string(c.value_first) + ", past the " + std::to_string(a.values.size()) +
           " values held";
  for (std::uint32_t k = 0; k < c.key_count; ++k) {
    const float key = a.keys[c.key_first + k];
    if (!(key >= 0.0f && key <= 1.0f)) return "key " + std::to_string(k) + " (" + std::to_string(key) + ") is outside [0, 1]";
    if (k > 0 && key < a.keys[c.key_first + k - 1])
      return "key " + std::to_string(k) + " (" + std::to_string(key) + ") is less than the key before it";
  }
  for (std::uint64_t v = 0; v < std::uint64_t(c.key_count) * c.width; ++v)
    if (!std::isfinite(a.values[c.value_first + v])) return "value " + std::to_string(v) + " is not a finite number";
  return {};
}

/// Whether route r's target exists, given its field.
bool routeTargetExists(const AnimationSet& a, const AnimRoute& r, std::size_t material_count) {
  if (r.target < 0) return false;
  const std::size_t t = std::size_t(r.target);
  if (isNodeField(r.field)) return t < a.nodes.size();
  if (r.field == AnimField::WhichChoice) return t < a.switches.size();
  return t < material_count;
}

void routeProblems(const AnimationSet& a, std::size_t material_count, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < a.routes.size(); ++i) {
    const AnimRoute& r = a.routes[i];
    const std::string who = "route #" + std::to_string(i);
    if (r.curve < 0 || std::size_t(r.curve) >= a.curves.size()) {
      out.push_back(who + ": its curve " + std::to_string(r.curve) + " does not exist");
      continue;
    }
    const AnimCurve& c = a.curves[std::size_t(r.curve)];
    const std::string from = who + " from " + named(kindName(c.kind), c.name, std::size_t(r.curve));
    if (!routeTargetExists(a, r, material_count))
      out.push_back(from + ": its target " + std::to_string(r.target) + " of field " + fieldName(r.field) +
                    " does not exist");
    else if (!routeTakes(r.field, c.kind))
      out.push_back(from + ": field " + fieldName(r.field) + " does not take a " + kindName(c.kind) + "'s value");
  }
}

void nodeProblems(const AnimationSet& a, std::size_t object_count, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const AnimNode& n = a.nodes[i];
    const std::string who = named("Transform", n.name, i);
    if (n.parent < -1 || (n.parent >= 0 && std::size_t(n.parent) >= i))
      out.push_back(who + ": its parent " + std::to_string(n.parent) + " does not come before it");
    double rest[kNodeFields];
    restFields(n, rest);
    if (!allFinite(rest, int(kNodeFields)) || !allFinite(n.above.m, 16))
      out.push_back(who + ": a field or the matrix above it is not finite");
  }
  if (!a.object_node.empty() && a.object_node.size() != object_count)
    out.push_back("object_node has " + std::to_string(a.object_node.size()) + " entries for " +
                  std::to_string(object_count) + " objects");
  for (std::size_t o = 0; o < a.object_node.size(); ++o)
    if (a.object_node[o] < -1 || (a.object_node[o] >= 0 && std::size_t(a.object_node[o]) >= a.nodes.size())) {
      out.push_back("object #" + std::to_string(o) + ": its node " + std::to_string(a.object_node[o]) + " does not exist");
      break;  // one line for a wrong table, not one per object
    }
  for (std::size_t i = 0; i < a.switches.size(); ++i)
    for (const auto& m : a.switches[i].members)
      if (m.second >= object_count) {
        out.push_back(named("Switch", a.switches[i].name, i) + ": member object " + std::to_string(m.second) +
                      " does not exist");
        break;
      }
}

}  // namespace

std::vector<std::string> animationProblems(const AnimationSet& a, std::size_t object_count, std::size_t material_count) {
  std::vector<std::string> out;
  clockProblems(a, out);
  std::uint64_t widths = 0;
  for (const AnimCurve& c : a.curves) widths += c.width;
  if (widths > std::numeric_limits<std::uint32_t>::max() / 2)
    out.push_back("the curves' values at one time (" + std::to_string(widths) + " floats) exceed 2^31");
  for (std::size_t i = 0; i < a.curves.size(); ++i) {
    const std::string p = curveProblem(a, a.curves[i]);
    if (!p.empty()) out.push_back(named(kindName(a.curves[i].kind), a.curves[i].name, i) + ": " + p);
  }
  routeProblems(a, material_count, out);
  nodeProblems(a, object_count, out);
  return out;
}

}  // namespace tourgen
