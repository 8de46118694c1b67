// The exact 3D audit (audit3d.h): segments grazing edges, lying in faces and a hair off
// them, through zero-thickness walls, degenerate triangles, zero-length segments, camera
// bodies touching walls and ceilings, the height range, the memory refusal, and the tie
// to the height columns: where the columns call a line or a body clear, so does the audit.
// Coordinates are binary fractions where a boundary is tested, so "exactly touching" is
// exact in the floats the scene holds.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "layout/synthetic.h"
#include "tourgen/base/limits.h"
#include "tourgen/layout/audit3d.h"
#include "tourgen/layout/height_columns.h"

namespace tourgen {
namespace {

using test::addBox;
using test::addObject;
using test::addQuad;
using test::addTriangle;

TriangleAudit audit(const Scene& s, TriangleAuditOptions o = {}) {
  Diagnostics diag;
  auto a = buildTriangleAudit(s, o, diag);
  EXPECT_TRUE(a) << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "");
  if (!a) std::abort();
  return std::move(*a);
}

/// A closed unit box [0, 1]^3 and a zero-thickness wall: the quad x = 3, y in [0, 2],
/// z in [-1, 1].
Scene boxAndWall() {
  Scene s;
  s.source_path = "box-and-wall";
  addBox(s, "Box", {0, 0, 0}, {1, 1, 1});
  const uint32_t w = addObject(s, "Wall");
  addQuad(s, w, {3, 0, -1}, {3, 0, 1}, {3, 2, 1}, {3, 2, -1});
  return s;
}

constexpr double kHair = 1.0 / (1 << 20);  // about 1e-6, exact in binary

TEST(TriangleAudit, GrazingABoxEdgeCountsAsAHit) {
  const TriangleAudit a = audit(boxAndWall());
  EXPECT_EQ(a.triangleCount(), 14u);
  EXPECT_EQ(a.degenerateCount(), 0u);
  // y = 2 - x touches the box only along its top +x edge (x = 1, y = 1): touching is a hit.
  EXPECT_FALSE(a.segmentClear({0, 2, 0.5}, {2, 0, 0.5}));
  // Raised by a hair, it passes over the edge.
  EXPECT_TRUE(a.segmentClear({0, 2 + kHair, 0.5}, {2, kHair, 0.5}));
  // Touching only the corner vertex (1, 1, 1) at its middle, and a hair above it.
  EXPECT_FALSE(a.segmentClear({0, 2, 2}, {2, 0, 0}));
  EXPECT_TRUE(a.segmentClear({0, 2 + kHair, 2}, {2, kHair, 0}));
  EXPECT_FALSE(a.segmentClear({2, 2, 2}, {1, 1, 1}));  // ending on it
}

TEST(TriangleAudit, ParallelToAFaceAtDistanceZeroAndOneBillionth) {
  const TriangleAudit a = audit(boxAndWall());
  EXPECT_FALSE(a.segmentClear({-1, 1, 0.5}, {2, 1, 0.5}));  // in the top face's plane, across it
  EXPECT_FALSE(a.segmentClear({0.25, 1, 0.25}, {0.75, 1, 0.75}));  // inside the face, along its diagonal
  EXPECT_TRUE(a.segmentClear({-1, 1 + 1e-9, 0.5}, {2, 1 + 1e-9, 0.5}));
  EXPECT_TRUE(a.segmentClear({1.5, 1, 0.5}, {2.5, 1, 0.5}));  // in the plane, beside the face
  // 1e-9 below the top, across the box: through its side faces.
  EXPECT_FALSE(a.segmentClear({-1, 1 - 1e-9, 0.5}, {2, 1 - 1e-9, 0.5}));
  // The audit sees surfaces: a segment wholly inside the closed box meets no triangle.
  EXPECT_TRUE(a.segmentClear({0.25, 0.5, 0.5}, {0.75, 0.5, 0.5}));
}

TEST(TriangleAudit, ThroughAZeroThicknessWall) {
  const TriangleAudit a = audit(boxAndWall());
  EXPECT_FALSE(a.segmentClear({2, 1, 0}, {4, 1, 0}));
  EXPECT_FALSE(a.segmentClear({2, 1, 0.5}, {4, 1, -0.5}));  // across its diagonal (both triangles' edge)
  EXPECT_FALSE(a.segmentClear({2, 1, 0}, {3, 1, 0}));       // ending on it
  EXPECT_TRUE(a.segmentClear({2, 1, 0}, {3 - kHair, 1, 0}));
  EXPECT_FALSE(a.segmentClear({2, 2, 0}, {4, 2, 0}));  // across its top edge
  EXPECT_TRUE(a.segmentClear({2, 2 + 1e-9, 0}, {4, 2 + 1e-9, 0}));
  EXPECT_FALSE(a.segmentClear({2, 1, 1}, {4, 1, 1}));  // across its side edge z = 1
  EXPECT_TRUE(a.segmentClear({2, 1, 1 + 1e-9}, {4, 1, 1 + 1e-9}));
  EXPECT_TRUE(a.segmentClear({3 + kHair, 0, -1}, {3 + kHair, 2, 1}));  // beside it, parallel
}

TEST(TriangleAudit, DegenerateTrianglesAreTheirSegmentsAndPoints) {
  Scene s;
  s.source_path = "degenerate";
  const uint32_t o = addObject(s, "Degenerate");
  addTriangle(s, o, {0, 1, 0}, {1, 1, 0}, {2, 1, 0});  // collinear, middle vertex second: x in [0, 2]
  addTriangle(s, o, {5, 1, 0}, {4, 1, 0}, {4, 1, 0});  // two equal vertices: x in [4, 5]
  addTriangle(s, o, {8, 1, 0}, {8, 1, 0}, {8, 1, 0});  // a point
  const TriangleAudit a = audit(s);
  EXPECT_EQ(a.triangleCount(), 0u);
  EXPECT_EQ(a.degenerateCount(), 3u);
  EXPECT_FALSE(a.segmentClear({0.5, 0, 0}, {0.5, 2, 0}));  // across the first segment
  EXPECT_FALSE(a.segmentClear({2, 0, 0}, {2, 2, 0}));      // across its end
  EXPECT_TRUE(a.segmentClear({2 + kHair, 0, 0}, {2 + kHair, 2, 0}));
  EXPECT_FALSE(a.segmentClear({-1, 1, 0}, {0, 1, 0}));      // collinear, ending on its end
  EXPECT_TRUE(a.segmentClear({-1, 1, 0}, {-kHair, 1, 0}));  // collinear, short of it
  EXPECT_FALSE(a.segmentClear({4.5, 1, -1}, {4.5, 1, 1}));
  EXPECT_FALSE(a.segmentClear({4, 0, 0}, {4, 2, 0}));
  EXPECT_TRUE(a.segmentClear({4 - kHair, 0, 0}, {4 - kHair, 2, 0}));
  EXPECT_FALSE(a.segmentClear({7, 0, 0}, {9, 2, 0}));  // through the point
  EXPECT_TRUE(a.segmentClear({7, 0, 0}, {9, 2 + kHair, 0}));
  EXPECT_FALSE(a.segmentClear({8, 1, 0}, {8, 1, 0}));  // zero length, on the point
  EXPECT_FALSE(a.segmentClear({1.5, 1, 0}, {1.5, 1, 0}));
  EXPECT_TRUE(a.segmentClear({3, 1, 0}, {3, 1, 0}));
  EXPECT_FALSE(a.cylinderClear(8.25, 0, 0.25, 0, 1));  // a body touching the point
  EXPECT_TRUE(a.cylinderClear(8.25 + kHair, 0, 0.25, 0, 1));
  // Between the two segments (ends at x = 2 and x = 4, y = 1): radius 1 touches both.
  EXPECT_FALSE(a.cylinderClear(3, 0, 1, 1, 2));
  EXPECT_TRUE(a.cylinderClear(3, 0, 1 - kHair, 1, 2));
  EXPECT_TRUE(a.cylinderClear(3, 0, 1, 1 + kHair, 2));  // the slab just above them
}

TEST(TriangleAudit, ZeroLengthSegmentsArePoints) {
  const TriangleAudit a = audit(boxAndWall());
  EXPECT_FALSE(a.segmentClear({0.5, 1, 0.5}, {0.5, 1, 0.5}));  // on the top face
  EXPECT_FALSE(a.segmentClear({1, 1, 0.5}, {1, 1, 0.5}));      // on an edge
  EXPECT_FALSE(a.segmentClear({1, 1, 1}, {1, 1, 1}));          // on a vertex
  EXPECT_TRUE(a.segmentClear({0.5, 1 + 1e-9, 0.5}, {0.5, 1 + 1e-9, 0.5}));
  EXPECT_TRUE(a.segmentClear({0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}));  // inside the box, off its faces
  EXPECT_FALSE(a.segmentClear({3, 0.5, 0}, {3, 0.5, 0}));         // on the wall
}

TEST(TriangleAudit, CylinderTouchingAWallOrACeilingIsNotClear) {
  Scene s = boxAndWall();
  addBox(s, "Conveyor", {5, 2.5, -1}, {7, 3, 1});
  const TriangleAudit a = audit(s);
  // The wall x = 3: a body of radius 0.5 at x = 2.5 touches it (bodyFree would call that free).
  EXPECT_FALSE(a.cylinderClear(2.5, 0, 0.5, 0.5, 1.5));
  EXPECT_TRUE(a.cylinderClear(2.5 - kHair, 0, 0.5, 0.5, 1.5));
  // Past the wall's side edge z = 1: the nearest point is the edge (3, y, 1).
  EXPECT_FALSE(a.cylinderClear(2.5, 1.5, 0.75, 0.5, 1.5));  // 0.5^2 + 0.5^2 = 0.5 <= 0.5625
  EXPECT_TRUE(a.cylinderClear(2.5, 1.5, 0.70703125, 0.5, 1.5));  // 0.49989... < 0.5
  // Above the wall's top y = 2, touching it from above, then a hair over it.
  EXPECT_FALSE(a.cylinderClear(3, 0, 0.25, 2, 2.25));
  EXPECT_TRUE(a.cylinderClear(3, 0, 0.25, 2 + kHair, 2.25));
  // Under the conveyor (its underside y = 2.5): the axis through the underside's interior.
  EXPECT_FALSE(a.cylinderClear(6, 0, 0.25, 1.5, 2.5));
  EXPECT_TRUE(a.cylinderClear(6, 0, 0.25, 1.5, 2.5 - kHair));
  EXPECT_FALSE(a.cylinderClear(6, 0, 0, 1.5, 2.75));  // radius 0: the vertical segment itself
  // Beside the box, on the floor: touching its face x = 1 and a hair off.
  EXPECT_FALSE(a.cylinderClear(1.25, 0.5, 0.25, 0, 2));
  EXPECT_TRUE(a.cylinderClear(1.25 + kHair, 0.5, 0.25, 0, 2));
  // Not "clear" where the question is malformed.
  EXPECT_FALSE(a.cylinderClear(2, 0, -1, 0, 1));
  EXPECT_FALSE(a.cylinderClear(2, 0, 0.1, 1, 0));
  EXPECT_FALSE(a.cylinderClear(std::nan(""), 0, 0.1, 0, 1));
  EXPECT_FALSE(a.segmentClear({std::nan(""), 0, 0}, {1, 1, 1}));
}

TEST(TriangleAudit, HeightRangeKeepsOnlyTrianglesInItAndRefusesQueriesOutside) {
  Scene s = boxAndWall();
  addBox(s, "Conveyor", {5, 2.5, -1}, {7, 3, 1});
  TriangleAuditOptions o;
  o.y_lo_m = 1.5, o.y_hi_m = 2.5;  // the wall, and the conveyor's underside (y = 2.5, closed)
  const TriangleAudit a = audit(s, o);
  EXPECT_EQ(a.triangleCount(), 2u + 2 + 4 * 2);  // wall, underside, the conveyor's four sides
  EXPECT_FALSE(a.segmentClear({2, 2, 0}, {4, 2, 0}));
  EXPECT_TRUE(a.segmentClear({-1, 2, 0.5}, {2, 2, 0.5}));
  EXPECT_FALSE(a.segmentClear({-1, 1, 0.5}, {2, 2, 0.5}));  // leaves the range: cannot know
  EXPECT_FALSE(a.cylinderClear(6, 0, 0.25, 1.5, 2.5));
  EXPECT_FALSE(a.cylinderClear(-2, 0, 0.25, 1, 2));  // leaves the range
  EXPECT_TRUE(a.cylinderClear(-2, 0, 0.25, 1.5, 2.5));

  Diagnostics diag;
  TriangleAuditOptions bad;
  bad.y_lo_m = 2, bad.y_hi_m = 1;
  EXPECT_FALSE(buildTriangleAudit(s, bad, diag));
  EXPECT_EQ(diag.errorCount(), 1);
  TriangleAuditOptions half;
  half.y_lo_m = 1;
  EXPECT_FALSE(buildTriangleAudit(s, half, diag));
  EXPECT_EQ(diag.errorCount(), 2);
}

TEST(TriangleAudit, RefusedOverTheMemoryBudget) {
  const Scene s = boxAndWall();  // 14 triangles
  struct Budget {
    explicit Budget(double bytes) { setMemoryBudgetBytes(static_cast<std::uint64_t>(bytes)); }
    ~Budget() { setMemoryBudgetBytes(0); }
  };
  EXPECT_GT(triangleAuditBytes(1), 100.0);  // a triangle of doubles alone is 72 bytes
  {
    Budget tight(triangleAuditBytes(14) - 1);
    Diagnostics diag;
    EXPECT_FALSE(buildTriangleAudit(s, {}, diag));
    ASSERT_EQ(diag.errorCount(), 1);
    EXPECT_NE(diag.firstError()->message.find("exact 3D audit of 14 triangles needs about"), std::string::npos)
        << diag.firstError()->message;
  }
  Budget exact(triangleAuditBytes(14));
  Diagnostics diag;
  auto a = buildTriangleAudit(s, {}, diag);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->memoryBytes(), triangleAuditBytes(14));
}

/// A random scene of boxes (some floating) and loose triangles of any slant.
Scene randomScene(std::mt19937& rng) {
  std::uniform_real_distribution<float> x(0, 6), y(0.1f, 3), z(-6, 0), size(0.1f, 1.5f);
  Scene s;
  s.source_path = "random";
  for (int b = 0; b < 8; ++b) {
    const float x0 = x(rng), y0 = y(rng) * 0.5f, z0 = z(rng);
    addBox(s, "Box", {x0, y0, z0}, {x0 + size(rng), y0 + size(rng), z0 + size(rng)});
  }
  const uint32_t loose = addObject(s, "Loose");
  for (int t = 0; t < 24; ++t) {
    const float cx = x(rng), cy = y(rng), cz = z(rng);
    auto near = [&] { return Vec3f{cx + size(rng) - 0.8f, cy + size(rng) - 0.8f, cz + size(rng) - 0.8f}; };
    addTriangle(s, loose, near(), near(), near());
  }
  return s;
}

// The trees lose nothing: the audit of the whole scene agrees with one audit per triangle
// (a tree of one primitive tests it directly), on random segments, on segments ending
// exactly on a vertex (on the boundary of the triangle's box) and on random bodies.
TEST(TriangleAudit, TreeAgreesWithEveryTriangleAlone) {
  std::mt19937 rng(7);
  const Scene s = randomScene(rng);
  const TriangleAudit whole = audit(s);
  std::vector<TriangleAudit> alone;
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    Scene one;
    one.source_path = "one";
    const float* v = &s.positions[9 * t];
    addTriangle(one, addObject(one, "T"), {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]});
    alone.push_back(audit(one));
  }
  std::uniform_real_distribution<double> px(-0.5, 6.5), py(0, 3.5), pz(-6.5, 0.5), r(0, 0.6), h(0, 1.5);
  std::uniform_int_distribution<std::size_t> pick(0, 9 * s.triangleCount() / 3 - 1);
  int hits = 0, body_hits = 0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    const WorldPoint p{px(rng), py(rng), pz(rng)};
    WorldPoint q{px(rng), py(rng), pz(rng)};
    if (k % 2) {  // end exactly on a vertex
      const std::size_t vi = 3 * pick(rng);
      q = {s.positions[vi], s.positions[vi + 1], s.positions[vi + 2]};
    }
    bool any = false;
    for (const TriangleAudit& a : alone) any = any || !a.segmentClear(p, q);
    EXPECT_EQ(whole.segmentClear(p, q), !any) << k;
    hits += any;
    const double radius = r(rng), y0 = py(rng), y1 = y0 + h(rng);
    bool body_any = false;
    for (const TriangleAudit& a : alone) body_any = body_any || !a.cylinderClear(p.x, p.z, radius, y0, y1);
    EXPECT_EQ(whole.cylinderClear(p.x, p.z, radius, y0, y1), !body_any) << k;
    body_hits += body_any;
  }
  EXPECT_GE(hits, n / 2);  // every vertex-ended segment hits, at least
  EXPECT_GT(body_hits, n / 10);
  EXPECT_LT(body_hits, n - n / 10);
}

TEST(TriangleAudit, ClearWheneverTheHeightColumnsSayClear) {
  std::mt19937 rng(20261224);
  const Scene s = randomScene(rng);
  OccupancyGrid f;
  f.origin_u_m = -2, f.origin_v_m = -2, f.cell_m = 0.1, f.width = 100, f.height = 100;
  Diagnostics diag;
  const auto c = buildHeightColumns(s, f, 0, HeightColumnsOptions{}, diag);
  ASSERT_TRUE(c);
  const TriangleAudit a = audit(s);
  std::uniform_real_distribution<double> px(0, 6), py(0.15, 3.4), pz(-6, 0), r(0, 0.5), h(0, 1);
  const int n = 20000;
  int columns_clear = 0, exact_clear = 0, missed = 0;
  int body_columns_free = 0, body_exact_clear = 0, body_missed = 0;
  for (int k = 0; k < n; ++k) {
    const WorldPoint p{px(rng), py(rng), pz(rng)}, q{px(rng), py(rng), pz(rng)};
    const bool cc = sightLineClear(*c, p, q), ec = a.segmentClear(p, q);
    columns_clear += cc, exact_clear += ec, missed += cc && !ec;
    const double radius = r(rng), y0 = py(rng), y1 = y0 + h(rng);
    const bool cb = bodyFree(*c, p.x, p.z, radius, y0, y1), eb = a.cylinderClear(p.x, p.z, radius, y0, y1);
    body_columns_free += cb, body_exact_clear += eb, body_missed += cb && !eb;
  }
  EXPECT_EQ(missed, 0) << "segments the columns call clear and the exact audit does not";
  EXPECT_EQ(body_missed, 0) << "bodies the columns call free and the exact audit does not";
  EXPECT_GT(columns_clear, n / 10);
  EXPECT_GT(exact_clear - columns_clear, 0) << "the columns are conservative: some clear lines they block";
  EXPECT_GT(body_columns_free, n / 20);
  std::cout << "[ audit3d ] " << n << " random segments: exact audit clears " << exact_clear << ", columns "
            << columns_clear << " (" << exact_clear - columns_clear
            << " clear lines the columns block); bodies: exact " << body_exact_clear << ", columns "
            << body_columns_free << "\n";
}

}  // namespace
}  // namespace tourgen
