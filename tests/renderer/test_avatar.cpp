// The guide's avatar: its size, orientation, walk cycle and mesh hygiene.
#include "tourgen/renderer/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace tourgen {
namespace {

constexpr double kPi = 3.14159265358979323846;

using P3 = std::array<double, 3>;

P3 vertex(const std::vector<float>& v, std::size_t i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 cross(const P3& a, const P3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
P3 forward(double heading_rad) { return {std::cos(heading_rad), 0, -std::sin(heading_rad)}; }
P3 leftOf(double heading_rad) { return {-std::sin(heading_rad), 0, -std::cos(heading_rad)}; }

AvatarPose pose(double x, double y, double z, double heading, double phase = 0, double stride = 0) {
  AvatarPose p;
  p.x_m = x, p.y_m = y, p.z_m = z, p.heading_rad = heading, p.phase_rad = phase, p.stride = stride;
  return p;
}

/// The vertices of the triangles of `part` (all parts when `any`).
std::vector<P3> vertices(const AvatarMesh& m, AvatarPart part, bool any = false) {
  std::vector<P3> out;
  for (std::size_t t = 0; t < m.triangleCount(); ++t)
    if (any || m.parts[t] == part)
      for (int k = 0; k < 3; ++k) out.push_back(vertex(m.positions, 3 * t + k));
  return out;
}
std::vector<P3> allVertices(const AvatarMesh& m) { return vertices(m, AvatarPart::Skin, true); }

struct Box {
  P3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
};
Box bounds(const std::vector<P3>& vs) {
  Box b;
  for (const P3& v : vs)
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], v[a]), b.hi[a] = std::max(b.hi[a], v[a]);
  return b;
}
P3 mean(const std::vector<P3>& vs) {
  P3 c{0, 0, 0};
  for (const P3& v : vs)
    for (int a = 0; a < 3; ++a) c[a] += v[a] / double(vs.size());
  return c;
}

/// Whether every point of `a`, mirrored through the plane through `origin` with unit
/// normal `n`, lies within `tol_m` of some point of `b`.
bool mirrorsInto(const std::vector<P3>& a, const std::vector<P3>& b, const P3& origin, const P3& n, double tol_m) {
  std::vector<P3> sorted = b;
  std::sort(sorted.begin(), sorted.end());
  for (const P3& p : a) {
    const double d = dot(sub(p, origin), n);
    const P3 q{p[0] - 2 * d * n[0], p[1] - 2 * d * n[1], p[2] - 2 * d * n[2]};
    auto it = std::lower_bound(sorted.begin(), sorted.end(), P3{q[0] - tol_m, -1e30, -1e30});
    bool found = false;
    for (; it != sorted.end() && (*it)[0] <= q[0] + tol_m && !found; ++it)
      found = std::fabs((*it)[1] - q[1]) <= tol_m && std::fabs((*it)[2] - q[2]) <= tol_m;
    if (!found) return false;
  }
  return true;
}

/// The shoe vertices on the figure's left (`left`) or right side.
std::vector<P3> shoe(const AvatarMesh& m, const AvatarPose& p, bool left) {
  std::vector<P3> out;
  const P3 origin{p.x_m, p.y_m, p.z_m};
  for (const P3& v : vertices(m, AvatarPart::Shoes))
    if ((dot(sub(v, origin), leftOf(p.heading_rad)) > 0) == left) out.push_back(v);
  return out;
}

TEST(Avatar, ArraysMatchAndTriangleCountIsModest) {
  for (double stride : {0.0, 1.0}) {
    const AvatarMesh m = buildAvatar(pose(0, 0, 0, 0, 0.4, stride));
    EXPECT_GE(m.triangleCount(), 500u);
    EXPECT_LE(m.triangleCount(), 5000u);
    EXPECT_EQ(m.positions.size(), 9 * m.triangleCount());
    EXPECT_EQ(m.normals.size(), 9 * m.triangleCount());
  }
}

TEST(Avatar, StandingBoundingBoxIsPersonSized) {
  for (double height : {1.55, 1.75, 1.95}) {
    const AvatarPose p = pose(3.5, 0.4, -2.0, 0);
    const Box b = bounds(allVertices(buildAvatar(p, height)));
    EXPECT_NEAR(b.hi[1] - b.lo[1], height, 0.02 * height) << height;
    EXPECT_NEAR(b.lo[1], p.y_m, 0.01) << height;
    // Heading 0 faces +x: x is the depth, z the width.
    EXPECT_LT(b.hi[2] - b.lo[2], 0.8 * height / 1.75);
    EXPECT_GT(b.hi[2] - b.lo[2], 0.3 * height / 1.75);
    EXPECT_LT(b.hi[0] - b.lo[0], 0.6 * height / 1.75);
    EXPECT_GT(b.hi[0] - b.lo[0], 0.15 * height / 1.75);
    // Centred on the pose point.
    EXPECT_NEAR(0.5 * (b.lo[2] + b.hi[2]), p.z_m, 0.01);
    EXPECT_NEAR(0.5 * (b.lo[0] + b.hi[0]), p.x_m, 0.1);
  }
}

TEST(Avatar, NormalsAreUnitAndAgreeWithTheWinding) {
  for (const AvatarPose& p : {pose(0, 0, 0, 0), pose(1, 0, 2, 2.2, 1.1, 1.0), pose(0, 0, 0, -0.7, 4.0, 0.6)}) {
    const AvatarMesh m = buildAvatar(p);
    ASSERT_GT(m.triangleCount(), 0u);
    std::size_t agree = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
      const P3 a = vertex(m.positions, 3 * t), b = vertex(m.positions, 3 * t + 1), c = vertex(m.positions, 3 * t + 2);
      const P3 face = cross(sub(b, a), sub(c, a));
      bool ok = std::sqrt(dot(face, face)) > 0;
      for (int k = 0; k < 3; ++k) {
        const P3 n = vertex(m.normals, 3 * t + k);
        EXPECT_NEAR(std::sqrt(dot(n, n)), 1.0, 1e-4) << "triangle " << t;
        ok = ok && dot(face, n) > 0;
      }
      agree += ok;
    }
    EXPECT_GT(double(agree), 0.99 * double(m.triangleCount()));
  }
}

TEST(Avatar, FacesItsHeading) {
  for (double h : {0.0, 0.6, kPi / 2, 2.5, kPi, -1.2}) {
    const AvatarPose p = pose(-1.0, 0.0, 4.0, h);
    const AvatarMesh m = buildAvatar(p);
    const P3 f = forward(h), l = leftOf(h), centre = mean(allVertices(m));
    // The shoes reach out in front: their centre lies ahead of the body's, on its axis.
    const P3 shoes = mean(vertices(m, AvatarPart::Shoes));
    EXPECT_GT(dot(sub(shoes, centre), f), 0.02) << h;
    EXPECT_NEAR(dot(sub(shoes, centre), l), 0.0, 0.01) << h;
    // The face (skin above the shoulders) reaches further forward than back: the nose.
    double front = -1e30, back = -1e30;
    const P3 axis{p.x_m, 0, p.z_m};
    for (const P3& v : vertices(m, AvatarPart::Skin))
      if (v[1] > 1.5) front = std::max(front, dot(sub(v, axis), f)), back = std::max(back, -dot(sub(v, axis), f));
    EXPECT_GT(front, back + 0.02) << h;
  }
}

TEST(Avatar, TurningTheHeadingRotatesTheMesh) {
  const AvatarMesh base = buildAvatar(pose(0, 0, 0, 0, 0.9, 0.8));
  for (double h : {0.4, kPi / 2, -2.0}) {
    const AvatarMesh m = buildAvatar(pose(0, 0, 0, h, 0.9, 0.8));
    ASSERT_EQ(m.triangleCount(), base.triangleCount());
    const double c = std::cos(h), s = std::sin(h);
    double worst = 0;
    for (std::size_t i = 0; i < base.positions.size() / 3; ++i)
      for (const std::vector<float>* v : {&base.positions, &base.normals}) {
        const P3 a = vertex(*v, i), b = vertex(v == &base.positions ? m.positions : m.normals, i);
        const P3 r{c * a[0] + s * a[2], a[1], -s * a[0] + c * a[2]};  // about +Y: +x -> (c, 0, -s)
        worst = std::max(worst, std::sqrt(dot(sub(r, b), sub(r, b))));
      }
    EXPECT_LT(worst, 1e-5) << h;
  }
}

TEST(Avatar, StandingIsMirrorSymmetric) {
  for (double h : {0.0, 1.0}) {
    const AvatarPose p = pose(2, 0, 1, h);
    const std::vector<P3> vs = allVertices(buildAvatar(p));
    EXPECT_TRUE(mirrorsInto(vs, vs, {p.x_m, p.y_m, p.z_m}, leftOf(h), 1e-4)) << h;
  }
  // ...and the check has teeth: mid-stride is not.
  const std::vector<P3> walking = allVertices(buildAvatar(pose(0, 0, 0, 0, kPi / 2, 1)));
  EXPECT_FALSE(mirrorsInto(walking, walking, {0, 0, 0}, leftOf(0), 1e-4));
}

TEST(Avatar, StandingIgnoresThePhase) {
  const AvatarMesh a = buildAvatar(pose(0, 0, 0, 0.3, 0.0, 0.0)), b = buildAvatar(pose(0, 0, 0, 0.3, 2.1, 0.0));
  EXPECT_EQ(a.positions, b.positions);
}

TEST(Avatar, WalkingFeetAreAStepApart) {
  const double h = 0.8;
  double lead[2] = {0, 0};
  int i = 0;
  for (double phase : {kPi / 2, 3 * kPi / 2}) {
    const AvatarPose p = pose(1, 0, 1, h, phase, 1.0);
    const AvatarMesh m = buildAvatar(p);
    const P3 left = mean(shoe(m, p, true)), right = mean(shoe(m, p, false));
    lead[i] = dot(sub(left, right), forward(h));
    EXPECT_GT(std::fabs(lead[i]), 0.3) << phase;
    EXPECT_LT(std::fabs(lead[i]), 0.9) << phase;
    // Still standing on the floor, no taller than standing.
    const Box b = bounds(allVertices(m));
    EXPECT_NEAR(b.lo[1], p.y_m, 0.01) << phase;
    EXPECT_LT(b.hi[1], 1.75 + 1e-3) << phase;
    ++i;
  }
  EXPECT_LT(lead[0] * lead[1], 0) << "the leading foot alternates";
  // Standing, the feet are side by side.
  const AvatarPose still = pose(1, 0, 1, h);
  const AvatarMesh m = buildAvatar(still);
  EXPECT_NEAR(dot(sub(mean(shoe(m, still, true)), mean(shoe(m, still, false))), forward(h)), 0, 1e-3);
}

TEST(Avatar, LegsSwapHalfACycleLater) {
  const AvatarPose p0 = pose(0, 0, 0, 0, 0.0, 1.0), p1 = pose(0, 0, 0, 0, kPi, 1.0);
  const std::vector<P3> a = allVertices(buildAvatar(p0)), b = allVertices(buildAvatar(p1));
  // Phase 0 is itself lopsided (one leg swings through) ...
  const AvatarMesh m0 = buildAvatar(p0);
  const P3 l0 = mean(shoe(m0, p0, true)), r0 = mean(shoe(m0, p0, false));
  EXPECT_GT(std::fabs(l0[0] - r0[0]) + std::fabs(l0[1] - r0[1]), 0.03);
  EXPECT_FALSE(mirrorsInto(a, a, {0, 0, 0}, leftOf(0), 1e-4));
  // ... and phase pi is its mirror image.
  EXPECT_TRUE(mirrorsInto(a, b, {0, 0, 0}, leftOf(0), 1e-4));
  EXPECT_TRUE(mirrorsInto(b, a, {0, 0, 0}, leftOf(0), 1e-4));
}

TEST(Avatar, PelvisBobsSlightlyWhileAFootStaysOnTheFloor) {
  double lo = 1e30, hi = -1e30;
  for (int k = 0; k < 24; ++k) {
    const Box b = bounds(allVertices(buildAvatar(pose(0, 0.3, 0, 0, 2 * kPi * k / 24, 1.0))));
    EXPECT_NEAR(b.lo[1], 0.3, 0.01) << k;
    EXPECT_LT(b.hi[1] - 0.3, 1.75 + 1e-3) << k;  // never taller than standing
    lo = std::min(lo, b.hi[1]), hi = std::max(hi, b.hi[1]);
  }
  EXPECT_GT(hi - lo, 0.005);
  EXPECT_LT(hi - lo, 0.08);
}

TEST(Avatar, MovingThePoseTranslatesTheMeshExactly) {
  for (double stride : {0.0, 1.0}) {
    const AvatarMesh a = buildAvatar(pose(0, 0, 0, 1.1, 0.7, stride));
    const AvatarMesh b = buildAvatar(pose(3.25, -0.5, -6.75, 1.1, 0.7, stride));
    ASSERT_EQ(a.triangleCount(), b.triangleCount());
    const P3 d{3.25, -0.5, -6.75};
    double worst = 0;
    for (std::size_t i = 0; i < a.positions.size() / 3; ++i) {
      const P3 pa = vertex(a.positions, i), pb = vertex(b.positions, i);
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(pb[k] - pa[k] - d[k]));
    }
    EXPECT_LT(worst, 2e-5);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.parts, b.parts);
  }
}

TEST(Avatar, HeightScalesTheFigure) {
  const Box small = bounds(allVertices(buildAvatar(pose(0, 0, 0, 0), 1.5)));
  const Box tall = bounds(allVertices(buildAvatar(pose(0, 0, 0, 0), 2.0)));
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR((tall.hi[a] - tall.lo[a]) / (small.hi[a] - small.lo[a]), 2.0 / 1.5, 0.01) << a;
}

TEST(Avatar, IsDeterministic) {
  const AvatarPose p = pose(1.5, 0.2, -3, 0.9, 2.3, 0.7);
  const AvatarMesh a = buildAvatar(p), b = buildAvatar(p);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.parts, b.parts);
}

TEST(Avatar, EveryPartAppearsWithItsColour) {
  const AvatarMesh m = buildAvatar(pose(0, 0, 0, 0));
  int count[kAvatarParts] = {};
  for (AvatarPart part : m.parts) ++count[int(part)];
  for (int i = 0; i < kAvatarParts; ++i) EXPECT_GT(count[i], 0) << i;
  // The vest covers the chest: shirt at the body centre height, in front.
  const Box shirt = bounds(vertices(m, AvatarPart::Shirt));
  EXPECT_LT(shirt.lo[1], 1.1);
  EXPECT_GT(shirt.hi[1], 1.35);
  const Box trousers = bounds(vertices(m, AvatarPart::Trousers)), hair = bounds(vertices(m, AvatarPart::Hair));
  EXPECT_LT(trousers.hi[1], shirt.hi[1]);
  EXPECT_GT(hair.lo[1], 1.5);

  float c[kAvatarParts][3];
  for (int i = 0; i < kAvatarParts; ++i) {
    avatarColour(AvatarPart(i), c[i]);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(c[i][k] >= 0 && c[i][k] <= 1) << i;
  }
  const float* vest = c[int(AvatarPart::Shirt)];
  EXPECT_GT(vest[0], 0.8f);  // bright orange-yellow
  EXPECT_GT(vest[1], 0.3f);
  EXPECT_LT(vest[2], 0.2f);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(c[int(AvatarPart::Shoes)][k], 0.1f);
    EXPECT_LT(c[int(AvatarPart::Trousers)][k], 0.2f);
  }
  const float* trousers_rgb = c[int(AvatarPart::Trousers)];
  EXPECT_GT(trousers_rgb[2], trousers_rgb[0]);  // blue-grey
}

TEST(Avatar, NonPositiveHeightGivesNoMesh) {
  EXPECT_EQ(buildAvatar(pose(0, 0, 0, 0), 0.0).triangleCount(), 0u);
  EXPECT_EQ(buildAvatar(pose(0, 0, 0, 0), -1.0).triangleCount(), 0u);
}

}  // namespace
}  // namespace tourgen
