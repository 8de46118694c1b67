// Layouts of real models: the AWS warehouse against the occupancy map published with
// it (made by a robot's laser scanner), and the demo factory at hand-picked points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>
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

TEST(RealLayouts, NoBoxOfTheDemoFactoryHasAFreeInsideAtAnyCellSize) {
  // A stop inside the 0.3 m outer walls must be "inside an obstacle", never a free cell
  // 0.1 m from one: the inside of every closed solid is filled, at every cell size (the
  // faces fall on cell boundaries differently at each). The solids: every Box of the demo
  // factory (12 triangles on the corners of their bounds) that spans a band's middle
  // height; every cell whose centre lies inside its footprint must be blocked in that layout.
  Diagnostics diag;
  auto scene = loadScene(test::sourcePath("models/factory.wrl"), {}, diag);
  ASSERT_TRUE(scene);
  struct Box {
    float x0, y0, z0, x1, y1, z1;
  };
  std::vector<Box> boxes;
  for (std::size_t t = 0; t + 12 <= scene->triangleCount(); ++t) {
    Box b{1e30f, 1e30f, 1e30f, -1e30f, -1e30f, -1e30f};
    for (std::size_t k = 9 * t; k < 9 * (t + 12); k += 3) {
      const float* p = &scene->positions[k];
      b.x0 = std::min(b.x0, p[0]), b.y0 = std::min(b.y0, p[1]), b.z0 = std::min(b.z0, p[2]);
      b.x1 = std::max(b.x1, p[0]), b.y1 = std::max(b.y1, p[1]), b.z1 = std::max(b.z1, p[2]);
    }
    bool corners = scene->object_ids[t] == scene->object_ids[t + 11];
    for (std::size_t k = 9 * t; corners && k < 9 * (t + 12); k += 3) {
      const float* p = &scene->positions[k];
      corners = (p[0] == b.x0 || p[0] == b.x1) && (p[1] == b.y0 || p[1] == b.y1) && (p[2] == b.z0 || p[2] == b.z1);
    }
    if (!corners || b.x1 - b.x0 < 0.2f || b.z1 - b.z0 < 0.2f) continue;
    boxes.push_back(b);
    t += 11;
  }
  ASSERT_GT(boxes.size(), 100u) << "the factory is built of boxes";
  const LayoutOptions defaults;
  for (double cell : {0.05, 0.07, 0.1, 0.13}) {
    LayoutOptions o;
    o.cell_m = cell;
    auto layout = buildLayout(*scene, o, diag);
    ASSERT_TRUE(layout) << cell;
    const double floor = layout->floor_y_m;
    for (const auto& [grid, band] : {std::make_pair(&layout->walk_grid, defaults.walk),
                                     std::make_pair(&layout->sight_grid, defaults.sight)}) {
      const double y_mid = floor + 0.5 * (band.lo_m + band.hi_m);
      int free_inside = 0, checked = 0;
      std::string first;
      for (const Box& b : boxes) {
        if (b.y0 >= y_mid || b.y1 <= y_mid) continue;
        for (int j = std::max(0, grid->cellV(-b.z1)); j <= std::min(grid->height - 1, grid->cellV(-b.z0)); ++j)
          for (int i = std::max(0, grid->cellU(b.x0)); i <= std::min(grid->width - 1, grid->cellU(b.x1)); ++i) {
            const double x = grid->centreU(i), z = -grid->centreV(j);
            if (x <= b.x0 || x >= b.x1 || z <= b.z0 || z >= b.z1) continue;
            ++checked;
            if (grid->isBlocked(i, j)) continue;
            if (free_inside++ == 0) first = "(" + std::to_string(x) + ", " + std::to_string(z) + ")";
          }
      }
      EXPECT_GT(checked, 1000) << cell;
      EXPECT_EQ(free_inside, 0) << "free cells inside boxes at layout.cell " << cell << " in the "
                                << (grid == &layout->walk_grid ? "walk" : "sight") << " layout, first at " << first;
    }
  }
}

}  // namespace
}  // namespace tourgen
