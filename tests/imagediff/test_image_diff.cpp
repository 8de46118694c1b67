// The frame comparison of tourgen diff (issue 18): the counts are worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tourgen/imagediff/image_diff.h"

namespace tourgen {
namespace {

struct Picture {
  int w, h;
  std::vector<uint8_t> rgb;
  Picture(int width, int height, uint8_t grey) : w(width), h(height), rgb(3 * width * height, grey) {}
  void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &rgb[3 * (y * w + x)];
    p[0] = r, p[1] = g, p[2] = b;
  }
};

TEST(ImageDiff, IdenticalImagesHaveNothingChanged) {
  Picture a(64, 48, 90);
  for (int x = 0; x < 64; ++x) a.set(x, x % 48, 200, 10, 10);
  const FrameDiff d = diffImages(a.rgb.data(), a.rgb.data(), a.w, a.h, {});
  EXPECT_EQ(d.changed_px, 0);
  EXPECT_EQ(d.anti_aliased_px, 0);
  EXPECT_TRUE(d.regions.empty());
  EXPECT_TRUE(std::isinf(d.psnr_db));
  EXPECT_EQ(d.max_distance, 0.0);
}

TEST(ImageDiff, AChangedTenByTenSquareIsExactlyThatRegion) {
  Picture a(80, 60, 128), b(80, 60, 128);
  for (int y = 20; y < 30; ++y)
    for (int x = 33; x < 43; ++x) b.set(x, y, 20, 60, 220);
  const FrameDiff d = diffImages(a.rgb.data(), b.rgb.data(), a.w, a.h, {});
  EXPECT_EQ(d.changed_px, 100);
  EXPECT_EQ(d.anti_aliased_px, 0);
  ASSERT_EQ(d.regions.size(), 1u);
  EXPECT_EQ(d.regions[0].x0, 33);
  EXPECT_EQ(d.regions[0].y0, 20);
  EXPECT_EQ(d.regions[0].x1, 43);
  EXPECT_EQ(d.regions[0].y1, 30);
  EXPECT_EQ(d.regions[0].pixels, 100);
  EXPECT_NEAR(d.changed_fraction, 100.0 / (80 * 60), 1e-12);
  // PSNR by hand: 100 pixels differ by (108, 68, 92) in their channels.
  const double mse = 100.0 * (108 * 108 + 68 * 68 + 92 * 92) / (3.0 * 80 * 60);
  EXPECT_NEAR(d.psnr_db, 10 * std::log10(255.0 * 255.0 / mse), 1e-9);
  // Two separate squares are two regions, the larger first.
  for (int y = 50; y < 52; ++y)
    for (int x = 5; x < 8; ++x) b.set(x, y, 250, 250, 0);
  const FrameDiff two = diffImages(a.rgb.data(), b.rgb.data(), a.w, a.h, {});
  ASSERT_EQ(two.regions.size(), 2u);
  EXPECT_EQ(two.regions[0].pixels, 100);
  EXPECT_EQ(two.regions[1].pixels, 6);
}

TEST(ImageDiff, AnEdgeShiftedByOneAntiAliasedPixelIsIgnoredWithDetectionAndReportedWithout) {
  // A vertical edge black | grey | white, the grey anti-aliased column at x = 20 in A and at
  // x = 21 in B: columns 20 and 21 differ (grey/black, white/grey), 2 x 30 pixels.
  auto edge = [](int at) {
    Picture p(40, 30, 0);
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) {
        const uint8_t v = x < at ? 0 : x == at ? 128 : 255;
        p.set(x, y, v, v, v);
      }
    return p;
  };
  const Picture a = edge(20), b = edge(21);
  const FrameDiff with = diffImages(a.rgb.data(), b.rgb.data(), a.w, a.h, {});
  EXPECT_EQ(with.changed_px, 0);
  EXPECT_EQ(with.anti_aliased_px, 60);
  DiffOptions no_aa;
  no_aa.detect_aa = false;
  const FrameDiff without = diffImages(a.rgb.data(), b.rgb.data(), a.w, a.h, no_aa);
  EXPECT_EQ(without.changed_px, 60);
  ASSERT_EQ(without.regions.size(), 1u);
  EXPECT_EQ(without.regions[0].x0, 20);
  EXPECT_EQ(without.regions[0].x1, 22);
  // A hard edge moved by two pixels is real change, detection or not: no anti-aliased
  // pixel explains it.
  auto hard = [](int at) {
    Picture p(40, 30, 0);
    for (int y = 0; y < 30; ++y)
      for (int x = at; x < 40; ++x) p.set(x, y, 255, 255, 255);
    return p;
  };
  const Picture c = hard(20), e = hard(22);
  EXPECT_EQ(diffImages(c.rgb.data(), e.rgb.data(), c.w, c.h, {}).changed_px, 60);
}

TEST(ImageDiff, TheThresholdIsAColourDistanceFromZeroToOne) {
  const uint8_t black[3] = {0, 0, 0}, white[3] = {255, 255, 255}, grey[3] = {128, 128, 128};
  // Black against white: sqrt(0.5053 * 255^2 / 35215) (luma only), the scale's 1 being the
  // largest YIQ difference of any two colours.
  EXPECT_NEAR(colourDistance(black, white), std::sqrt(0.5053 * 255.0 * 255.0 / 35215.0), 1e-6);
  EXPECT_EQ(colourDistance(grey, grey), 0.0);
  // One level of grey apart: far below the default threshold of 0.1.
  const uint8_t grey1[3] = {129, 129, 129};
  EXPECT_LT(colourDistance(grey, grey1), 0.01);
  Picture a(10, 10, 128), b(10, 10, 129);
  EXPECT_EQ(diffImages(a.rgb.data(), b.rgb.data(), 10, 10, {}).changed_px, 0);
  DiffOptions strict;
  strict.threshold = 0;
  EXPECT_EQ(diffImages(a.rgb.data(), b.rgb.data(), 10, 10, strict).changed_px, 100);
}

}  // namespace
}  // namespace tourgen
