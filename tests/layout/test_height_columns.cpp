// The height columns (the 3D sight model): boundaries worked out by hand, bodies under
// overhead structure and against walls, the memory refusal, bad options, and a
// comparison with an exact segment/triangle test on a random scene.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <new>
#include <random>

#include "layout/synthetic.h"
#include "tourgen/base/limits.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/layout/layout.h"

// The largest single allocation while `g_track` is on: shows that a refused build
// allocates nothing of the size it refused.
namespace {
std::atomic<bool> g_track{false};
std::atomic<std::size_t> g_largest{0};
}  // namespace

// Every form of the plain operators is replaced, so that each new pairs with its delete
// (malloc with free) in the other tests of this binary too: the standard library's
// temporary buffers use the nothrow new (AddressSanitizer reported a mismatch when only
// the throwing forms were replaced). The aligned forms stay the library's, in pairs.
namespace {
void* counted(std::size_t n) noexcept {
  if (g_track.load(std::memory_order_relaxed)) {
    std::size_t seen = g_largest.load();
    while (n > seen && !g_largest.compare_exchange_weak(seen, n)) {
    }
  }
  return std::malloc(n ? n : 1);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
// GCC pairs its built-in notion of operator new with these frees once inlined and warns; here
// both sides are the replacements above, malloc and free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace tourgen {
namespace {

using test::addBox;
using test::addFloor;
using test::addObject;
using test::addQuad;

/// A grid frame (no cells allocated: the columns read only origin, cell and size).
OccupancyGrid frame(double u0, double v0, double cell, int w, int h) {
  OccupancyGrid g;
  g.origin_u_m = u0, g.origin_v_m = v0, g.cell_m = cell, g.width = w, g.height = h;
  return g;
}

HeightColumns build(const Scene& s, const OccupancyGrid& f, HeightColumnsOptions o = {}, double floor_y = 0) {
  Diagnostics diag;
  auto c = buildHeightColumns(s, f, floor_y, o, diag);
  EXPECT_TRUE(c) << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "");
  return c ? std::move(*c) : HeightColumns{};
}

/// The error of a build that must fail (and fail with exactly one error).
std::string refusal(const Scene& s, const OccupancyGrid& f, const HeightColumnsOptions& o) {
  Diagnostics diag;
  auto c = buildHeightColumns(s, f, 0, o, diag);
  EXPECT_FALSE(c);
  EXPECT_EQ(diag.errorCount(), 1);
  return diag.firstError() ? diag.firstError()->message : "";
}

// A 2 m box over x in [4, 5], a camera at x = 0, 3.5 m high, the guide's chest at
// 1.3 m at x = xg, all at z = -0.0625 (mid-row). Cells and levels of 0.125 m, binary
// exact, so the boundaries below are not at the mercy of decimal rounding.
// The line's height over x is y(x) = 3.5 - 2.2 x / xg; it is lowest over the box at its
// far edge, so it grazes the box at y(5) = 2: xg = 11 / 1.5 = 7.333 (blocked below).
// The columns see the box one cell and one level larger: its face at x = 5 lies in the
// cell [5, 5.125], its top at y = 2 in the levels [1.875, 2] and [2, 2.125] (closed
// slabs), so they block while y(5.125) <= 2.125: xg <= 5.125 * 2.2 / 1.375 = 8.2.
struct BoxOverLine {
  Scene s;
  HeightColumns c;
  BoxOverLine() {
    s.source_path = "box";
    addFloor(s, -1, -2, 12, 2);
    addBox(s, "Box", {4, 0, -0.5f}, {5, 2, 0.5f});
    HeightColumnsOptions o;
    o.level_m = 0.125;
    o.ceiling_m = 4.0;
    c = build(s, frame(-1, -2, 0.125, 104, 32), o);
  }
  bool clear(double xg) const { return sightLineClear(c, {0, 3.5, -0.0625}, {xg, 1.3, -0.0625}); }
};

TEST(HeightColumns, LineOverABoxIsBlockedExactlyWhereTheRoundedBoxSaysSo) {
  const BoxOverLine b;
  ASSERT_EQ(b.c.levels, 32);
  EXPECT_EQ(b.c.words, 1);
  EXPECT_FALSE(b.clear(7.2));   // y(5) = 1.972: through the box
  EXPECT_FALSE(b.clear(7.5));   // y(5) = 2.033 clears the box; y(5.125) = 1.997: the rounded box
  EXPECT_FALSE(b.clear(8.15));  // y(5.125) = 2.117 <= 2.125
  EXPECT_TRUE(b.clear(8.25));   // y(5.125) = 2.133 > 2.125
  EXPECT_TRUE(b.clear(10));
  // The same from the other side (the segment's direction does not matter).
  EXPECT_FALSE(sightLineClear(b.c, {8.15, 1.3, -0.0625}, {0, 3.5, -0.0625}));
  EXPECT_TRUE(sightLineClear(b.c, {8.25, 1.3, -0.0625}, {0, 3.5, -0.0625}));
  // A camera at 1.7 m (today's) never sees over it; the floor level is occupied.
  EXPECT_FALSE(sightLineClear(b.c, {0, 1.7, -0.0625}, {10, 1.3, -0.0625}));
  EXPECT_FALSE(sightLineClear(b.c, {0, 0.05, -0.0625}, {1, 0.05, -0.0625}));
  // Leaving the grid (u from -1 to 12) blocks, an end on its edge too, and so does NaN.
  EXPECT_TRUE(sightLineClear(b.c, {11, 3.5, -0.0625}, {11.9, 3.5, -0.0625}));
  EXPECT_FALSE(sightLineClear(b.c, {11, 3.5, -0.0625}, {12, 3.5, -0.0625}));
  EXPECT_FALSE(sightLineClear(b.c, {11, 3.5, -0.0625}, {1e12, 3.5, -0.0625}));
  EXPECT_FALSE(sightLineClear(b.c, {11, 3.5, -0.0625}, {std::nan(""), 3.5, -0.0625}));
}

TEST(HeightColumns, BoxLevelsAndCells) {
  const BoxOverLine b;
  const auto cell = [&](double x, double z) { return std::pair{b.c.frame.cellU(x), b.c.frame.cellV(-z)}; };
  const auto [i_in, j_in] = cell(4.5, 0);
  const auto [i_edge, j_edge] = cell(5.06, 0);  // the cell [5, 5.125]: the face at x = 5
  const auto [i_out, j_out] = cell(5.2, 0);
  EXPECT_TRUE(b.c.occupied(i_in, j_in, 15));   // the top, [1.875, 2]
  EXPECT_TRUE(b.c.occupied(i_in, j_in, 16));   // the top, [2, 2.125]
  EXPECT_FALSE(b.c.occupied(i_in, j_in, 17));
  EXPECT_FALSE(b.c.occupied(i_in, j_in, 8));   // inside the box: no surface
  EXPECT_TRUE(b.c.occupied(i_in, j_in, 0));    // floor and bottom
  for (int k = 0; k <= 16; ++k) EXPECT_TRUE(b.c.occupied(i_edge, j_edge, k)) << k;
  EXPECT_FALSE(b.c.occupied(i_edge, j_edge, 17));
  for (int k = 1; k < 32; ++k) EXPECT_FALSE(b.c.occupied(i_out, j_out, k)) << k;
}

// An overhead conveyor slab from 2.5 to 3.0 m over x in [2, 8]; 0.1 m cells and levels.
// Its underside at 2.5 m touches the level [2.4, 2.5], so a body is free below 2.4 m.
TEST(HeightColumns, CameraBodyStaysUnderAnOverheadConveyor) {
  Scene s;
  s.source_path = "conveyor";
  addFloor(s, 0, -3, 10, 3);
  addBox(s, "Conveyor", {2, 2.5f, -0.5f}, {8, 3.0f, 0.5f});
  const HeightColumns c = build(s, frame(-1, -4, 0.1, 120, 80));
  EXPECT_EQ(c.levels, 30);  // the model's top, 3 m
  EXPECT_TRUE(c.open_above);
  const double r = 0.2;
  EXPECT_TRUE(bodyFree(c, 5, 0, r, 2.0 - r, 2.0 + r));   // at 2.0 m under it
  EXPECT_FALSE(bodyFree(c, 5, 0, r, 2.7 - r, 2.7 + r));  // at 2.7 m: inside it
  EXPECT_TRUE(bodyFree(c, 5, 0, r, 2.0, 2.39));          // one level below the underside
  EXPECT_FALSE(bodyFree(c, 5, 0, r, 2.0, 2.41));
  EXPECT_TRUE(bodyFree(c, 5, 0, r, 3.2, 3.6));           // above it: nothing above the model's top
  EXPECT_TRUE(bodyFree(c, 5, 1.0, r, 2.5, 2.9));          // beside it (0.4 m or more from its cells)
  EXPECT_FALSE(bodyFree(c, 5, 0, r, -0.5, 0.5));          // below the floor
  // A line of sight under it to a guide beyond it, and one through it.
  EXPECT_TRUE(sightLineClear(c, {3, 2.2, 0.05}, {9, 1.3, 0.05}));
  EXPECT_FALSE(sightLineClear(c, {3, 3.5, 0.05}, {9, 1.3, 0.05}));
}

// A zero-thickness wall at x = 5.05 (0 to 3 m) lies in the cells [5.0, 5.1]; a body of
// radius 0.3 is free while that cell square is at least 0.3 away: centre x <= 4.7.
TEST(HeightColumns, CameraBodyTouchingAWall) {
  Scene s;
  s.source_path = "wall";
  const uint32_t w = addObject(s, "Wall");
  addQuad(s, w, {5.05f, 0, 1}, {5.05f, 0, -1}, {5.05f, 3, -1}, {5.05f, 3, 1});
  const HeightColumns c = build(s, frame(0, -2, 0.1, 100, 40));
  const double r = 0.3;
  EXPECT_TRUE(bodyFree(c, 4.69, 0.05, r, 1.0, 2.0));
  EXPECT_FALSE(bodyFree(c, 4.71, 0.05, r, 1.0, 2.0));
  EXPECT_FALSE(bodyFree(c, 4.75, 0.05, r, 1.0, 2.0));  // touching the wall itself
  EXPECT_TRUE(bodyFree(c, 5.05, 0.05, r, 3.2, 3.5));   // over the wall (the model's top is 3 m)
  EXPECT_TRUE(bodyFree(c, 5.05, 1.45, r, 1.0, 2.0));   // past its end at z = 1 (0.45 m away)
  EXPECT_FALSE(bodyFree(c, 0.2, 0.05, r, 1.0, 2.0));   // the disk leaves the grid
  EXPECT_FALSE(bodyFree(c, 5.07, 0.05, 0, 1.0, 2.0));  // a point inside the wall's cell
  // The ceiling cut below the wall's top: above it the columns cannot tell.
  HeightColumnsOptions low;
  low.max_ceiling_m = 2.0;
  const HeightColumns cut = build(s, frame(0, -2, 0.1, 100, 40), low);
  EXPECT_FALSE(cut.open_above);
  EXPECT_FALSE(bodyFree(cut, 5.05, 0.05, r, 3.2, 3.5));
  EXPECT_TRUE(bodyFree(cut, 4.5, 0.05, 0.1, 1.0, 1.9));
}

TEST(HeightColumns, ZeroThicknessWallsLeaveNoGapAtAnyHeight) {
  Scene s;
  s.source_path = "sheets";
  const uint32_t a = addObject(s, "Sheet");
  addQuad(s, a, {5.03f, 0, 1}, {5.03f, 0, 9}, {5.03f, 3, 9}, {5.03f, 3, 1});  // along z
  const uint32_t d = addObject(s, "Diagonal");
  addQuad(s, d, {1, 0, 1}, {4, 0, 7.3f}, {4, 3, 7.3f}, {1, 3, 1});  // slanted on the map
  const HeightColumns c = build(s, frame(-1, -11, 0.1, 120, 120));
  int crossings = 0;
  for (double z = 1.05; z < 7.25; z += 0.013) {
    for (double y : {0.2, 1.5, 2.95}) {  // through both sheets, at the foot, middle and top
      EXPECT_FALSE(sightLineClear(c, {0.2, y, z}, {5.8, y + 0.03, z + 0.01})) << z << " " << y;
      ++crossings;
    }
    EXPECT_TRUE(sightLineClear(c, {0.2, 3.2, z}, {5.8, 3.4, z + 0.01})) << z;  // over both
  }
  EXPECT_GT(crossings, 1000);
}

TEST(HeightColumns, SceneWithNothingInRange) {
  Scene roof;  // only a roof 10 m up: the columns stop at 8 m and hold nothing
  roof.source_path = "roof";
  addFloor(roof, 0, -5, 10, 5, 10);
  const HeightColumns c = build(roof, frame(-1, -6, 0.1, 120, 120));
  EXPECT_EQ(c.levels, 80);
  EXPECT_EQ(c.words, 2);
  EXPECT_EQ(c.occupiedCount(), 0u);
  EXPECT_FALSE(c.open_above);
  EXPECT_TRUE(sightLineClear(c, {1, 1.5, 1}, {9, 3, -4}));
  EXPECT_FALSE(sightLineClear(c, {1, 1.5, 1}, {9, 9, -4}));  // above 8 m: unknown
  EXPECT_TRUE(bodyFree(c, 5, 0, 0.5, 1, 7.9));

  Scene basement;  // everything below the floor: one level, open above
  basement.source_path = "basement";
  addBox(basement, "Tank", {0, -3, -5}, {10, -1, 5});
  const HeightColumns b = build(basement, frame(-1, -6, 0.1, 120, 120));
  EXPECT_EQ(b.levels, 1);
  EXPECT_TRUE(b.open_above);
  EXPECT_EQ(b.occupiedCount(), 0u);
  EXPECT_TRUE(sightLineClear(b, {1, 1.5, 1}, {9, 3, -4}));
  EXPECT_FALSE(sightLineClear(b, {1, 1.5, 1}, {9, -0.5, -4}));  // below the floor

  Scene empty;
  empty.source_path = "empty";
  const HeightColumns e = build(empty, frame(-1, -6, 0.1, 10, 10));
  EXPECT_EQ(e.occupiedCount(), 0u);
  EXPECT_TRUE(sightLineClear(e, {-0.5, 1, 5.5}, {-0.1, 2, 5.1}));
}

TEST(HeightColumns, RefusedOverTheMemoryBudgetBeforeAllocating) {
  Scene s;
  s.source_path = "plant";
  addBox(s, "Box", {0, 0, 0}, {1, 2, 1});
  struct Budget {
    explicit Budget(std::uint64_t bytes) { setMemoryBudgetBytes(bytes); }
    ~Budget() { setMemoryBudgetBytes(0); }
  } budget(std::uint64_t{1} << 30);
  HeightColumnsOptions o;
  o.ceiling_m = 12.0;  // 120 levels: two words a cell
  const OccupancyGrid huge = frame(0, 0, 0.1, kMaxGridCells, kMaxGridCells);
  EXPECT_DOUBLE_EQ(heightColumnsBytes(huge, 120), 16384.0 * 16384 * 16);
  g_largest = 0;
  g_track = true;
  const std::string why = refusal(s, huge, o);
  g_track = false;
  EXPECT_NE(why.find("needs about 4.29 GB, more than the memory budget of 1.07 GB"), std::string::npos) << why;
  EXPECT_NE(why.find("16384 x 16384 grid at 120 levels"), std::string::npos) << why;
  EXPECT_LT(g_largest.load(), std::size_t{1} << 16) << "a refused build allocated " << g_largest.load() << " bytes";

  Budget tiny(1000000);  // 1 MB against 1000 x 1000 cells of one word, 8 MB
  const std::string small = refusal(s, frame(0, 0, 0.1, 1000, 1000), HeightColumnsOptions{});
  EXPECT_NE(small.find("needs about 8 MB"), std::string::npos) << small;
  Diagnostics ok;  // 300 x 300 cells, 0.72 MB, fits
  EXPECT_TRUE(buildHeightColumns(s, frame(0, 0, 0.1, 300, 300), 0, HeightColumnsOptions{}, ok));
}

TEST(HeightColumns, BadOptionsAreRefusedNamingTheOption) {
  Scene s;
  s.source_path = "box";
  addBox(s, "Box", {0, 0, 0}, {1, 2, 1});
  const OccupancyGrid f = frame(-1, -2, 0.1, 30, 30);
  HeightColumnsOptions o;
  for (double level : {0.0, -0.1, std::nan("")}) {
    o.level_m = level;
    EXPECT_NE(refusal(s, f, o).find("the height level must be > 0 m"), std::string::npos) << level;
  }
  o = {};
  for (double ceiling : {0.0, -1.0}) {
    o.ceiling_m = ceiling;
    EXPECT_NE(refusal(s, f, o).find("the ceiling must lie above the floor"), std::string::npos) << ceiling;
  }
  o = {};
  o.max_ceiling_m = 0;
  EXPECT_NE(refusal(s, f, o).find("the ceiling bound must lie above the floor"), std::string::npos);
  o = {};
  o.level_m = 0.05;
  o.ceiling_m = 8.0;  // 160 levels
  const std::string many = refusal(s, f, o);
  EXPECT_NE(many.find("the height level 0.05 m makes 160 levels"), std::string::npos) << many;
  EXPECT_NE(many.find("over the limit of 128"), std::string::npos) << many;
  o.ceiling_m = 6.4;  // 128 levels: the limit itself is allowed
  Diagnostics diag;
  EXPECT_TRUE(buildHeightColumns(s, f, 0, o, diag));
  EXPECT_FALSE(refusal(s, frame(0, 0, 0.1, 0, 10), {}).empty());  // a frame without cells
  EXPECT_FALSE(refusal(s, frame(0, 0, 0, 10, 10), {}).empty());   // a cell of 0
}

/// Exact: whether the segment p-q meets triangle t (Möller–Trumbore, edges included);
/// a segment in the triangle's plane counts as missing it.
bool segmentHitsTriangle(const WorldPoint& p, const WorldPoint& q, const float* t) {
  const double a[3] = {t[0], t[1], t[2]};
  const double e1[3] = {t[3] - a[0], t[4] - a[1], t[5] - a[2]}, e2[3] = {t[6] - a[0], t[7] - a[1], t[8] - a[2]};
  const double d[3] = {q.x - p.x, q.y - p.y, q.z - p.z};
  const double h[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  const double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
  if (std::abs(det) < 1e-15) return false;
  const double s[3] = {p.x - a[0], p.y - a[1], p.z - a[2]};
  const double u = (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]) / det;
  if (u < 0 || u > 1) return false;
  const double k[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
  const double v = (d[0] * k[0] + d[1] * k[1] + d[2] * k[2]) / det;
  if (v < 0 || u + v > 1) return false;
  const double along = (e2[0] * k[0] + e2[1] * k[1] + e2[2] * k[2]) / det;
  return along >= 0 && along <= 1;
}

TEST(HeightColumns, NeverClearWhereAnExactTestHitsATriangle) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<float> x(0, 6), y(0.1f, 3), z(-6, 0), size(0.1f, 1.5f);
  Scene s;
  s.source_path = "random";
  for (int b = 0; b < 6; ++b) {  // boxes, some of them floating
    const float x0 = x(rng), y0 = y(rng) * 0.5f, z0 = z(rng);
    addBox(s, "Box", {x0, y0, z0}, {x0 + size(rng), y0 + size(rng), z0 + size(rng)});
  }
  const uint32_t loose = addObject(s, "Loose");
  for (int t = 0; t < 24; ++t) {  // loose triangles of any slant, sheets included
    const float cx = x(rng), cy = y(rng), cz = z(rng);
    auto near = [&] { return Vec3f{cx + size(rng) - 0.8f, cy + size(rng) - 0.8f, cz + size(rng) - 0.8f}; };
    test::addTriangle(s, loose, near(), near(), near());
  }
  const HeightColumns c = build(s, frame(-2, -2, 0.1, 100, 100));
  std::uniform_real_distribution<double> px(0, 6), py(0.15, 3.4), pz(-6, 0);
  int hits = 0, clear = 0, clear_but_blocked = 0, missed = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const WorldPoint p{px(rng), py(rng), pz(rng)}, q{px(rng), py(rng), pz(rng)};
    bool exact_hit = false;
    for (std::size_t t = 0; t < s.triangleCount() && !exact_hit; ++t)
      exact_hit = segmentHitsTriangle(p, q, &s.positions[9 * t]);
    const bool columns_clear = sightLineClear(c, p, q);
    if (exact_hit) {
      ++hits;
      if (columns_clear) ++missed;
    } else {
      ++clear;
      if (!columns_clear) ++clear_but_blocked;
    }
  }
  EXPECT_EQ(missed, 0) << "segments the columns call clear through a triangle";
  EXPECT_GT(hits, n / 10);
  EXPECT_GT(clear, n / 10);
  std::cout << "[ columns ] " << n << " random segments: " << hits << " hit a triangle (all blocked), " << clear
            << " clear, of which " << clear_but_blocked << " (" << 100.0 * clear_but_blocked / clear
            << " %) the columns call blocked (0.1 m cells and levels)\n";
}

}  // namespace
}  // namespace tourgen
