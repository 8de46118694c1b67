// The map's camera path by height (export/map_image.h): when the heights differ, the path
// is drawn in the ramp (blue low, orange high) with a legend of the ends' metres; at one
// height the picture is exactly the one without heights; heights that are not numbers
// are refused before any file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "test_paths.h"
#include "tourgen/export/map_image.h"
#include "tourgen/video/png_io.h"

namespace tourgen {
namespace {

namespace fs = std::filesystem;

/// A free 20 m x 10 m hall of 0.1 m cells.
Layout hall() {
  Layout L;
  OccupancyGrid g;
  g.cell_m = 0.1, g.width = 200, g.height = 100;
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  L.walk_grid = L.sight_grid = g;
  return L;
}

/// The camera along v = 5 from u = 1 to 19, at heights from low_m (u = 1) to high_m (u = 19).
MapPicture climb(double low_m, double high_m) {
  MapPicture pic;
  pic.title = "heights";
  for (int k = 0; k <= 180; ++k) {
    pic.camera_path.push_back({1 + 0.1 * k, 5});
    pic.camera_heights_m.push_back(low_m + (high_m - low_m) * k / 180.0);
  }
  return pic;
}

struct Png {
  std::vector<uint8_t> rgb;
  int w = 0, h = 0;
  std::array<double, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
    return {rgb[i] / 255.0, rgb[i + 1] / 255.0, rgb[i + 2] / 255.0};
  }
};

Png draw(const Layout& L, const MapPicture& pic, const fs::path& dir, const std::string& name, std::string* svg = nullptr) {
  std::string why;
  EXPECT_TRUE(writeMapPictures(L, pic, (dir / (name + ".svg")).string(), (dir / (name + ".png")).string(), why)) << why;
  Png p;
  EXPECT_TRUE(readPng((dir / (name + ".png")).string(), p.rgb, p.w, p.h, why)) << why;
  if (svg) *svg = test::slurp(dir / (name + ".svg"));
  return p;
}

bool near(const std::array<double, 3>& a, const std::array<double, 3>& b, double tol) {
  return std::fabs(a[0] - b[0]) <= tol && std::fabs(a[1] - b[1]) <= tol && std::fabs(a[2] - b[2]) <= tol;
}

TEST(MapHeights, ThePathIsBlueLowAndOrangeHighWithALegendOfTheEnds) {
  const Layout L = hall();
  const MapPicture pic = climb(1.3, 4.1);
  ASSERT_TRUE(mapShowsHeights(pic));
  EXPECT_EQ(mapHeightLegendLabels(pic), (std::pair<std::string, std::string>{"1.3 m", "4.1 m"}));
  test::ScratchDir dir("map_heights");
  std::string svg;
  const Png png = draw(L, pic, dir.dir, "map", &svg);
  const MapView v = mapViewOf(L, pic);
  EXPECT_EQ(png.h, static_cast<int>(v.height_px));
  auto pixel = [&](double u, double vm) {
    return png.at(static_cast<int>(std::lround(v.left_px + (u - v.u0_m) * v.scale_px_per_m)),
                  static_cast<int>(std::lround(v.top_px + (v.v_top_m - vm) * v.scale_px_per_m)));
  };
  const std::array<double, 3> low = pixel(1.5, 5), high = pixel(18.5, 5);
  EXPECT_GT(low[2], low[0] + 0.5) << "blue at the low end";
  EXPECT_GT(high[0], high[2] + 0.5) << "orange at the high end";
  // The legend's ramp in the row below the others: both end colours there.
  bool blue = false, violet = false, orange = false;
  for (int y = png.h - 20; y < png.h; ++y)
    for (int x = 0; x < png.w; ++x) {
      blue |= near(png.at(x, y), mapHeightColour(0), 0.03);
      violet |= near(png.at(x, y), mapHeightColour(0.5), 0.03);
      orange |= near(png.at(x, y), mapHeightColour(1), 0.03);
    }
  EXPECT_TRUE(blue && violet && orange) << "the legend's ramp";
  // The path's middle (2.7 m) in the ramp's middle (nearest its colour of the three; the
  // line's edge blends with the white floor).
  auto dist = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  };
  const std::array<double, 3> middle = pixel(10, 5);
  EXPECT_LT(dist(middle, mapHeightColour(0.5)), std::min(dist(middle, mapHeightColour(0)), dist(middle, mapHeightColour(1))));
  EXPECT_NE(svg.find("linearGradient"), std::string::npos);
  // The same picture without heights: 20 px lower, no ramp.
  MapPicture plain = pic;
  plain.camera_heights_m.clear();
  EXPECT_EQ(mapViewOf(L, plain).height_px + 20, v.height_px);
}

TEST(MapHeights, OneHeightDrawsExactlyTheMapWithoutHeights) {
  const Layout L = hall();
  const MapPicture flat = climb(1.7, 1.7);
  EXPECT_FALSE(mapShowsHeights(flat));
  EXPECT_EQ(mapHeightLegendLabels(flat), (std::pair<std::string, std::string>{}));
  MapPicture plain = flat;
  plain.camera_heights_m.clear();
  test::ScratchDir dir("map_one_height");
  std::string svg_flat, svg_plain;
  draw(L, flat, dir.dir, "flat", &svg_flat);
  draw(L, plain, dir.dir, "plain", &svg_plain);
  // cairo numbers its surfaces in the process: the only difference two drawings may have.
  const std::regex surface("id=\"surface[0-9]+\"");
  EXPECT_TRUE(std::regex_replace(svg_flat, surface, "") == std::regex_replace(svg_plain, surface, ""));
  EXPECT_EQ(test::slurp(dir.dir / "flat.png"), test::slurp(dir.dir / "plain.png"));
  EXPECT_EQ(svg_flat.find("linearGradient"), std::string::npos) << "no legend";
}

TEST(MapHeights, HeightsThatAreNotNumbersOrNotOnePerPointAreRefusedBeforeAnyFile) {
  const Layout L = hall();
  MapPicture bad = climb(1.3, 4.1);
  bad.camera_heights_m[40] = std::nan("");
  MapPicture short_list = climb(1.3, 4.1);
  short_list.camera_heights_m.pop_back();
  test::ScratchDir dir("map_bad_heights");
  for (const MapPicture* pic : {&bad, &short_list}) {
    std::string why;
    EXPECT_FALSE(writeMapPictures(L, *pic, (dir.dir / "map.svg").string(), (dir.dir / "map.png").string(), why));
    EXPECT_EQ(why.rfind("internal error: ", 0), 0u) << why;
    EXPECT_TRUE(fs::is_empty(dir.dir));
    std::string svg;
    EXPECT_FALSE(mapSvg(L, *pic, svg, why));
  }
}

}  // namespace
}  // namespace tourgen
