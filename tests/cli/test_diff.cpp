// tourgen diff through the real binary (issue 18): exit codes, limits, bad input, output.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/run_tourgen.h"
#include "test_paths.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

/// A grey w x h PNG with a w_sq x h_sq blue square at (x, y) when w_sq > 0.
std::string png(const fs::path& path, int w, int h, int x = 0, int y = 0, int w_sq = 0, int h_sq = 0) {
  std::vector<uint8_t> rgb(3 * w * h, 128);
  for (int j = y; j < y + h_sq; ++j)
    for (int i = x; i < x + w_sq; ++i) {
      uint8_t* p = &rgb[3 * (j * w + i)];
      p[0] = 20, p[1] = 60, p[2] = 220;
    }
  std::string why;
  EXPECT_TRUE(writePng(path.string(), rgb.data(), w, h, 3 * w, why)) << why;
  return path.string();
}

TEST(CliDiff, IdenticalFramesExitZeroAndAChangedSquareOneWithItsRegion) {
  const test::ScratchDir dir("diff");
  const std::string a = png(dir.dir / "a.png", 80, 60), same = png(dir.dir / "same.png", 80, 60),
                    b = png(dir.dir / "b.png", 80, 60, 33, 20, 10, 10);
  const auto r0 = runTourgen({"diff", a, same});
  EXPECT_EQ(r0.status, 0) << r0.out << r0.err;
  EXPECT_NE(r0.out.find("0 changed, 0 over the limits"), std::string::npos) << r0.out;
  const fs::path out = dir.dir / "out";
  const auto r1 = runTourgen({"diff", a, b, "--out", out.string()});
  EXPECT_EQ(r1.status, 1) << r1.out << r1.err;
  EXPECT_NE(r1.out.find("b.png: 100 pixels changed"), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("largest 10 x 10 at (33, 20)"), std::string::npos) << r1.out;
  const auto j = nlohmann::json::parse(slurp(out / "diff.json"));
  EXPECT_EQ(j["changed_pixels"], 100);
  EXPECT_EQ(j["per_frame"][0]["largest_regions"][0]["x"], 33);
  EXPECT_EQ(j["per_frame"][0]["largest_regions"][0]["width"], 10);
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
  // The summary strip: one changed frame, A | B | difference at half size (120 x 30).
  std::vector<uint8_t> strip;
  int sw = 0, sh = 0;
  std::string strip_why;
  ASSERT_TRUE(readPng((out / "summary.png").string(), strip, sw, sh, strip_why)) << strip_why;
  EXPECT_EQ(sw, 120);
  EXPECT_EQ(sh, 30);
  EXPECT_EQ(j["most_changed_frames"][0], "b.png");
  std::vector<uint8_t> picture;
  int w = 0, h = 0;
  std::string why;
  ASSERT_TRUE(readPng((out / "diff_b.png").string(), picture, w, h, why)) << why;
  EXPECT_EQ(picture[3 * (25 * 80 + 38)], 255);  // a changed pixel is red
  EXPECT_EQ(picture[3 * (25 * 80 + 38) + 1], 0);
  // Limits: 100 pixels allowed, or 0.5 % of them, is within them; 99 is not.
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "100"}).status, 0);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-fraction", "0.05"}).status, 0);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "99"}).status, 1);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "100", "--hard-fail", "0.2"}).status, 1);
  const auto js = runTourgen({"diff", a, b, "--json"});
  EXPECT_EQ(nlohmann::json::parse(js.out)["frames_over_limits"], 1) << js.out;
}

TEST(CliDiff, BadInputIsExitTwoNamingTheFile) {
  const test::ScratchDir dir("diff_bad");
  const std::string a = png(dir.dir / "a.png", 80, 60), small = png(dir.dir / "small.png", 40, 30);
  const auto sizes = runTourgen({"diff", a, small});
  EXPECT_EQ(sizes.status, 2);
  EXPECT_NE(sizes.err.find("small.png: error: is 40 x 30 pixels but"), std::string::npos) << sizes.err;
  const auto missing = runTourgen({"diff", a, (dir.dir / "nope.png").string()});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nope.png: error: does not exist"), std::string::npos) << missing.err;
  dir.write("text.png", "not a picture");
  EXPECT_EQ(runTourgen({"diff", a, (dir.dir / "text.png").string()}).status, 2);
  dir.write("tour.mp4", "x");
  const auto mp4 = runTourgen({"diff", (dir.dir / "tour.mp4").string(), (dir.dir / "tour.mp4").string()});
  EXPECT_EQ(mp4.status, 2);
  EXPECT_NE(mp4.err.find("MP4"), std::string::npos) << mp4.err;
  // Folders: frames matched by name; one missing on a side is named.
  fs::create_directories(dir.dir / "A");
  fs::create_directories(dir.dir / "B");
  for (const char* f : {"frame_000000.png", "frame_000001.png"}) png(dir.dir / "A" / f, 16, 16);
  png(dir.dir / "B" / "frame_000000.png", 16, 16);
  const auto gap = runTourgen({"diff", (dir.dir / "A").string(), (dir.dir / "B").string()});
  EXPECT_EQ(gap.status, 2);
  EXPECT_NE(gap.err.find("frame_000001.png: error: is missing"), std::string::npos) << gap.err;
  png(dir.dir / "B" / "frame_000001.png", 16, 16, 2, 2, 3, 3);
  const auto both = runTourgen({"diff", (dir.dir / "A").string(), (dir.dir / "B").string()});
  EXPECT_EQ(both.status, 1);
  EXPECT_NE(both.out.find("2 frames compared"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("1 changed"), std::string::npos) << both.out;
  EXPECT_EQ(runTourgen({"diff", a, (dir.dir / "A").string()}).status, 2);  // a file against a folder
}

TEST(CliDiff, PixelsOverAnAbsoluteThresholdAndPsnrAgreeWithIdiff) {
  // An independent check: OpenImageIO's idiff counts the pixels with a channel differing
  // by more than its -fail threshold, and its PSNR; tourgen diff's pixels_over_absolute and
  // psnr_db must say the same for the same pair (400 pixels changed by 5..80 levels in one
  // channel, fixed seed; some just under and just over 0.1 of 255).
  if (std::system("command -v idiff >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "idiff is not installed (Debian package openimageio-tools; make deps installs it)";
  const test::ScratchDir dir("diff_idiff");
  const int w = 64, h = 48;
  std::vector<uint8_t> a(3 * w * h, 128), b = a;
  std::mt19937 rng(20261217);
  const int deltas[] = {5, 20, 25, 26, 27, 40, 80};
  for (int k = 0; k < 400; ++k) b[3 * (rng() % (w * h)) + rng() % 3] = static_cast<uint8_t>(128 + deltas[rng() % 7]);
  std::string why;
  ASSERT_TRUE(writePng((dir.dir / "a.png").string(), a.data(), w, h, 3 * w, why));
  ASSERT_TRUE(writePng((dir.dir / "b.png").string(), b.data(), w, h, 3 * w, why));
  for (const char* threshold : {"0.1", "0.05", "0.2"}) {
    SCOPED_TRACE(threshold);
    const std::string log = (dir.dir / "idiff.txt").string();
    const std::string cmd = std::string("idiff -fail ") + threshold + " -failpercent 100 " +
                            test::shellQuote((dir.dir / "a.png").string()) + " " +
                            test::shellQuote((dir.dir / "b.png").string()) + " > " + test::shellQuote(log) + " 2>&1";
    (void)std::system(cmd.c_str());  // its exit status says pass or fail; the counts are in its output
    const std::string text = slurp(log);
    // Its -warn line (threshold 1e-6 by default) comes first; the -fail line names our threshold.
    const std::regex over(std::string("([0-9]+) pixels \\([^)]*\\) over ") + threshold + "\n"),
        psnr("Peak SNR = ([0-9.]+)");
    std::smatch m, p;
    ASSERT_TRUE(std::regex_search(text, m, over)) << text;
    ASSERT_TRUE(std::regex_search(text, p, psnr)) << text;
    const auto ours = runTourgen({"diff", (dir.dir / "a.png").string(), (dir.dir / "b.png").string(), "--json",
                                  "--absolute", threshold});
    const auto j = nlohmann::json::parse(ours.out);
    EXPECT_EQ(j["per_frame"][0]["pixels_over_absolute"].get<long>(), std::stol(m[1].str())) << text;
    EXPECT_NEAR(j["per_frame"][0]["psnr_db"].get<double>(), std::stod(p[1].str()), 0.01) << text;
  }
}

}  // namespace
}  // namespace tourgen
