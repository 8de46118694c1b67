// The tiles of a large map (export/map_image.h, issue 21): only the squares the route or a
// stop touches, named like a street map's, at a scale where paths and labels read, the
// route drawn where it is; a hall-sized map gets none.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "test_paths.h"
#include "tourgen/export/map_image.h"
#include "tourgen/layout/polygons.h"
#include "tourgen/video/png_io.h"

namespace tourgen {
namespace {

namespace fs = std::filesystem;

/// A w_m x h_m layout of 0.5 m cells with a blocked 10 m square every 50 m.
Layout plantLayout(double w_m, double h_m) {
  Layout L;
  OccupancyGrid g;
  g.cell_m = 0.5, g.origin_u_m = -100, g.origin_v_m = -50;
  g.width = static_cast<int>(w_m / g.cell_m), g.height = static_cast<int>(h_m / g.cell_m);
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      if ((i % 100) >= 40 && (i % 100) < 60 && (j % 100) >= 40 && (j % 100) < 60)
        g.blocked[static_cast<std::size_t>(j) * g.width + i] = 1;
  L.walk_grid = L.sight_grid = g;
  L.footprints.push_back({"Press_7", g.origin_u_m + 20, g.origin_v_m + 20, g.origin_u_m + 30, g.origin_v_m + 30});
  return L;
}

TEST(MapTiles, OnlyTheSquaresTheRouteTouchesAreWrittenAndTheRouteIsInThem) {
  const Layout L = plantLayout(800, 400);  // 2 px/m overview: tiled, 4 x 2 squares of 200 m
  MapPicture pic;
  pic.title = "test plant";
  // Along the bottom from x = -90 to 290 (squares A2, B2), then up into B1; the start in A2.
  for (double u = -90; u <= 290; u += 0.5) pic.guide_path.push_back({u, -40});
  for (double v = -40; v <= 300; v += 0.5) pic.guide_path.push_back({290, v});
  pic.stops.push_back({-90, -40, "", 0});
  pic.stops.push_back({290, 300, "top", 1});
  const std::vector<MapTile> tiles = mapTilesOf(L, pic);
  std::set<std::string> names;
  for (const MapTile& t : tiles) names.insert(t.name);
  EXPECT_EQ(names, (std::set<std::string>{"A2", "B2", "B1"}));
  for (const MapTile& t : tiles) {
    EXPECT_NEAR(t.u1_m - t.u0_m, 200, 1e-9) << t.name;
    EXPECT_NEAR(t.v1_m - t.v0_m, 200, 1e-9) << t.name;
  }

  test::ScratchDir dir("map_tiles");
  std::string why;
  std::vector<MapTile> written;
  ASSERT_TRUE(writeMapPictures(L, pic, (dir.dir / "map.svg").string(), (dir.dir / "map.png").string(), why,
                               (dir.dir / "map_tiles").string(), &written))
      << why;
  ASSERT_EQ(written.size(), tiles.size());
  std::set<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir.dir / "map_tiles")) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"A2.png", "B2.png", "B1.png"}));
  // In B2 (x 100 .. 300, v -50 .. 150) the route runs along v = -40 and up x = 290: red there,
  // at 8 px per metre (the tile's map starts 70 px from the left and 36 px from the top).
  std::vector<uint8_t> rgb;
  int w = 0, h = 0;
  ASSERT_TRUE(readPng((dir.dir / "map_tiles" / "B2.png").string(), rgb, w, h, why)) << why;
  EXPECT_EQ(w, static_cast<int>(std::ceil(70 + 200 * kMapTilePxPerM + 24)));
  auto pixel = [&](double u, double v) {
    const int x = static_cast<int>(70 + (u - 100) * kMapTilePxPerM), y = static_cast<int>(36 + (150 - v) * kMapTilePxPerM);
    const uint8_t* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  for (const auto& [u, v] : {std::pair{150.0, -40.0}, std::pair{290.0, 100.0}}) {
    const auto p = pixel(u, v);
    EXPECT_GT(p[0], 150) << u << "," << v;
    EXPECT_LT(p[1], 90) << u << "," << v;
  }
  const auto free_floor = pixel(150.5, 60.5);  // no route, no obstacle, between grid lines: light
  EXPECT_GT(free_floor[1], 200);
  const auto obstacle = pixel(125, 75);  // the blocked square at x 120 .. 130, v 70 .. 80: dark
  EXPECT_LT(obstacle[1], 100);
}

TEST(MapTiles, AHallSizedMapHasNoTilesAndNoFolder) {
  const Layout L = plantLayout(150, 100);  // 10.7 px/m: reads as it is
  MapPicture pic;
  for (double u = -90; u <= 40; u += 0.5) pic.guide_path.push_back({u, -40});
  EXPECT_TRUE(mapTilesOf(L, pic).empty());
  test::ScratchDir dir("map_no_tiles");
  std::string why;
  std::vector<MapTile> written{{"stale", 0, 0, 1, 1}};
  ASSERT_TRUE(writeMapPictures(L, pic, (dir.dir / "map.svg").string(), (dir.dir / "map.png").string(), why,
                               (dir.dir / "map_tiles").string(), &written))
      << why;
  EXPECT_TRUE(written.empty());
  EXPECT_FALSE(fs::exists(dir.dir / "map_tiles"));
}

TEST(MapTiles, AVeryLargeMapKeepsToEightSquaresASide) {
  const Layout L = plantLayout(4000, 600);  // 20 x 3 squares of 200 m would be too many: 8 x 2 of 500 x 300 m
  MapPicture pic;
  for (double u = -99; u <= 3899; u += 1) pic.guide_path.push_back({u, 0});
  const std::vector<MapTile> tiles = mapTilesOf(L, pic);
  ASSERT_EQ(tiles.size(), 8u);
  EXPECT_EQ(tiles.front().name, "A2");  // v = 0 lies in the lower row
  EXPECT_EQ(tiles.back().name, "H2");
  EXPECT_NEAR(tiles.front().u1_m - tiles.front().u0_m, 500, 1e-9);
  EXPECT_NEAR(tiles.front().v1_m - tiles.front().v0_m, 300, 1e-9);
}

}  // namespace
}  // namespace tourgen
