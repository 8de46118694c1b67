// Slicing synthetic scenes with known answers (issue 3).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "layout/synthetic.h"
#include "test_paths.h"
#include "tourgen/layout/layout.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

using test::addBox;
using test::addFloor;
using test::addObject;
using test::addQuad;

/// Blocked at the map point; a point outside the grid fails the test.
bool blockedAt(const OccupancyGrid& g, double u, double v) {
  const int i = g.cellU(u), j = g.cellV(v);
  if (!g.inside(i, j)) {
    ADD_FAILURE() << "(" << u << ", " << v << ") is outside the grid";
    return false;
  }
  return g.isBlocked(i, j);
}

Scene room() {
  Scene s;
  s.source_path = "synthetic-room";
  addFloor(s, 0, 0, 10, 10);
  return s;
}

Layout slice(const Scene& s, LayoutOptions o = {}) {
  Diagnostics diag;
  auto L = buildLayout(s, o, diag);
  EXPECT_TRUE(L) << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "");
  return L ? *L : Layout{};
}

TEST(Layout, ColumnCellsAreBlockedAndItsNeighboursFree) {
  Scene s = room();
  addBox(s, "Column", {4.05f, 0, 5.05f}, {4.45f, 3, 5.45f});  // map v in [-5.45, -5.05]
  const Layout L = slice(s);
  EXPECT_NEAR(L.floor_y_m, 0.0, 1e-9);
  for (const OccupancyGrid* g : {&L.walk_grid, &L.sight_grid}) {
    for (int di = 0; di < 5; ++di)
      for (int dj = 0; dj < 5; ++dj)  // every cell of [4.0, 4.5] x [-5.5, -5.0], the inside too
        EXPECT_TRUE(blockedAt(*g, 4.05 + 0.1 * di, -5.45 + 0.1 * dj)) << di << "," << dj;
    for (int k = 0; k < 5; ++k) {  // the ring around it is free
      EXPECT_FALSE(blockedAt(*g, 3.95, -5.45 + 0.1 * k));
      EXPECT_FALSE(blockedAt(*g, 4.55, -5.45 + 0.1 * k));
      EXPECT_FALSE(blockedAt(*g, 4.05 + 0.1 * k, -5.55));
      EXPECT_FALSE(blockedAt(*g, 4.05 + 0.1 * k, -4.95));
    }
    EXPECT_EQ(g->blockedCount(), 25u);
  }
  EXPECT_EQ(L.walk_filled_cells, 9u);  // the 3 x 3 inside cells no surface touches
}

TEST(Layout, ZeroThicknessWallsLeaveNoGap) {
  Scene s = room();
  const uint32_t w = addObject(s, "Sheet");
  addQuad(s, w, {5.03f, 0, 1}, {5.03f, 0, 9}, {5.03f, 3, 9}, {5.03f, 3, 1});  // along z
  const uint32_t d = addObject(s, "Diagonal");
  addQuad(s, d, {1, 0, 1}, {4, 0, 7.3f}, {4, 3, 7.3f}, {1, 3, 1});  // a slanted sheet
  const Layout L = slice(s);
  for (const OccupancyGrid* g : {&L.walk_grid, &L.sight_grid}) {
    for (double z = 1.0; z <= 9.0; z += 0.01) EXPECT_TRUE(blockedAt(*g, 5.03, -z)) << z;
    for (double t = 0; t <= 1.0; t += 0.001) {  // every cell the slanted sheet crosses
      const double x = 1 + 3 * t, z = 1 + 6.3 * t;
      EXPECT_TRUE(blockedAt(*g, x, -z)) << x << "," << z;
    }
  }
}

TEST(Layout, ObjectsAboveOrBelowTheBandAreNoObstacles) {
  Scene s = room();
  addBox(s, "Crane", {2.05f, 2.2f, 2.05f}, {2.95f, 3.0f, 2.95f});   // above both bands
  addBox(s, "FloorMat", {6.05f, 0, 6.05f}, {6.95f, 0.05f, 6.95f});  // below both
  addBox(s, "Post", {8.05f, 0, 1.05f}, {8.25f, 3, 1.25f});           // so the bands are not empty
  const Layout L = slice(s);
  for (const OccupancyGrid* g : {&L.walk_grid, &L.sight_grid}) {
    EXPECT_FALSE(blockedAt(*g, 2.5, -2.5));
    EXPECT_FALSE(blockedAt(*g, 6.5, -6.5));
    EXPECT_TRUE(blockedAt(*g, 8.15, -1.15));
  }
}

TEST(Layout, AWorkbenchBlocksWalkingButNotSight) {
  Scene s = room();
  addBox(s, "Workbench", {3.05f, 0, 3.05f}, {4.95f, 0.8f, 3.95f});
  const Layout L = slice(s);
  EXPECT_TRUE(blockedAt(L.walk_grid, 4.0, -3.5));
  EXPECT_FALSE(blockedAt(L.sight_grid, 4.0, -3.5));
}

TEST(Layout, GeometryTouchingABandEdgeCounts) {
  // Band edges 0.125 and 2.0 are exact in binary, so "exactly on the edge" is exact.
  LayoutOptions o;
  o.walk = {0.125, 2.0};
  Scene s = room();
  addBox(s, "TopOnLowerEdge", {1.05f, 0, 1.05f}, {1.95f, 0.125f, 1.95f});
  addBox(s, "TopJustBelow", {3.05f, 0, 1.05f}, {3.95f, 0.1249f, 1.95f});
  addBox(s, "BottomOnUpperEdge", {5.05f, 2.0f, 1.05f}, {5.95f, 3.0f, 1.95f});
  addBox(s, "BottomJustAbove", {7.05f, 2.0001f, 1.05f}, {7.95f, 3.0f, 1.95f});
  const Layout L = slice(s, o);
  EXPECT_TRUE(blockedAt(L.walk_grid, 1.5, -1.5));
  EXPECT_FALSE(blockedAt(L.walk_grid, 3.5, -1.5));
  EXPECT_TRUE(blockedAt(L.walk_grid, 5.5, -1.5));
  EXPECT_FALSE(blockedAt(L.walk_grid, 7.5, -1.5));
}

TEST(Layout, AModelTurned37DegreesAboutTheVertical) {
  Scene s = room();
  addBox(s, "Column", {4.5f, 0, 4.5f}, {5.5f, 3, 5.5f});
  test::rotateAboutY(s, 37.0, 5.0, 5.0);
  const Layout L = slice(s);
  const double a = 37.0 * M_PI / 180.0;
  // The turned square's corners and centre are blocked; points 0.2 m outside each
  // face (more than a cell diagonal away from it) are free. Map v = -z.
  auto world = [&](double lx, double lz) {  // local offset from the centre, turned like the scene
    return std::pair<double, double>{5.0 + std::cos(a) * lx + std::sin(a) * lz, 5.0 - std::sin(a) * lx + std::cos(a) * lz};
  };
  for (auto [lx, lz] : {std::pair{0.0, 0.0}, {0.49, 0.49}, {-0.49, 0.49}, {0.49, -0.49}, {-0.49, -0.49}}) {
    auto [x, z] = world(lx, lz);
    EXPECT_TRUE(blockedAt(L.walk_grid, x, -z)) << lx << "," << lz;
  }
  for (auto [lx, lz] : {std::pair{0.7, 0.0}, {-0.7, 0.0}, {0.0, 0.7}, {0.0, -0.7}}) {
    auto [x, z] = world(lx, lz);
    EXPECT_FALSE(blockedAt(L.walk_grid, x, -z)) << lx << "," << lz;
  }
}

TEST(Layout, AZUpModelLoadedWithUpZ) {
  // A Z-up VRML file: floor in the x-y plane, a column rising along +z at (x, y) = (4.25, 5.25).
  const auto dir = std::filesystem::temp_directory_path() / "tourgen_test_zup";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "zup.wrl").string();
  std::ofstream(path) << "#VRML V2.0 utf8\n"
                         "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 10 0 0, 10 10 0, 0 10 0] }"
                         " coordIndex [0 1 2 3 -1] } }\n"
                         "Transform { translation 4.25 5.25 1.5 children Shape { geometry Box { size 0.4 0.4 3 } } }\n";
  Diagnostics diag;
  LoadOptions lo;
  lo.up = UpAxis::Z;
  auto scene = loadScene(path, lo, diag);
  ASSERT_TRUE(scene);
  const Layout L = slice(*scene);
  EXPECT_NEAR(L.floor_y_m, 0.0, 1e-6);
  // File (x, y, z) -> world (x, z, -y) -> map (u, v) = (x, y).
  EXPECT_TRUE(blockedAt(L.walk_grid, 4.25, 5.25));
  EXPECT_FALSE(blockedAt(L.walk_grid, 4.25, 5.75));
  // Read as Y-up, the column would stand at map v = -5.25: outside this grid altogether.
  EXPECT_FALSE(L.walk_grid.inside(L.walk_grid.cellU(4.25), L.walk_grid.cellV(-5.25)));
  std::filesystem::remove_all(dir);
}

TEST(Layout, FloorIsTheLowestLargeUpwardArea) {
  Scene s;
  s.source_path = "platform";
  addFloor(s, 0, 0, 0.5f, 0.5f, -1.0f);  // a small plate below: under 10 % of the footprint
  addFloor(s, 0, 0, 10, 10, 0.5f);      // the real floor
  addBox(s, "Post", {5.05f, 0.5f, 5.05f}, {5.25f, 3, 5.25f});
  auto f = findFloor(s);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->y_m, 0.5, 1e-6);
  EXPECT_NEAR(f->area_m2, 100.0, 1e-3);  // the post's top is 2.5 m higher: not floor
}

TEST(Layout, FreeSpaceComponentsAndPointQueries) {
  Scene s = room();
  addBox(s, "WallN", {0, 0, 0}, {10, 3, 0.2f});
  addBox(s, "WallS", {0, 0, 9.8f}, {10, 3, 10});
  addBox(s, "WallW", {0, 0, 0}, {0.2f, 3, 10});
  addBox(s, "WallE", {9.8f, 0, 0}, {10, 3, 10});
  addBox(s, "Divider", {4.95f, 0, 0}, {5.05f, 3, 10});
  const Layout L = slice(s);
  const PointQuery west = queryPoint(L.walk_grid, L.walk_free, 2.5, -5);
  const PointQuery east = queryPoint(L.walk_grid, L.walk_free, 7.5, -5);
  const PointQuery outside = queryPoint(L.walk_grid, L.walk_free, -0.5, -5);
  const PointQuery wall = queryPoint(L.walk_grid, L.walk_free, 5.0, -5);
  const PointQuery far = queryPoint(L.walk_grid, L.walk_free, 100, 100);
  EXPECT_TRUE(west.free && east.free && outside.free);
  EXPECT_NE(west.component, east.component);
  EXPECT_NE(west.component, outside.component);
  EXPECT_FALSE(wall.free);
  EXPECT_EQ(wall.component, -1);
  EXPECT_FALSE(far.inside_map);
  ASSERT_EQ(L.walk_free.components.size(), 3u);  // west, east, the margin outside
  // Rooms of 4.75 x 9.6 m (cells touched by the walls are blocked, so a little less).
  const double west_area = L.walk_free.components[west.component].area_m2;
  EXPECT_GT(west_area, 4.6 * 9.4);
  EXPECT_LT(west_area, 4.8 * 9.6);
}

TEST(Layout, ObstaclePolygonsTraceTheBlockedCells) {
  Scene s = room();
  addBox(s, "Column", {4.05f, 0, 5.05f}, {4.45f, 3, 5.45f});
  // A square ring: one region with one hole.
  addBox(s, "RingS", {1.05f, 0, 1.05f}, {3.95f, 3, 1.45f});
  addBox(s, "RingN", {1.05f, 0, 3.55f}, {3.95f, 3, 3.95f});
  addBox(s, "RingW", {1.05f, 0, 1.05f}, {1.45f, 3, 3.95f});
  addBox(s, "RingE", {3.55f, 0, 1.05f}, {3.95f, 3, 3.95f});
  const Layout L = slice(s);
  ASSERT_EQ(L.walk_polygons.size(), 2u);
  int with_hole = 0;
  for (const MapPolygon& p : L.walk_polygons) {
    double area2 = 0;
    for (std::size_t k = 0; k < p.outer.size(); ++k) {
      const MapPoint& a = p.outer[k];
      const MapPoint& b = p.outer[(k + 1) % p.outer.size()];
      area2 += a.u_m * b.v_m - b.u_m * a.v_m;
    }
    EXPECT_GT(area2, 0) << "outer rings run counter-clockwise";
    if (!p.holes.empty()) {
      ++with_hole;
      ASSERT_EQ(p.holes.size(), 1u);
      EXPECT_EQ(p.holes[0].size(), 4u);
      EXPECT_EQ(p.outer.size(), 4u);
      // Ring cells: u in [1.0, 4.0]; the hole: the free cells u in [1.5, 3.5].
      double hole_min_u = 1e9;
      for (const MapPoint& q : p.holes[0]) hole_min_u = std::min(hole_min_u, q.u_m);
      EXPECT_NEAR(hole_min_u, 1.5, 1e-9);
    } else {
      // The column: exactly the rectangle [4.0, 4.5] x [-5.5, -5.0].
      ASSERT_EQ(p.outer.size(), 4u);
      for (const MapPoint& q : p.outer) {
        EXPECT_TRUE(std::fabs(q.u_m - 4.0) < 1e-9 || std::fabs(q.u_m - 4.5) < 1e-9) << q.u_m;
        EXPECT_TRUE(std::fabs(q.v_m + 5.5) < 1e-9 || std::fabs(q.v_m + 5.0) < 1e-9) << q.v_m;
      }
    }
  }
  EXPECT_EQ(with_hole, 1);
}

/// L∞ distance from p to the closed ring, by dense sampling of its edges (1 mm steps):
/// an independent check of the simplifier's own kink-based distance.
double chebyshevToRing(const MapPoint& p, const std::vector<MapPoint>& ring) {
  double best = 1e300;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const MapPoint& a = ring[k];
    const MapPoint& b = ring[(k + 1) % ring.size()];
    const double len = std::hypot(b.u_m - a.u_m, b.v_m - a.v_m);
    const int steps = std::max(1, static_cast<int>(len / 0.001));
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const double u = a.u_m + t * (b.u_m - a.u_m), v = a.v_m + t * (b.v_m - a.v_m);
      best = std::min(best, std::max(std::fabs(p.u_m - u), std::fabs(p.v_m - v)));
    }
  }
  return best;
}

TEST(Layout, SimplifiedOutlinesStayWithinHalfACell) {
  Scene s = room();
  const uint32_t d = addObject(s, "Diagonal");
  addQuad(s, d, {1, 0, 1}, {8, 0, 7.3f}, {8, 3, 7.3f}, {1, 3, 1});
  const Layout L = slice(s);
  const std::vector<MapPolygon> traced = traceBlockedRegions(L.walk_grid);
  ASSERT_EQ(traced.size(), 1u);
  ASSERT_EQ(L.walk_polygons.size(), 1u);
  const auto& simple = L.walk_polygons[0].outer;
  EXPECT_LT(simple.size() * 4, traced[0].outer.size()) << "the staircase should simplify";
  // Within half a cell in the grid's L∞ metric (1 mm sampling error allowed).
  for (const MapPoint& p : traced[0].outer) EXPECT_LE(chebyshevToRing(p, simple), 0.05 + 0.001);
}

TEST(Layout, SimplifiedOutlinesDoNotDependOnTheHeap) {
  // Staircases have many vertices of equal removal cost; CGAL's queue orders equal costs by
  // memory address, so without the cost's positional tie-break the outlines (obstacles.json)
  // changed with the heap's layout from run to run.
  const std::optional<Layout> demo = [] {
    Diagnostics diag;
    const std::optional<Scene> scene = loadScene(test::sourcePath("models/factory.wrl"), LoadOptions{}, diag);
    return scene ? buildLayout(*scene, LayoutOptions{}, diag) : std::nullopt;
  }();
  ASSERT_TRUE(demo);
  const OccupancyGrid& g = demo->walk_grid;
  const std::vector<MapPolygon> first = obstaclePolygons(g, 0.5 * g.cell_m);
  std::mt19937 rng(7);
  for (int round = 0; round < 4; ++round) {
    std::vector<std::unique_ptr<char[]>> clutter;  // other blocks of the heap in between
    for (int k = 0; k < 2000; ++k) clutter.emplace_back(new char[16 + rng() % 300]);
    for (int k = 0; k < 2000; k += 2) clutter[k].reset();
    const std::vector<MapPolygon> again = obstaclePolygons(g, 0.5 * g.cell_m);
    ASSERT_EQ(again.size(), first.size());
    std::size_t differ = 0;
    for (std::size_t p = 0; p < first.size(); ++p) {
      const std::vector<MapPoint>&a = first[p].outer, &b = again[p].outer;
      differ += a.size() != b.size() ||
                !std::equal(a.begin(), a.end(), b.begin(), [](const MapPoint& x, const MapPoint& y) {
                  return x.u_m == y.u_m && x.v_m == y.v_m;
                });
    }
    EXPECT_EQ(differ, 0u) << "round " << round << ": outer rings simplified differently";
  }
}

TEST(Layout, BadOptionsAndModelsAreOneErrorEach) {
  Scene s = room();
  addBox(s, "Post", {5.05f, 0, 5.05f}, {5.25f, 3, 5.25f});
  struct Case {
    LayoutOptions o;
    const char* words;
  };
  std::vector<Case> cases;
  LayoutOptions o;
  o.walk = {2.0, 0.1};
  cases.push_back({o, "walk band must have LO < HI"});
  o = {};
  o.sight = {1.5, 1.5};
  cases.push_back({o, "sight band must have LO < HI"});
  o = {};
  o.cell_m = 0;
  cases.push_back({o, "cell size must be > 0"});
  o = {};
  o.cell_m = 0.0005;
  cases.push_back({o, "over the limit of 16384"});
  o = {};
  o.floor_y_m = 50.0;
  cases.push_back({o, "nothing of the model lies in the walk band"});
  for (const Case& c : cases) {
    Diagnostics diag;
    EXPECT_FALSE(buildLayout(s, c.o, diag)) << c.words;
    ASSERT_EQ(diag.errorCount(), 1) << c.words;
    EXPECT_NE(diag.firstError()->message.find(c.words), std::string::npos) << diag.firstError()->message;
  }
  Scene no_floor;
  no_floor.source_path = "walls-only";
  const uint32_t w = addObject(no_floor, "Sheet");
  addQuad(no_floor, w, {0, 0, 0}, {5, 0, 0}, {5, 3, 0}, {0, 3, 0});
  Diagnostics diag;
  EXPECT_FALSE(buildLayout(no_floor, {}, diag));
  ASSERT_EQ(diag.errorCount(), 1);
  EXPECT_NE(diag.firstError()->message.find("no floor found"), std::string::npos);
  EXPECT_NE(diag.firstError()->message.find("--floor"), std::string::npos);
}

}  // namespace
}  // namespace tourgen

#include "tourgen/layout/audit.h"

namespace tourgen {
namespace {

TEST(ObstacleAudit, SegmentsAndDisksAgainstTheOutlines) {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 50, g.height = 50;  // 5 x 5 m
  g.blocked.assign(2500, 0);
  for (int j = 20; j < 30; ++j)
    for (int i = 20; i < 30; ++i) g.blocked[j * 50 + i] = 1;  // the square [2, 3] x [2, 3]
  for (int j = 24; j < 26; ++j)
    for (int i = 24; i < 26; ++i) g.blocked[j * 50 + i] = 0;  // a free pocket in it
  const ObstacleAudit a(g);
  EXPECT_TRUE(a.segmentClear(0.5, 0.5, 1.9, 4.5));
  EXPECT_FALSE(a.segmentClear(0.5, 2.5, 4.5, 2.5));   // through the square
  EXPECT_FALSE(a.segmentClear(1.0, 2.0, 4.0, 2.0));   // along its edge: touching counts
  EXPECT_TRUE(a.segmentClear(1.0, 1.999, 4.0, 1.999));
  EXPECT_FALSE(a.segmentClear(0.5, 0.5, 5.5, 0.5));   // leaves the map
  EXPECT_TRUE(a.segmentClear(2.45, 2.45, 2.55, 2.55)); // inside the pocket
  EXPECT_TRUE(a.diskClear(1.0, 1.0, 0.5));
  EXPECT_FALSE(a.diskClear(1.75, 2.5, 0.3));            // reaches the square's edge at 2.0
  EXPECT_TRUE(a.diskClear(1.75, 2.5, 0.2));
  EXPECT_FALSE(a.diskClear(0.1, 2.5, 0.2));             // over the map's edge
}

// A box standing inside a walled room: the room is a hole of the walls' polygon, the box a
// polygon of its own inside that hole. Being inside the walls' hole must not make the box's
// inside free (the audit once answered "clear" for a disk or a segment wholly inside it).
TEST(ObstacleAudit, ABoxInsideAWalledRoomIsAnObstacleThroughout) {
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 60, g.height = 60;  // 6 x 6 m
  g.blocked.assign(3600, 0);
  for (int j = 5; j < 55; ++j)
    for (int i = 5; i < 55; ++i)
      if (i < 7 || i >= 53 || j < 7 || j >= 53) g.blocked[j * 60 + i] = 1;  // walls 0.2 m thick round the room [0.7, 5.3]²
  for (int j = 25; j < 35; ++j)
    for (int i = 25; i < 35; ++i) g.blocked[j * 60 + i] = 1;  // the box [2.5, 3.5]² in the room
  for (int j = 29; j < 31; ++j)
    for (int i = 29; i < 31; ++i) g.blocked[j * 60 + i] = 0;  // and a free pocket in the box
  const ObstacleAudit a(g);
  EXPECT_TRUE(a.diskClear(1.5, 1.5, 0.3));             // in the room, clear of all
  EXPECT_FALSE(a.diskClear(2.7, 2.7, 0.1));            // wholly inside the box
  EXPECT_FALSE(a.diskClear(3.0, 2.65, 0.1));           // likewise, between its pocket and its edge
  EXPECT_FALSE(a.segmentClear(2.6, 2.6, 2.8, 2.6));    // wholly inside the box
  EXPECT_FALSE(a.diskClear(5.95, 3.0, 0.1));           // over the map's edge
  EXPECT_TRUE(a.segmentClear(0.2, 0.2, 0.2, 5.8));     // outside the walls, inside the map
  EXPECT_TRUE(a.diskClear(3.0, 3.0, 0.05));            // in the box's own pocket
  EXPECT_TRUE(a.segmentClear(2.95, 2.95, 3.05, 3.05));
  EXPECT_FALSE(a.diskClear(0.6, 3.0, 0.05));           // inside a wall
}

}  // namespace
}  // namespace tourgen
