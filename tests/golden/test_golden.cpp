// Golden-image tests (issue 18): a handful of small scenes rendered at 320 x 240 from fixed
// cameras and compared, with tourgen diff's comparison, against the PNGs committed beside
// this file, with their ID passes (<name>.ids.png, <name>.edges.ids.png: the same values
// on all but the limit's share of pixels). The limits: at most 0.02 % of the pixels changed (anti-aliased edge pixels
// ignored) — a render on another machine with the same Mesa gives the same bytes, and the
// test shows that a camera turned by one pixel's worth fails them.
//
// Refreshing the goldens is deliberate: `make golden` (TOURGEN_GOLDEN_UPDATE=1) writes them
// into tests/golden/; this test never writes there otherwise. On a failure it leaves the
// actual, expected and difference pictures in the build folder and prints their paths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "renderer/gl_test.h"
#include "test_paths.h"
#include "tourgen/imagediff/image_diff.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

constexpr int kWidth = 320, kHeight = 240;
constexpr double kMaxChangedFraction = 0.0002;  // 15 of 76,800 pixels

struct GoldenScene {
  const char* name;
  const char* model;  ///< relative to the source tree
  double eye[3], target[3];
};

const GoldenScene kGoldens[] = {
    {"two_rooms", "tests/data/good/two_rooms.wrl", {11, 6, 3}, {5, 0.5, -5}},
    {"def_use", "tests/data/good/use_instances.wrl", {6, 5, 9}, {0, 0.5, 0}},
    {"proto", "tests/data/good/externproto_user.wrl", {5, 4, 7}, {0, 0.5, 0}},
    {"textured_box", "tests/golden/textured_box.wrl", {2.5, 2.2, 3.2}, {0, 0.5, 0}},
    {"x3d_scene", "tests/golden/x3d_scene.x3d", {4, 3.5, 6}, {0.5, 0.5, 0}},
    {"factory_entrance", "models/factory.wrl", {0, 1.7, 21}, {0, 1.3, 0}},
    {"factory_rack_aisle", "models/factory.wrl", {-14, 1.7, -8.65}, {-20, 1.3, -8.65}},
};

struct Frame {
  std::vector<uint8_t> rgb;
  std::vector<uint16_t> ids, edges;  ///< the ID pass (render --ids)
};

Frame render(const Scene& scene, const GoldenScene& g, double yaw_rad) {
  Diagnostics diag;
  SceneRenderer r(scene, kWidth, kHeight, 4, diag);
  EXPECT_TRUE(r.ok()) << r.error();
  RenderCamera cam;
  for (int i = 0; i < 3; ++i) cam.eye[i] = g.eye[i];
  // The target turned about the vertical through the eye by yaw_rad.
  const double dx = g.target[0] - g.eye[0], dz = g.target[2] - g.eye[2];
  cam.target[0] = g.eye[0] + std::cos(yaw_rad) * dx - std::sin(yaw_rad) * dz;
  cam.target[1] = g.target[1];
  cam.target[2] = g.eye[2] + std::sin(yaw_rad) * dx + std::cos(yaw_rad) * dz;
  Frame f;
  r.draw(cam, nullptr, f.rgb);
  EXPECT_TRUE(r.drawIds(cam, nullptr, f.ids, &f.edges)) << r.error();
  return f;
}

std::string goldenPath(const GoldenScene& g, const char* tail = ".png") {
  return test::sourcePath(std::string("tests/golden/") + g.name + tail);
}

/// The share of pixels whose values differ.
double differingFraction(const std::vector<uint16_t>& a, const std::vector<uint16_t>& b) {
  long n = 0;
  for (std::size_t p = 0; p < a.size() && p < b.size(); ++p) n += a[p] != b[p];
  return a.empty() ? 1.0 : double(n) / double(a.size());
}

class Golden : public test::GLTest {};

TEST_F(Golden, EveryScenePicturesAsItsCommittedGoldenAndAOnePixelTurnFails) {
  const bool update = std::getenv("TOURGEN_GOLDEN_UPDATE") != nullptr;
  const double one_pixel_rad = 1.0471976 / kHeight;  // the vertical field of view over its pixels
  for (const GoldenScene& g : kGoldens) {
    SCOPED_TRACE(g.name);
    Diagnostics d;
    LoadOptions o;
    o.asset_root = test::sourcePath("tests");  // textured_box.wrl's image is in tests/data/good/
    const auto scene = loadScene(test::sourcePath(g.model), o, d);
    ASSERT_TRUE(scene) << formatDiagnostic(*d.firstError());
    const Frame frame = render(*scene, g, 0);
    const std::vector<uint8_t>& actual = frame.rgb;
    std::string why;
    if (update) {
      ASSERT_TRUE(writePng(goldenPath(g), actual.data(), kWidth, kHeight, 3 * kWidth, why, 9)) << why;
      ASSERT_TRUE(writePngGrey16(goldenPath(g, ".ids.png"), frame.ids.data(), kWidth, kHeight, why)) << why;
      ASSERT_TRUE(writePngGrey16(goldenPath(g, ".edges.ids.png"), frame.edges.data(), kWidth, kHeight, why)) << why;
      continue;
    }
    std::vector<uint8_t> expected;
    int w = 0, h = 0;
    ASSERT_TRUE(readPng(goldenPath(g), expected, w, h, why)) << why << " (make golden writes the goldens)";
    ASSERT_EQ(w, kWidth);
    ASSERT_EQ(h, kHeight);
    const FrameDiff same = diffImages(expected.data(), actual.data(), kWidth, kHeight, {});
    if (same.changed_fraction > kMaxChangedFraction) {
      const fs::path out = fs::current_path() / "golden_failures";
      fs::create_directories(out);
      const std::vector<uint8_t> picture = differenceImage(expected.data(), same);
      writePng((out / (std::string(g.name) + "_actual.png")).string(), actual.data(), kWidth, kHeight, 3 * kWidth, why);
      writePng((out / (std::string(g.name) + "_expected.png")).string(), expected.data(), kWidth, kHeight, 3 * kWidth, why);
      writePng((out / (std::string(g.name) + "_difference.png")).string(), picture.data(), kWidth, kHeight, 3 * kWidth, why);
      ADD_FAILURE() << g.name << ": " << same.changed_px << " pixels changed (" << 100 * same.changed_fraction
                    << " %), over the limit of " << 100 * kMaxChangedFraction << " %; see " << out.string()
                    << "/" << g.name << "_{actual,expected,difference}.png (tourgen diff them for report.html)";
    }
    // The ID pass: the same values but on as few pixels as the limit allows.
    for (const char* tail : {".ids.png", ".edges.ids.png"}) {
      std::vector<uint16_t> expected_ids;
      ASSERT_TRUE(readPngGrey16(goldenPath(g, tail), expected_ids, w, h, why)) << why << " (make golden writes the goldens)";
      const std::vector<uint16_t>& ids = std::string(tail) == ".ids.png" ? frame.ids : frame.edges;
      const double differ = differingFraction(expected_ids, ids);
      if (differ > kMaxChangedFraction) {
        const fs::path out = fs::current_path() / "golden_failures";
        fs::create_directories(out);
        writePngGrey16((out / (std::string(g.name) + "_actual" + tail)).string(), ids.data(), kWidth, kHeight, why);
        ADD_FAILURE() << g.name << tail << ": " << 100 * differ << " % of the values differ, over the limit of "
                      << 100 * kMaxChangedFraction << " %; see " << out.string() << "/" << g.name << "_actual" << tail;
      }
    }
    // The limits are not loose: the camera turned by one pixel's worth fails them.
    const Frame turned = render(*scene, g, one_pixel_rad);
    const FrameDiff moved = diffImages(expected.data(), turned.rgb.data(), kWidth, kHeight, {});
    EXPECT_GT(moved.changed_fraction, kMaxChangedFraction) << "a one-pixel turn passes the limits";
    EXPECT_GT(differingFraction(frame.ids, turned.ids), kMaxChangedFraction) << "a one-pixel turn passes the ID limits";
  }
}

TEST_F(Golden, TheSameSceneRendersTheSameBytesTwice) {
  Diagnostics d;
  const auto scene = loadScene(test::sourcePath("tests/golden/textured_box.wrl"), {}, d);
  ASSERT_TRUE(scene);
  const Frame a = render(*scene, kGoldens[3], 0), b = render(*scene, kGoldens[3], 0);
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_TRUE(a.ids == b.ids);
  EXPECT_TRUE(a.edges == b.edges);
}

}  // namespace
}  // namespace tourgen
