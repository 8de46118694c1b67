// The guide's avatar (avatar.h): lofted and boxed primitives in a body frame, posed by a
// walk cycle. Body frame: x forward, y up, z to the figure's right (right-handed), origin
// on the floor between the feet; rotY(heading) turns body +x into world (cos h, 0, -sin h).
// Dimensions are for a 1.75 m figure and scale with the height.
#include "tourgen/renderer/renderer.h"

#include <algorithm>
#include <cmath>

namespace tourgen {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kRefHeight_m = 1.75;

struct V3 {
  double x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(V3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

/// Rigid local-to-world transform: world = r · local + t (no scale, so normals just rotate).
struct Xf {
  double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  V3 t{0, 0, 0};
  V3 dir(V3 v) const {
    return {r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z, r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
            r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z};
  }
  V3 point(V3 p) const { return dir(p) + t; }
};
Xf operator*(const Xf& a, const Xf& b) {
  Xf c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.r[i][j] = a.r[i][0] * b.r[0][j] + a.r[i][1] * b.r[1][j] + a.r[i][2] * b.r[2][j];
  c.t = a.point(b.t);
  return c;
}
Xf move(V3 t) {
  Xf f;
  f.t = t;
  return f;
}
/// Rotation by `a_rad` about axis 0 (x), 1 (y) or 2 (z), right-handed.
Xf rot(int axis, double a_rad) {
  Xf f;
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  const double c = std::cos(a_rad), s = std::sin(a_rad);
  f.r[i][i] = c, f.r[i][j] = -s, f.r[j][i] = s, f.r[j][j] = c;
  return f;
}

void put(std::vector<float>& out, V3 v) {
  out.push_back(float(v.x)), out.push_back(float(v.y)), out.push_back(float(v.z));
}

/// One local triangle (counter-clockwise seen from outside) with its vertex normals;
/// degenerate ones (the poles of an ellipsoid) are dropped.
void addTri(AvatarMesh& m, const Xf& f, AvatarPart part, const V3 p[3], const V3 n[3]) {
  if (length(cross(p[1] - p[0], p[2] - p[0])) < 1e-12) return;
  for (int k = 0; k < 3; ++k) put(m.positions, f.point(p[k]));
  for (int k = 0; k < 3; ++k) put(m.normals, f.dir(n[k]));
  m.parts.push_back(part);
}

/// A quad a-b-c-d (counter-clockwise from outside) with one flat normal.
void addQuad(AvatarMesh& m, const Xf& f, AvatarPart part, V3 a, V3 b, V3 c, V3 d, V3 n) {
  const V3 t0[3] = {a, b, c}, t1[3] = {a, c, d}, ns[3] = {n, n, n};
  addTri(m, f, part, t0, ns);
  addTri(m, f, part, t1, ns);
}

/// A box of half extents `h` centred on `c` (local), flat faces.
void addBox(AvatarMesh& m, const Xf& f, AvatarPart part, V3 c, V3 h) {
  const double hc[3] = {h.x, h.y, h.z};
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      int u = (axis + 1) % 3, v = (axis + 2) % 3;  // e_u x e_v = e_axis
      if (side < 0) std::swap(u, v);
      auto corner = [&](double su, double sv) {
        double p[3] = {0, 0, 0};
        p[axis] = side * hc[axis], p[u] = su * hc[u], p[v] = sv * hc[v];
        return c + V3{p[0], p[1], p[2]};
      };
      double n[3] = {0, 0, 0};
      n[axis] = side;
      addQuad(m, f, part, corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1), {n[0], n[1], n[2]});
    }
}

/// A cross-section at height y: superellipse of half axes rx (x) and rz (z) centred on (cx, y, 0).
struct Ring {
  double y, rx, rz, cx;
};

/// A surface lofted through `rings` (bottom to top) with `segs` segments around, smooth
/// normals, and flat caps on the ends whose ring is open. `square` is the superellipse
/// exponent: 1 = ellipse, smaller = boxier.
void addLoft(AvatarMesh& m, const Xf& f, AvatarPart part, const std::vector<Ring>& rings, int segs,
             double square = 1.0) {
  const int n = int(rings.size());
  auto spow = [square](double v) { return std::copysign(std::pow(std::fabs(v), square), v); };
  std::vector<V3> p(std::size_t(n) * segs), nrm(p.size());
  auto at = [segs](int i, int j) { return std::size_t(i) * segs + std::size_t((j + segs) % segs); };
  for (int j = 0; j < segs; ++j) {
    // Angles of j and segs - j mirror exactly, so symmetric rings give symmetric vertices.
    const int k = std::min(j, segs - j);
    const double a = 2 * kPi * k / segs, c = std::cos(a), s = (j == k ? 1 : -1) * std::sin(a);
    for (int i = 0; i < n; ++i) p[at(i, j)] = {rings[i].cx + rings[i].rx * spow(c), rings[i].y, rings[i].rz * spow(s)};
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < segs; ++j) {
      const V3 along = p[at(std::min(i + 1, n - 1), j)] - p[at(std::max(i - 1, 0), j)];
      const V3 around = p[at(i, j + 1)] - p[at(i, j - 1)];
      const V3 c = cross(along, around);
      const double len = length(c);
      nrm[at(i, j)] = len > 1e-12 ? (1.0 / len) * c : V3{0, i == 0 ? -1.0 : 1.0, 0};  // poles
    }
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j < segs; ++j) {
      const std::size_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      const V3 t0[3] = {p[a], p[b], p[c]}, n0[3] = {nrm[a], nrm[b], nrm[c]};
      const V3 t1[3] = {p[a], p[c], p[d]}, n1[3] = {nrm[a], nrm[c], nrm[d]};
      addTri(m, f, part, t0, n0);
      addTri(m, f, part, t1, n1);
    }
  for (int end : {0, n - 1}) {
    const Ring& r = rings[end];
    if (r.rx <= 0 || r.rz <= 0) continue;
    const double up = end == 0 ? -1.0 : 1.0;
    const V3 centre{r.cx, r.y, 0}, normal{0, up, 0}, ns[3] = {normal, normal, normal};
    for (int j = 0; j < segs; ++j) {
      const V3 q0 = p[at(end, j)], q1 = p[at(end, j + 1)];
      const V3 t[3] = {centre, up < 0 ? q0 : q1, up < 0 ? q1 : q0};
      addTri(m, f, part, t, ns);
    }
  }
}

/// An ellipsoid of half axes r centred on the frame origin, from latitude lat0_rad up to the
/// top pole (lat0 = -pi/2: whole; higher: a cap closed by a flat base).
void addEllipsoid(AvatarMesh& m, const Xf& f, AvatarPart part, V3 r, int segs, int rings,
                  double lat0_rad = -kPi / 2) {
  std::vector<Ring> rs;
  for (int i = 0; i < rings; ++i) {
    const double lat = lat0_rad + (kPi / 2 - lat0_rad) * i / (rings - 1);
    const double c = (i == rings - 1 || lat <= -kPi / 2) ? 0.0 : std::cos(lat);
    rs.push_back({r.y * std::sin(lat), r.x * c, r.z * c, 0});
  }
  addLoft(m, f, part, rs, segs);
}

/// A limb hanging from its joint (the frame origin) along local -y: `len_m` long, radius
/// r_top at the joint to r_bottom at the far end, reaching `over_m` above the joint.
void addLimb(AvatarMesh& m, const Xf& joint, AvatarPart part, double len_m, double r_top, double r_bottom,
             double over_m, int segs) {
  const double r_mid = 0.5 * (r_top + r_bottom) * 1.04;  // a slight muscle bulge
  addLoft(m, joint, part,
          {{-len_m, r_bottom, r_bottom, 0}, {-0.5 * len_m, r_mid, r_mid, 0}, {0, r_top, r_top, 0},
           {over_m, r_top, r_top, 0}},
          segs);
}

/// The leg chain's joint angles for one side.
struct Leg {
  double hip_rad, knee_rad;
};

/// Scaled dimensions of the figure [m].
struct Body {
  double s;  // height / reference height
  double thigh_m() const { return 0.43 * s; }
  double shin_m() const { return 0.41 * s; }
  double hip_m() const { return 0.92 * s; }  // standing hip height = thigh + shin + ankle
  V3 shoeCentre() const { return {0.05 * s, -0.0325 * s, 0}; }  // in the foot frame
  V3 shoeHalf() const { return {0.135 * s, 0.0475 * s, 0.048 * s}; }
};

/// The foot frame at the ankle relative to the hip joint (hip at the origin, unrotated
/// body). The foot stays flat while the shin is within 10 degrees of vertical and then
/// pitches by half the excess: heel strike in front, toe-off behind.
Xf footFromHip(const Body& b, const Leg& leg) {
  const double shin_rad = leg.hip_rad - leg.knee_rad;
  const double pitch_rad = 0.5 * std::copysign(std::max(0.0, std::fabs(shin_rad) - 10 * kDeg), shin_rad);
  return rot(2, leg.hip_rad) * move({0, -b.thigh_m(), 0}) * rot(2, -leg.knee_rad) * move({0, -b.shin_m(), 0}) *
         rot(2, pitch_rad - shin_rad);
}

/// How far the lowest shoe corner lies below the hip joint.
double legReach_m(const Body& b, const Leg& leg) {
  const Xf foot = footFromHip(b, leg);
  const V3 c = b.shoeCentre(), h = b.shoeHalf();
  double low = 0;
  for (int k = 0; k < 8; ++k)
    low = std::min(low, foot.point({c.x + (k & 1 ? h.x : -h.x), c.y + (k & 2 ? h.y : -h.y), c.z}).y);
  return -low;
}

}  // namespace

AvatarMesh buildAvatar(const AvatarPose& pose, double height_m) {
  AvatarMesh m;
  if (!(height_m > 0) || !std::isfinite(height_m)) return m;
  const Body b{height_m / kRefHeight_m};
  const double s = b.s, stride = std::clamp(pose.stride, 0.0, 1.0);
  const double swing = std::sin(pose.phase_rad), lift = std::cos(pose.phase_rad);
  constexpr AvatarPart kSkin = AvatarPart::Skin, kShirt = AvatarPart::Shirt, kTrousers = AvatarPart::Trousers;

  // Walk cycle: the left leg swings forward while its knee is bent in the swing phase (the
  // leg coming from behind), the right leg half a cycle later; arms swing against the legs.
  // The pelvis height keeps the lower foot on the floor, which gives the bob.
  const Leg legs[2] = {{25 * kDeg * stride * swing, 40 * kDeg * stride * std::max(0.0, lift)},     // left
                       {-25 * kDeg * stride * swing, 40 * kDeg * stride * std::max(0.0, -lift)}};  // right
  const double hipY_m = std::max(legReach_m(b, legs[0]), legReach_m(b, legs[1]));
  const Xf root = move({pose.x_m, pose.y_m, pose.z_m}) * rot(1, pose.heading_rad);
  const Xf body = root * move({0, hipY_m - b.hip_m(), 0});  // standing heights from here on

  for (int side = 0; side < 2; ++side) {
    const double sz = side == 0 ? -1.0 : 1.0;  // left is body -z
    const Xf hip = body * move({0, b.hip_m(), sz * 0.09 * s});
    addLimb(m, hip * rot(2, legs[side].hip_rad), kTrousers, b.thigh_m(), 0.075 * s, 0.052 * s, 0.06 * s, 14);
    const Xf knee = hip * rot(2, legs[side].hip_rad) * move({0, -b.thigh_m(), 0});
    addEllipsoid(m, knee, kTrousers, {0.052 * s, 0.052 * s, 0.052 * s}, 12, 7);
    addLimb(m, knee * rot(2, -legs[side].knee_rad), kTrousers, b.shin_m(), 0.052 * s, 0.04 * s, 0, 14);
    addBox(m, hip * footFromHip(b, legs[side]), AvatarPart::Shoes, b.shoeCentre(), b.shoeHalf());

    const double arm_rad = -20 * kDeg * stride * swing * (side == 0 ? 1 : -1);
    const Xf shoulder = body * move({0, 1.39 * s, sz * 0.195 * s}) * rot(2, arm_rad) * rot(0, -sz * 6 * kDeg);
    addEllipsoid(m, shoulder, kShirt, {0.053 * s, 0.053 * s, 0.053 * s}, 12, 7);
    addLimb(m, shoulder, kShirt, 0.29 * s, 0.05 * s, 0.042 * s, 0, 12);
    const Xf elbow = shoulder * move({0, -0.29 * s, 0});
    addEllipsoid(m, elbow, kShirt, {0.042 * s, 0.042 * s, 0.042 * s}, 10, 6);
    const Xf forearm = elbow * rot(2, 15 * kDeg * stride);  // the elbow bends when walking
    addLimb(m, forearm, kSkin, 0.26 * s, 0.038 * s, 0.03 * s, 0, 12);
    const Xf wrist = forearm * move({0, -0.26 * s, 0});
    addEllipsoid(m, wrist * move({0, -0.055 * s, 0}), kSkin, {0.042 * s, 0.058 * s, 0.022 * s}, 10, 7);
  }

  // Pelvis (trousers), torso (the vest), neck.
  addLoft(m, body, kTrousers,
          {{0.82 * s, 0.085 * s, 0.125 * s, 0},
           {0.90 * s, 0.105 * s, 0.165 * s, 0},
           {0.97 * s, 0.104 * s, 0.163 * s, 0},
           {1.00 * s, 0.098 * s, 0.150 * s, 0}},
          20, 0.6);
  addLoft(m, body, kShirt,  // its hem hangs over the trousers
          {{0.95 * s, 0.110 * s, 0.170 * s, 0},
           {1.10 * s, 0.102 * s, 0.152 * s, 0},
           {1.25 * s, 0.118 * s, 0.168 * s, 0.005 * s},
           {1.37 * s, 0.112 * s, 0.182 * s, 0},
           {1.44 * s, 0.088 * s, 0.160 * s, -0.005 * s},
           {1.48 * s, 0.050 * s, 0.080 * s, -0.005 * s}},
          20, 0.6);
  addLimb(m, body * move({0, 1.56 * s, 0}), kSkin, 0.14 * s, 0.048 * s, 0.052 * s, 0, 12);

  // Head with eyes and nose, and a hair cap tilted to sit lower at the back; the cap's
  // highest point is the figure's height.
  const V3 headR{0.100 * s, 0.116 * s, 0.082 * s};
  const Xf head = body * move({0.012 * s, height_m - 0.128 * s, 0});
  addEllipsoid(m, head, kSkin, headR, 20, 15);
  auto onHead = [&](double lat_rad, double lon_rad) {
    return V3{headR.x * std::cos(lat_rad) * std::cos(lon_rad), headR.y * std::sin(lat_rad),
              headR.z * std::cos(lat_rad) * std::sin(lon_rad)};
  };
  for (double sz : {-1.0, 1.0})
    addEllipsoid(m, head * move(onHead(4 * kDeg, sz * 28 * kDeg)), AvatarPart::Hair,
                 {0.012 * s, 0.012 * s, 0.012 * s}, 8, 5);
  addEllipsoid(m, head * move(onHead(-14 * kDeg, 0)), kSkin, {0.024 * s, 0.03 * s, 0.015 * s}, 8, 6);
  const V3 hairR{0.110 * s, 0.126 * s, 0.092 * s};
  const double tilt_rad = -22 * kDeg;
  const double hairTop_m = std::hypot(hairR.x * std::sin(tilt_rad), hairR.y * std::cos(tilt_rad));
  addEllipsoid(m, body * move({0.0, height_m - hairTop_m, 0}) * rot(2, tilt_rad), AvatarPart::Hair, hairR,
               20, 9, 8 * kDeg);
  return m;
}

void avatarColour(AvatarPart part, float rgb[3]) {
  static const float kColours[kAvatarParts][3] = {
      {0.60f, 0.33f, 0.21f},  // Skin: mid tone
      {1.00f, 0.52f, 0.02f},  // Shirt: high-visibility orange-yellow vest
      {0.04f, 0.05f, 0.08f},  // Trousers: dark blue-grey
      {0.02f, 0.02f, 0.02f},  // Shoes: near black
      {0.06f, 0.03f, 0.014f}, // Hair: dark brown
  };
  const int i = std::clamp(int(part), 0, kAvatarParts - 1);
  std::copy(kColours[i], kColours[i] + 3, rgb);
}

}  // namespace tourgen
