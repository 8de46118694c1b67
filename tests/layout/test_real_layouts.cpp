// Layouts of real models: the AWS warehouse against the occupancy map published with
// it (made by a robot's laser scanner), and the demo factory at hand-picked points.
#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <vector>

#include "test_paths.h"
#include "tourgen/layout/layout.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

bool blockedAt(const OccupancyGrid& g, double u, double v) {
  const int i = g.cellU(u), j = g.cellV(v);
  return g.inside(i, j) && g.isBlocked(i, j);
}

struct GreyImage {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // row 0 at the top
};

bool readPngGrey(const std::string& path, GreyImage& out) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return false;
  image.format = PNG_FORMAT_GRAY;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  const bool ok = png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr) != 0;
  png_image_free(&image);
  return ok;
}

TEST(RealLayouts, WarehouseWalkLayoutAgreesWithThePublishedScannerMap) {
  TOURGEN_REQUIRE_SHARED();
  const std::string dir = test::sharedModelsDir() + "/aws-robomaker-small-warehouse";
  // maps/005/map.yaml: image map_rotated.png, resolution 0.05, origin [-7.0, -10.5].
  GreyImage map;
  ASSERT_TRUE(readPngGrey(dir + "/maps/005/map_rotated.png", map));
  const double res = 0.05, origin_u = -7.0, origin_v = -10.5;

  Diagnostics diag;
  auto scene = loadScene(dir + "/assembled/no_roof_small_warehouse.wrl", {}, diag);
  ASSERT_TRUE(scene);
  LayoutOptions o;
  o.cell_m = res;
  auto layout = buildLayout(*scene, o, diag);
  ASSERT_TRUE(layout);
  const OccupancyGrid& g = layout->walk_grid;

  // map_server, negate 0: occupancy = (255 - p) / 255; occupied > 0.65, free < 0.196.
  struct Pixel {
    double u, v;
    bool occupied;
  };
  std::vector<Pixel> known;
  for (int py = 0; py < map.height; ++py)
    for (int px = 0; px < map.width; ++px) {
      const double occ = (255.0 - map.pixels[static_cast<std::size_t>(py) * map.width + px]) / 255.0;
      if (occ > 0.65 || occ < 0.196)
        known.push_back({origin_u + (px + 0.5) * res, origin_v + (map.height - 1 - py + 0.5) * res, occ > 0.65});
    }
  auto blockedNear = [&](double u, double v) {
    const int i = g.cellU(u), j = g.cellV(v);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (g.inside(i + di, j + dj) && g.isBlocked(i + di, j + dj)) return true;
    return false;
  };
  double best_occ = 0, best_free = 0, best_su = 0, best_sv = 0;
  for (int sy = -6; sy <= 6; ++sy)
    for (int sx = -6; sx <= 6; ++sx) {  // the best shift within +-0.3 m
      const double su = sx * res, sv = sy * res;
      std::size_t occ = 0, occ_hit = 0, fre = 0, free_ok = 0;
      for (const Pixel& p : known) {
        if (p.occupied) {
          ++occ;
          occ_hit += blockedNear(p.u + su, p.v + sv);
        } else {
          ++fre;
          free_ok += !blockedAt(g, p.u + su, p.v + sv);
        }
      }
      const double fo = static_cast<double>(occ_hit) / occ, ff = static_cast<double>(free_ok) / fre;
      if (fo + ff > best_occ + best_free) best_occ = fo, best_free = ff, best_su = su, best_sv = sv;
    }
  std::printf("warehouse vs published map: shift (%.2f, %.2f) m, occupied pixels blocked within one cell %.1f %%, "
              "free pixels left free %.1f %%\n",
              best_su, best_sv, 100 * best_occ, 100 * best_free);
  EXPECT_GE(best_occ, 0.90);
  EXPECT_GE(best_free, 0.70);
}

TEST(RealLayouts, DemoFactoryAislesAreFreeAndMachinesBlocked) {
  Diagnostics diag;
  auto scene = loadScene(test::sourcePath("models/factory.wrl"), {}, diag);
  ASSERT_TRUE(scene);
  auto layout = buildLayout(*scene, {}, diag);
  ASSERT_TRUE(layout);
  const Layout& L = *layout;
  EXPECT_NEAR(L.floor_y_m, 0.0, 0.005);
  // World (x, z) from models/README.md and tools/factory/make_factory.py; map (u, v) = (x, -z).
  struct Point {
    const char* what;
    double x, z;
  };
  const Point aisles[] = {{"inside the south door", 0, 19},      {"crossroads", 0, 0},
                          {"between the CNC rows", -15, 13},     {"west cross-aisle", -30.9, -10},
                          {"rack aisle A2", -19.8, -13.95},      {"goods-in", 0, -17},
                          {"in front of the robot cells", 17, -11.5}, {"press line", 12, 6},
                          {"office corner", 20, 11.5},           {"inside the office", 23.5, 16.5}};
  const PointQuery first = queryPoint(L.walk_grid, L.walk_free, 0, -19);
  for (const Point& p : aisles) {
    EXPECT_FALSE(blockedAt(L.walk_grid, p.x, -p.z)) << p.what;
    EXPECT_FALSE(blockedAt(L.sight_grid, p.x, -p.z)) << p.what;
    EXPECT_EQ(queryPoint(L.walk_grid, L.walk_free, p.x, -p.z).component, first.component) << p.what;
  }
  const Point solid[] = {{"CNC_1", -28, 8.8},   {"CNC_6", -21.5, 17.2}, {"Press_2", 12, 9.8},
                         {"Column_A2", -15, -3.5}, {"Wall_North", -20, -22.15}, {"Wall_East", 32.15, 10}};
  for (const Point& p : solid) {
    EXPECT_TRUE(blockedAt(L.walk_grid, p.x, -p.z)) << p.what;
    EXPECT_TRUE(blockedAt(L.sight_grid, p.x, -p.z)) << p.what;
  }
  // Racks: walking straight across a rack row from one aisle to the next is blocked.
  for (double x : {-27.0, -20.0, -13.0}) {
    bool walk_blocked = false;
    for (double z = -13.95; z <= -8.65; z += 0.05) walk_blocked |= blockedAt(L.walk_grid, x, -z);
    EXPECT_TRUE(walk_blocked) << "across Rack_R4/R5 at x = " << x;
  }
  // A workbench (0.9 m) blocks walking, not sight.
  EXPECT_TRUE(blockedAt(L.walk_grid, -29, -21.5));
  EXPECT_FALSE(blockedAt(L.sight_grid, -29, -21.5));
}

}  // namespace
}  // namespace tourgen
