// The stateless evaluation of a model's own animation (animation.h): TimeSensor fractions,
// interpolation, the VRML97 Transform, hierarchies, the rest-to-time delta, switches,
// materials, determinism, no allocation once sized, and the set's problems.
// Expectations are computed by hand or by formulas built here independently of animation.cpp
// (rotation matrices and geodesics instead of quaternions, explicit per-step transforms).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "tourgen/scene/animation.h"

#include "counting_new.h"

namespace tourgen {
namespace {

constexpr double kPi = 3.14159265358979323846;

AnimClock clock(double cycle_s, bool loop, double start_s = 0, double stop_s = 0) {
  AnimClock c;
  c.cycle_s = cycle_s, c.loop = loop, c.start_s = start_s, c.stop_s = stop_s, c.name = "Timer";
  return c;
}

/// Appends a curve of `kind` on clock `clk` with keys and values (width floats a key); its index.
int addCurve(AnimationSet& a, CurveKind kind, int clk, const std::vector<float>& keys,
             const std::vector<float>& values, std::uint32_t width, const std::string& name = "Curve") {
  AnimCurve c;
  c.kind = kind, c.clock = clk, c.width = width, c.name = name;
  c.key_first = std::uint32_t(a.keys.size()), c.key_count = std::uint32_t(keys.size());
  c.value_first = std::uint32_t(a.values.size());
  a.keys.insert(a.keys.end(), keys.begin(), keys.end());
  a.values.insert(a.values.end(), values.begin(), values.end());
  a.curves.push_back(c);
  return int(a.curves.size()) - 1;
}

std::vector<float> valueAt(const AnimationSet& a, int curve, double f) {
  std::vector<float> out(a.curves[std::size_t(curve)].width, -99.0f);
  curveValue(a, a.curves[std::size_t(curve)], f, out.data());
  return out;
}

// ---- clocks --------------------------------------------------------------------------------

TEST(AnimationClock, LoopedCycleRepeats) {
  const AnimClock c = clock(4, true);
  EXPECT_DOUBLE_EQ(clockFraction(c, 1), 0.25);
  EXPECT_DOUBLE_EQ(clockFraction(c, 5), 0.25);
  EXPECT_DOUBLE_EQ(clockFraction(c, 4.5), 0.125);
  EXPECT_DOUBLE_EQ(clockFraction(c, 0), 0.0);   // exactly at startTime
  EXPECT_DOUBLE_EQ(clockFraction(c, 4), 1.0);   // the end of a cycle is 1, not 0 (spec: (0, 1])
  EXPECT_DOUBLE_EQ(clockFraction(c, 8), 1.0);
  EXPECT_DOUBLE_EQ(clockFraction(c, 401), 0.25);
  EXPECT_DOUBLE_EQ(clockFraction(c, -0.001), -1.0);
}

TEST(AnimationClock, NotLoopedStopsAtOneAndHolds) {
  const AnimClock c = clock(4, false);
  EXPECT_DOUBLE_EQ(clockFraction(c, 3), 0.75);
  EXPECT_DOUBLE_EQ(clockFraction(c, 4), 1.0);  // exactly the end of the cycle
  EXPECT_DOUBLE_EQ(clockFraction(c, 5), 1.0);
  EXPECT_DOUBLE_EQ(clockFraction(c, 1e6), 1.0);
}

TEST(AnimationClock, StartTimeLater) {
  const AnimClock c = clock(4, true, 2);
  EXPECT_DOUBLE_EQ(clockFraction(c, 1.999), -1.0);
  EXPECT_DOUBLE_EQ(clockFraction(c, 2), 0.0);
  EXPECT_DOUBLE_EQ(clockFraction(c, 3), 0.25);
  EXPECT_DOUBLE_EQ(clockFraction(c, 6), 1.0);
  EXPECT_DOUBLE_EQ(clockFraction(c, 7), 0.25);
}

TEST(AnimationClock, StopTimeFreezesTheFraction) {
  const AnimClock looped = clock(4, true, 0, 5);
  EXPECT_DOUBLE_EQ(clockFraction(looped, 4.5), 0.125);
  EXPECT_DOUBLE_EQ(clockFraction(looped, 5), 0.25);  // exactly at stopTime
  EXPECT_DOUBLE_EQ(clockFraction(looped, 9), 0.25);
  const AnimClock at_end = clock(4, true, 0, 8);      // stopped exactly at a cycle's end
  EXPECT_DOUBLE_EQ(clockFraction(at_end, 100), 1.0);
  const AnimClock once = clock(4, false, 0, 2);       // stopped before its cycle ends
  EXPECT_DOUBLE_EQ(clockFraction(once, 3), 0.5);
  const AnimClock late_stop = clock(4, false, 0, 10);  // the cycle ends first
  EXPECT_DOUBLE_EQ(clockFraction(late_stop, 6), 1.0);
  const AnimClock ignored = clock(4, true, 2, 1);      // stopTime <= startTime: ignored
  EXPECT_DOUBLE_EQ(clockFraction(ignored, 7), 0.25);
  const AnimClock equal = clock(4, true, 2, 2);
  EXPECT_DOUBLE_EQ(clockFraction(equal, 7), 0.25);
}

TEST(AnimationClock, DisabledOrBadNeverStarts) {
  AnimClock c = clock(4, true);
  c.enabled = false;
  for (double t : {-1.0, 0.0, 1.0, 100.0}) EXPECT_DOUBLE_EQ(clockFraction(c, t), -1.0);
  EXPECT_DOUBLE_EQ(clockFraction(clock(4, true), std::nan("")), -1.0);
  EXPECT_DOUBLE_EQ(clockFraction(clock(0, true), 1), -1.0);
}

// ---- curves --------------------------------------------------------------------------------

TEST(AnimationCurve, LinearBetweenKeysAndHeldOutside) {
  AnimationSet a;
  const int c = addCurve(a, CurveKind::Position, 0, {0.2f, 0.6f, 0.8f}, {0, 0, 0, 4, 8, -4, 6, 8, 0}, 3);
  EXPECT_EQ(valueAt(a, c, 0.0), (std::vector<float>{0, 0, 0}));   // before the first key
  EXPECT_EQ(valueAt(a, c, 0.2), (std::vector<float>{0, 0, 0}));
  const auto mid = valueAt(a, c, 0.4);                               // halfway 0.2 .. 0.6
  EXPECT_NEAR(mid[0], 2, 1e-6);
  EXPECT_NEAR(mid[1], 4, 1e-6);
  EXPECT_NEAR(mid[2], -2, 1e-6);
  const auto q = valueAt(a, c, 0.75);                                // 3/4 of 0.6 .. 0.8
  EXPECT_NEAR(q[0], 5.5, 1e-5);
  EXPECT_NEAR(q[1], 8, 1e-5);
  EXPECT_NEAR(q[2], -1, 1e-5);
  EXPECT_EQ(valueAt(a, c, 0.8f), (std::vector<float>{6, 8, 0}));  // the key as stored
  EXPECT_EQ(valueAt(a, c, 1.0), (std::vector<float>{6, 8, 0}));    // after the last key
}

TEST(AnimationCurve, EqualKeysJump) {
  AnimationSet a;
  const int c = addCurve(a, CurveKind::Scalar, 0, {0, 0.5f, 0.5f, 1}, {0, 1, 5, 6}, 1);
  EXPECT_NEAR(valueAt(a, c, 0.25)[0], 0.5, 1e-6);
  EXPECT_NEAR(valueAt(a, c, 0.4999)[0], 0.9998, 1e-4);
  EXPECT_EQ(valueAt(a, c, 0.5)[0], 5.0f);  // the later value from the key on
  EXPECT_NEAR(valueAt(a, c, 0.75)[0], 5.5, 1e-6);
  const int first = addCurve(a, CurveKind::Scalar, 0, {0, 0, 1}, {7, 2, 4}, 1);
  EXPECT_EQ(valueAt(a, first, 0)[0], 2.0f);
  const int last = addCurve(a, CurveKind::Scalar, 0, {0, 1, 1}, {0, 2, 9}, 1);
  EXPECT_EQ(valueAt(a, last, 1)[0], 9.0f);
}

TEST(AnimationCurve, StepsForSequencers) {
  AnimationSet a;
  const int c = addCurve(a, CurveKind::Integer, 0, {0.1f, 0.5f, 0.9f}, {3, 7, -1}, 1);
  EXPECT_EQ(valueAt(a, c, 0.0)[0], 3.0f);
  EXPECT_EQ(valueAt(a, c, 0.49)[0], 3.0f);
  EXPECT_EQ(valueAt(a, c, 0.5)[0], 7.0f);
  EXPECT_EQ(valueAt(a, c, 0.89)[0], 7.0f);
  EXPECT_EQ(valueAt(a, c, 1.0)[0], -1.0f);
  const int b = addCurve(a, CurveKind::Boolean, 0, {0, 0.5f}, {1, 0}, 1);
  EXPECT_EQ(valueAt(a, b, 0.3)[0], 1.0f);
  EXPECT_EQ(valueAt(a, b, 0.6)[0], 0.0f);
}

TEST(AnimationCurve, BinarySearchMatchesAScan) {
  AnimationSet a;
  std::mt19937 rng(35);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> keys(1000), values(1000);
  for (auto& k : keys) k = u(rng);
  std::sort(keys.begin(), keys.end());
  keys[100] = keys[101];  // an equal pair
  for (auto& v : values) v = u(rng) * 10;
  const int c = addCurve(a, CurveKind::Scalar, 0, keys, values, 1);
  for (int i = 0; i < 500; ++i) {
    const double f = i == 0 ? keys[100] : double(u(rng));
    std::size_t j = 0;  // the last key <= f, by a scan
    while (j + 1 < keys.size() && keys[j + 1] <= f) ++j;
    double expect;
    if (f < keys[0]) expect = values[0];
    else if (j + 1 == keys.size()) expect = values.back();
    else expect = values[j] + (f - keys[j]) / (double(keys[j + 1]) - keys[j]) * (double(values[j + 1]) - values[j]);
    EXPECT_NEAR(valueAt(a, c, f)[0], expect, 1e-4) << "f " << f;
  }
}

TEST(AnimationCurve, ColorCoordinateNormal) {
  AnimationSet a;
  const int col = addCurve(a, CurveKind::Color, 0, {0, 1}, {1, 0, 0, 0, 0.5f, 1}, 3);
  const auto c = valueAt(a, col, 0.5);
  EXPECT_NEAR(c[0], 0.5, 1e-6);
  EXPECT_NEAR(c[1], 0.25, 1e-6);
  EXPECT_NEAR(c[2], 0.5, 1e-6);
  const int coords = addCurve(a, CurveKind::Coordinate, 0, {0, 1}, {0, 0, 0, 1, 1, 1, 2, 4, 6, 3, 3, 3}, 6);
  EXPECT_EQ(valueAt(a, coords, 0.25), (std::vector<float>{0.5f, 1, 1.5f, 1.5f, 1.5f, 1.5f}));
  const int normals = addCurve(a, CurveKind::Normal, 0, {0, 1}, {1, 0, 0, 0, 0, 2, 0, 1, 0, 0, 0, 2}, 6);
  const auto n = valueAt(a, normals, 0.5);
  EXPECT_NEAR(n[0], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(n[1], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(n[2], 0, 1e-6);
  EXPECT_NEAR(n[5], 1, 1e-6);  // (0, 0, 2) renormalised
}

// ---- orientation: slerp against the geodesic of rotation matrices ---------------------------

struct M3 {
  double m[9];  // row-major
};
M3 mul(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r.m[i * 3 + j] += a.m[i * 3 + k] * b.m[k * 3 + j];
  return r;
}
M3 transpose(const M3& a) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[j * 3 + i] = a.m[i * 3 + j];
  return r;
}
/// exp of the skew matrix of axis·angle, as a power series (not Rodrigues' closed form).
M3 expRotation(double x, double y, double z, double angle) {
  const double n = std::sqrt(x * x + y * y + z * z);
  M3 r{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  if (n == 0) return r;
  x *= angle / n, y *= angle / n, z *= angle / n;
  const M3 k{{0, -z, y, z, 0, -x, -y, x, 0}};
  M3 term = r;
  for (int i = 1; i < 40; ++i) {
    term = mul(term, k);
    for (double& v : term.m) v /= i;
    for (int j = 0; j < 9; ++j) r.m[j] += term.m[j];
  }
  return r;
}
/// The rotation's angle in [0, π] and unit axis (log of a rotation matrix).
void logRotation(const M3& r, double* axis, double& angle) {
  angle = std::acos(std::clamp((r.m[0] + r.m[4] + r.m[8] - 1) / 2, -1.0, 1.0));
  axis[0] = r.m[7] - r.m[5], axis[1] = r.m[2] - r.m[6], axis[2] = r.m[3] - r.m[1];
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (int i = 0; i < 3; ++i) axis[i] = n > 0 ? axis[i] / n : (i == 2);
}
double maxDiff(const M3& a, const M3& b) {
  double d = 0;
  for (int i = 0; i < 9; ++i) d = std::max(d, std::fabs(a.m[i] - b.m[i]));
  return d;
}
M3 ofAxisAngle(const std::vector<float>& r) { return expRotation(r[0], r[1], r[2], r[3]); }

TEST(AnimationOrientation, SlerpIsTheShorterGeodesic) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<float> k0{u(rng), u(rng), u(rng), float(u(rng) * 2 * kPi)};
    const std::vector<float> k1{u(rng), u(rng), u(rng), float(u(rng) * 2 * kPi)};
    const M3 r0 = ofAxisAngle(k0), r1 = ofAxisAngle(k1);
    double axis[3], angle;
    logRotation(mul(transpose(r0), r1), axis, angle);
    if (angle > 3.0) continue;  // near a half turn the shorter arc is ill-conditioned
    AnimationSet a;
    std::vector<float> v = k0;
    v.insert(v.end(), k1.begin(), k1.end());
    const int c = addCurve(a, CurveKind::Orientation, 0, {0, 1}, v, 4);
    for (double s : {0.0, 0.3, 0.5, 0.9, 1.0}) {
      const M3 expect = mul(r0, expRotation(axis[0], axis[1], axis[2], s * angle));
      EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, c, s)), expect), 2e-5) << "trial " << trial << " s " << s;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(AnimationOrientation, AxisFlipZeroAndHalfTurns) {
  AnimationSet a;
  // The same rotation written with the opposite axis and angle: constant.
  const int flip = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, 1.0f, 0, -1, 0, -1.0f}, 4);
  for (double s : {0.0, 0.5, 1.0})
    EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, flip, s)), expRotation(0, 1, 0, 1.0)), 1e-6);
  // 0.1 rad and 2π − 0.1 rad (= −0.1): the shorter arc passes through no rotation, not a half turn.
  const int wrap = addCurve(a, CurveKind::Orientation, 0, {0, 1},
                            {0, 0, 1, 0.1f, 0, 0, 1, float(2 * kPi - 0.1)}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, wrap, 0.5)), expRotation(0, 0, 1, 0)), 1e-6);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, wrap, 0.25)), expRotation(0, 0, 1, 0.05)), 1e-6);
  // From angle 0 (any axis) to a quarter turn about x.
  const int from0 = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 1, 0, 0, float(kPi / 2)}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, from0, 0.5)), expRotation(1, 0, 0, kPi / 4)), 1e-6);
  // Two zero rotations about different axes: no rotation, finite, the first key's axis.
  const int zeros = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 1, 0, 0, 0}, 4);
  const auto z = valueAt(a, zeros, 0.5);
  EXPECT_EQ(z, (std::vector<float>{0, 0, 1, 0}));
  // From no rotation to a half turn about y: a quarter turn halfway.
  const int half = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 0, 1, 0, float(kPi)}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, half, 0.5)), expRotation(0, 1, 0, kPi / 2)), 1e-6);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, half, 1.0)), expRotation(0, 1, 0, kPi)), 1e-6);
  // Back again: the same way, about +y (a half turn is a tie the keys' order does not decide).
  const int back = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, float(kPi), 0, 0, 1, 0}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, back, 0.5)), expRotation(0, 1, 0, kPi / 2)), 1e-6);
  // Just past a half turn (3.2 rad about y): the shorter way is about −y, by 2π − 3.2.
  const int past = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 0, 1, 0, 3.2f}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, past, 0.5)), expRotation(0, -1, 0, (2 * kPi - 3.2) / 2)), 1e-6);
  // A half turn about y and about −y are the same rotation: constant.
  const int halves = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, float(kPi), 0, -1, 0, float(kPi)}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, halves, 0.5)), expRotation(0, 1, 0, kPi)), 1e-6);
  // A zero axis is no rotation.
  const int zero_axis = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 0, 1, 0, 0, 1, 1}, 4);
  EXPECT_LT(maxDiff(ofAxisAngle(valueAt(a, zero_axis, 0.5)), expRotation(0, 0, 1, 0.5)), 1e-6);
}

// ---- the VRML97 Transform ------------------------------------------------------------------

void apply(const Mat4d& m, const double* p, double* out) {
  for (int r = 0; r < 3; ++r) out[r] = m.m[r] * p[0] + m.m[4 + r] * p[1] + m.m[8 + r] * p[2] + m.m[12 + r];
}

TEST(AnimationTransform, CenterAndScaleOrientationInVrmlOrder) {
  // T (10 20 30), C (1 2 3), R a quarter turn about z, SR a quarter turn about x, S (2 3 4).
  const double f[kNodeFields] = {10, 20, 30, 0, 0, 1, kPi / 2, 2, 3, 4, 1, 0, 0, kPi / 2, 1, 2, 3};
  const Mat4d m = transformMatrix(f);
  // P = (1 1 1) by hand, step by step: P − C = (0 −1 −2); SR⁻¹ (−90° about x: y' = z, z' = −y)
  // (0 −2 1); S (0 −6 4); SR (y' = −z, z' = y) (0 −4 −6); R (x' = −y, y' = x) (4 0 −6);
  // + C (5 2 −3); + T (15 22 27).
  const double p[3] = {1, 1, 1};
  double q[3];
  apply(m, p, q);
  EXPECT_NEAR(q[0], 15, 1e-12);
  EXPECT_NEAR(q[1], 22, 1e-12);
  EXPECT_NEAR(q[2], 27, 1e-12);
  // The origin: −C = (−1 −2 −3); SR⁻¹ (−1 −3 2); S (−2 −9 8); SR (−2 −8 −9); R (8 −2 −9);
  // + C (9 0 −6); + T (19 20 24).
  const double o[3] = {0, 0, 0};
  apply(m, o, q);
  EXPECT_NEAR(q[0], 19, 1e-12);
  EXPECT_NEAR(q[1], 20, 1e-12);
  EXPECT_NEAR(q[2], 24, 1e-12);
  // The identity fields give the identity.
  const double id[kNodeFields] = {0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0};
  const Mat4d e = transformMatrix(id);
  for (int i = 0; i < 16; ++i) EXPECT_DOUBLE_EQ(e.m[i], Mat4d{}.m[i]);
}

TEST(AnimationTransform, AffineInverseUndoes) {
  const double f[kNodeFields] = {1, -2, 3, 0.3, 0.5, 0.8, 1.1, 2, 0.5, 3, 1, 1, 0, 0.7, 4, 5, 6};
  const Mat4d m = transformMatrix(f);
  const Mat4d r = multiply(m, affineInverse(m));
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(r.m[i], Mat4d{}.m[i], 1e-12) << i;
}

// ---- a hierarchy: an arm on a rotating base -------------------------------------------------

/// A base turning about +y from its rest angle 0.3 (keys 0 → π over a 4 s loop) and an arm on
/// it 2 m out along the base's x (the matrix above the arm), raised 1 m (its translation),
/// turning about +z from its rest 0.2 (keys 0 → π/2). The root's `above` is the up-axis and
/// unit of a Z-up model in centimetres, which the delta must carry.
AnimationSet armOnBase() {
  AnimationSet a;
  a.clocks.push_back(clock(4, true));
  const int base_rot = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 1, 0, 0, 0, 1, 0, float(kPi)}, 4, "BaseTurn");
  const int arm_rot = addCurve(a, CurveKind::Orientation, 0, {0, 1}, {0, 0, 1, 0, 0, 0, 1, float(kPi / 2)}, 4, "ArmLift");
  AnimNode base;
  base.name = "Base";
  base.rotation[0] = 0, base.rotation[1] = 1, base.rotation[2] = 0, base.rotation[3] = 0.3;
  AnimNode arm;
  arm.name = "Arm", arm.parent = 0;
  arm.above.m[12] = 2;
  arm.translation[1] = 1;
  arm.rotation[3] = 0.2;
  a.nodes = {base, arm};
  a.routes = {{base_rot, AnimField::Rotation, 0}, {arm_rot, AnimField::Rotation, 1}};
  return a;
}

/// The arm's local point p in the frame of the base (by hand: rotate about z by φ, then + (2 1 0)),
/// then turned about y by θ (x' = x cos θ + z sin θ, z' = −x sin θ + z cos θ).
void armPoint(double theta, double phi, const double* p, double* out) {
  const double bx = p[0] * std::cos(phi) - p[1] * std::sin(phi) + 2;
  const double by = p[0] * std::sin(phi) + p[1] * std::cos(phi) + 1;
  const double bz = p[2];
  out[0] = bx * std::cos(theta) + bz * std::sin(theta);
  out[1] = by;
  out[2] = -bx * std::sin(theta) + bz * std::cos(theta);
}

TEST(AnimationHierarchy, ArmOnARotatingBase) {
  const AnimationSet a = armOnBase();
  ASSERT_TRUE(animationProblems(a, 0, 0).empty());
  AnimPose pose;
  const double tip[3] = {1, 0, 0.5};
  for (double t : {0.0, 1.0, 1.7, 3.0, 5.0}) {
    evaluateAt(a, t, pose);
    const double f = clockFraction(a.clocks[0], t);
    const double theta = kPi * f, phi = kPi / 2 * f;
    double expect[3], got[3];
    armPoint(theta, phi, tip, expect);
    apply(pose.node_world[1], tip, got);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], expect[k], 1e-6) << "t " << t << " axis " << k;
  }
  // At t = 1 (fraction 1/4): the base at 45°, the arm at 22.5°; its origin at (2cos45°, 1, −2sin45°).
  evaluateAt(a, 1, pose);
  EXPECT_NEAR(pose.node_world[1].m[12], std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(pose.node_world[1].m[13], 1, 1e-6);
  EXPECT_NEAR(pose.node_world[1].m[14], -std::sqrt(2.0), 1e-6);
}

TEST(AnimationHierarchy, DeltaMovesRestPointsToTheirPlaceAtT) {
  AnimationSet a = armOnBase();
  // The root above: Z-up to Y-up (−90° about x) and centimetres to metres.
  Mat4d up;
  up.m[0] = 0.01, up.m[5] = 0, up.m[6] = -0.01, up.m[9] = 0.01, up.m[10] = 0;
  a.nodes[0].above = up;
  a.clocks[0].start_s = 0.5;  // rest before it
  AnimPose pose;
  const double tip[3] = {1, 0, 0.5};
  auto world = [&](double theta, double phi, double* out) {  // up · armPoint, by hand
    double b[3];
    armPoint(theta, phi, tip, b);
    out[0] = 0.01 * b[0], out[1] = 0.01 * b[2], out[2] = -0.01 * b[1];
  };
  double rest[3];
  world(0.3, 0.2, rest);
  for (double t : {0.0, 0.5, 1.3, 2.5, 4.5, 7.0}) {
    evaluateAt(a, t, pose);
    const double f = clockFraction(a.clocks[0], t);
    double expect[3], got[3];
    if (f < 0) std::copy(rest, rest + 3, expect);
    else world(kPi * f, kPi / 2 * f, expect);
    apply(pose.node_delta[1], rest, got);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], expect[k], 1e-8) << "t " << t << " axis " << k;
  }
  evaluateAt(a, 0.2, pose);  // not started: the delta is the identity
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(pose.node_delta[1].m[i], Mat4d{}.m[i], 1e-12);
  EXPECT_EQ(pose.curve_started[0], 0);
}

TEST(AnimationPose, PositionThroughARoute) {
  AnimationSet a;
  a.clocks = {clock(4, true), clock(4, false), clock(4, true, 2)};
  for (int k = 0; k < 3; ++k) {
    const int c = addCurve(a, CurveKind::Position, k, {0, 1}, {0, 0, 0, 10, 0, 0}, 3);
    AnimNode n;
    n.translation[0] = -5;  // the rest value
    a.nodes.push_back(n);
    a.routes.push_back({c, AnimField::Translation, k});
  }
  ASSERT_TRUE(animationProblems(a, 0, 0).empty());
  AnimPose p;
  evaluateAt(a, 1, p);
  EXPECT_NEAR(p.node_world[0].m[12], 2.5, 1e-12);
  EXPECT_NEAR(p.node_world[2].m[12], -5, 1e-12);  // starts at 2: rest
  EXPECT_NEAR(p.node_fields[2 * kNodeFields], -5, 1e-12);
  EXPECT_NEAR(p.node_delta[0].m[12], 7.5, 1e-12);  // from −5 to 2.5
  evaluateAt(a, 5, p);
  EXPECT_NEAR(p.node_world[0].m[12], 2.5, 1e-12);
  EXPECT_NEAR(p.node_world[1].m[12], 10, 1e-12);  // stopped at 10
  EXPECT_NEAR(p.node_world[2].m[12], 7.5, 1e-12);
  evaluateAt(a, 100, p);
  EXPECT_NEAR(p.node_world[1].m[12], 10, 1e-12);
  // The last of two routes to one field wins.
  const int other = addCurve(a, CurveKind::Position, 0, {0, 1}, {0, 3, 0, 0, 3, 0}, 3);
  a.routes.push_back({other, AnimField::Translation, 0});
  evaluateAt(a, 1, p);
  EXPECT_NEAR(p.node_world[0].m[12], 0, 1e-12);
  EXPECT_NEAR(p.node_world[0].m[13], 3, 1e-12);
}

TEST(AnimationPose, SwitchesShowTheChoiceAtT) {
  AnimationSet a;
  a.clocks.push_back(clock(4, false, 1));
  const int c = addCurve(a, CurveKind::Integer, 0, {0, 0.5f, 0.75f}, {0, 1, 5}, 1, "Blink");
  AnimSwitch s;
  s.rest_choice = 0, s.members = {{0, 1}, {1, 2}}, s.name = "Lamp";
  a.switches.push_back(s);
  a.routes.push_back({c, AnimField::WhichChoice, 0});
  a.object_node = {-1, -1, -1, -1};
  ASSERT_TRUE(animationProblems(a, 4, 0).empty());
  AnimPose p;
  evaluateAt(a, 0, p);  // before the start: the rest choice
  EXPECT_EQ(p.object_visible, (std::vector<std::uint8_t>{1, 1, 0, 1}));
  evaluateAt(a, 3, p);  // fraction 0.5: choice 1
  EXPECT_EQ(p.object_visible, (std::vector<std::uint8_t>{1, 0, 1, 1}));
  EXPECT_FALSE(objectVisible(p, 1));
  EXPECT_TRUE(objectVisible(p, 3));
  evaluateAt(a, 9, p);  // choice 5: none of the switch's
  EXPECT_EQ(p.object_visible, (std::vector<std::uint8_t>{1, 0, 0, 1}));
  EXPECT_EQ(p.switch_choice[0], 5);
}

TEST(AnimationPose, MaterialsAtT) {
  AnimationSet a;
  a.clocks.push_back(clock(2, false));
  const int col = addCurve(a, CurveKind::Color, 0, {0, 1}, {0, 0, 0, 2, 1, -1}, 3, "Glow");
  const int tr = addCurve(a, CurveKind::Scalar, 0, {0, 1}, {0, 0.8f}, 1, "Fade");
  a.routes = {{col, AnimField::EmissiveColor, 1}, {tr, AnimField::Transparency, 1}};
  ASSERT_TRUE(animationProblems(a, 0, 2).empty());
  std::vector<Material> rest(2), out;
  rest[1].texture_file = "a.png";
  AnimPose p;
  evaluateAt(a, 1, p);
  materialsAt(a, p, rest, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[1].emissive.x, 1.0, 1e-6);  // 1 (of 0 → 2)
  EXPECT_NEAR(out[1].emissive.y, 0.5, 1e-6);
  EXPECT_NEAR(out[1].emissive.z, 0.0, 1e-6);  // −0.5 clamped
  EXPECT_NEAR(out[1].transparency, 0.4, 1e-6);
  EXPECT_EQ(out[1].texture_file, "a.png");
  EXPECT_EQ(out[0].emissive.x, rest[0].emissive.x);
  evaluateAt(a, 5, p);
  materialsAt(a, p, rest, out);
  EXPECT_EQ(out[1].emissive.x, 1.0f);  // 2 clamped
  EXPECT_EQ(out[1].emissive.y, 1.0f);
}

// ---- determinism and allocation --------------------------------------------------------------

/// A set with every kind of thing in it: the arm, a not-yet-started clock, a switch.
AnimationSet mixedSet() {
  AnimationSet a = armOnBase();
  a.clocks.push_back(clock(3, true, 6, 20));
  const int late = addCurve(a, CurveKind::Position, 1, {0, 0.5f, 1}, {0, 0, 0, 1, 2, 3, 0, 0, 0}, 3, "Late");
  a.routes.push_back({late, AnimField::Translation, 1});
  const int seq = addCurve(a, CurveKind::Integer, 1, {0, 0.5f}, {1, 0}, 1);
  AnimSwitch s;
  s.members = {{0, 0}, {1, 1}};
  a.switches.push_back(s);
  a.routes.push_back({seq, AnimField::WhichChoice, 0});
  a.object_node = {0, 1, -1};
  addCurve(a, CurveKind::Normal, 1, {0, 1}, {1, 0, 0, 0, 1, 0}, 3);
  return a;
}

template <class T>
void appendBytes(std::string& s, const std::vector<T>& v) {
  s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
std::string bytes(const AnimPose& p) {
  std::string s;
  appendBytes(s, p.node_world), appendBytes(s, p.node_delta), appendBytes(s, p.curve_value);
  appendBytes(s, p.curve_offset), appendBytes(s, p.curve_started), appendBytes(s, p.object_visible);
  appendBytes(s, p.node_fields), appendBytes(s, p.switch_choice);
  return s;
}

TEST(AnimationPose, AnyOrderGivesTheSameBytes) {
  const AnimationSet a = mixedSet();
  ASSERT_TRUE(animationProblems(a, 3, 0).empty());
  std::vector<double> times;
  for (int i = 0; i < 60; ++i) times.push_back(i * 0.41);  // before, during and after the late clock
  std::vector<std::string> in_order;
  for (double t : times) {
    AnimPose fresh;
    evaluateAt(a, t, fresh);
    in_order.push_back(bytes(fresh));
  }
  std::mt19937 rng(7);
  std::vector<std::size_t> order(times.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  AnimPose reused;
  for (std::size_t i : order) {
    evaluateAt(a, times[i], reused);
    EXPECT_EQ(bytes(reused), in_order[i]) << "t " << times[i];
  }
  EXPECT_NE(in_order[3], in_order[20]);  // the poses do differ over time
}

TEST(AnimationPose, NoAllocationOnceSized) {
  const AnimationSet a = mixedSet();
  AnimPose p;
  evaluateAt(a, 0.3, p);
  const void* data[] = {p.node_world.data(), p.node_delta.data(), p.curve_value.data(), p.object_visible.data(),
                        p.node_fields.data()};
  g_allocations = 0;
  g_count = true;
  for (int i = 0; i < 100; ++i) evaluateAt(a, i * 0.37, p);
  g_count = false;
  EXPECT_EQ(g_allocations.load(), 0);
  const void* after[] = {p.node_world.data(), p.node_delta.data(), p.curve_value.data(), p.object_visible.data(),
                         p.node_fields.data()};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(data[i], after[i]) << i;
  // The counter does count: sizing a fresh pose allocates.
  g_count = true;
  AnimPose fresh;
  evaluateAt(a, 1, fresh);
  g_count = false;
  EXPECT_GT(g_allocations.load(), 0);
}

// ---- problems --------------------------------------------------------------------------------

/// Runs animationProblems on the arm set after `spoil`: one message, containing `part`.
void expectProblem(void (*spoil)(AnimationSet&), const std::string& part, std::size_t objects = 0,
                   std::size_t materials = 0) {
  AnimationSet a = armOnBase();
  spoil(a);
  const auto p = animationProblems(a, objects, materials);
  std::string all;
  for (const auto& s : p) all += s + "\n";
  EXPECT_EQ(p.size(), 1u) << all;
  EXPECT_NE(all.find(part), std::string::npos) << "expected \"" << part << "\" in:\n" << all;
}

TEST(AnimationProblems, ValidSetsHaveNone) {
  EXPECT_TRUE(animationProblems(armOnBase(), 0, 0).empty());
  EXPECT_TRUE(animationProblems(mixedSet(), 3, 0).empty());
  EXPECT_TRUE(animationProblems(AnimationSet{}, 5, 5).empty());
}

TEST(AnimationProblems, EachCheckNamesItsThing) {
  expectProblem([](AnimationSet& a) { a.clocks[0].cycle_s = 0; }, "\"Timer\": cycleInterval");
  expectProblem([](AnimationSet& a) { a.clocks[0].cycle_s = -1; }, "is not > 0");
  expectProblem([](AnimationSet& a) { a.clocks[0].start_s = std::nan(""); }, "startTime");
  expectProblem([](AnimationSet& a) { a.keys[1] = 0.5f, a.keys[0] = 0.7f; }, "OrientationInterpolator \"BaseTurn\": key 1 (0.500000) is less than the key before it");
  expectProblem([](AnimationSet& a) { a.keys[3] = 1.5f; }, "\"ArmLift\": key 1 (1.500000) is outside [0, 1]");
  expectProblem([](AnimationSet& a) { a.values.pop_back(); }, "\"ArmLift\": its 2 keys need 8 values");
  expectProblem([](AnimationSet& a) { a.values[2] = INFINITY; }, "\"BaseTurn\": value 2 is not a finite");
  expectProblem([](AnimationSet& a) { a.curves[0].key_count = 5; }, "\"BaseTurn\": 5 keys");
  expectProblem([](AnimationSet& a) { a.curves[1].clock = 3; }, "\"ArmLift\": its clock 3 does not exist");
  expectProblem([](AnimationSet& a) { a.curves[1].width = 3; }, "\"ArmLift\": 3 floats a key, not 4");
  expectProblem([](AnimationSet& a) {
                addCurve(a, CurveKind::Coordinate, 0, {0}, {1, 2, 3, 4}, 4, "Wobble");
              }, "CoordinateInterpolator \"Wobble\": 4 floats a key, not a positive multiple of 3");
  expectProblem([](AnimationSet& a) { a.routes[1].target = 2; }, "route #1 from OrientationInterpolator \"ArmLift\": its target 2 of field rotation does not exist");
  expectProblem([](AnimationSet& a) { a.routes[0].field = AnimField::Translation; }, "\"BaseTurn\": field translation does not take a OrientationInterpolator's value");
  expectProblem([](AnimationSet& a) { a.routes[0].field = AnimField::DiffuseColor; }, "field diffuseColor does not take", 0, 3);
  expectProblem([](AnimationSet& a) { a.routes[0].field = AnimField::DiffuseColor; }, "its target 0 of field diffuseColor does not exist", 0, 0);
  expectProblem([](AnimationSet& a) { a.routes[0].field = AnimField::WhichChoice; }, "field whichChoice does not exist");
  expectProblem([](AnimationSet& a) { a.routes[0].curve = 9; }, "route #0: its curve 9 does not exist");
  expectProblem([](AnimationSet& a) { std::swap(a.nodes[0], a.nodes[1]), a.nodes[1].parent = -1, a.nodes[0].parent = 1; }, "Transform \"Arm\": its parent 1 does not come before it");
  expectProblem([](AnimationSet& a) { a.nodes[1].parent = 1; }, "\"Arm\": its parent 1");
  expectProblem([](AnimationSet& a) { a.nodes[0].above.m[3] = NAN; }, "\"Base\": a field or the matrix");
  expectProblem([](AnimationSet& a) { a.object_node = {0, 1}; }, "object_node has 2 entries for 3 objects", 3);
  expectProblem([](AnimationSet& a) { a.object_node = {0, 2}; }, "object #1: its node 2 does not exist", 2);
  expectProblem([](AnimationSet& a) {
                AnimSwitch s;
                s.name = "Lamp", s.members = {{0, 7}};
                a.switches.push_back(s);
              }, "Switch \"Lamp\": member object 7 does not exist", 3);
  expectProblem([](AnimationSet& a) { a.curves[0].name.clear(); a.clocks[0].cycle_s = 1; a.keys[0] = -1; }, "OrientationInterpolator #0: key 0");
}

}  // namespace
}  // namespace tourgen
