// tourgen render / run / encode: shards that add up to one run, the MP4, bad options,
// and an unreadable texture that only warns.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli/run_tourgen.h"
#include "test_paths.h"
#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

class CliRender : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_render_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A short walk in two_rooms.wrl (or `model`), small frames at 10 fps.
  std::string tour(const std::string& model = "") {
    const std::string p = (dir_ / "walk.yaml").string();
    std::ofstream(p) << "model: " << (model.empty() ? test::sourcePath("tests/data/good/two_rooms.wrl") : model) << "\n"
                     << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                     << "render: {size: [64, 48], fps: 10, samples: 2}\n";
    return p;
  }
  static std::vector<std::string> frames(const fs::path& d) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(d / "frames"))
      if (e.path().extension() == ".png") names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST_F(CliRender, ThreeShardsGiveExactlyTheFramesOfOneRunAndEncodeIntoTheMp4) {
  const std::string t = tour();
  const fs::path whole = dir_ / "whole", sharded = dir_ / "sharded";
  const auto r = runTourgen({"render", t, "--out", whole.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> all = frames(whole);
  ASSERT_GT(all.size(), 20u);
  EXPECT_EQ(all.front(), "frame_000000.png");
  // Encoding before every shard is there is refused.
  ASSERT_EQ(runTourgen({"render", t, "--out", sharded.string(), "--shard", "0/3", "--quiet"}).status, 0);
  const auto early = runTourgen({"encode", sharded.string(), "--quiet"});
  EXPECT_EQ(early.status, 2);
  EXPECT_NE(early.err.find("are not rendered yet"), std::string::npos) << early.err;
  for (const char* s : {"2/3", "1/3"}) ASSERT_EQ(runTourgen({"render", t, "--out", sharded.string(), "--shard", s, "--quiet"}).status, 0);
  EXPECT_EQ(frames(sharded), all);
  for (const std::string& f : all) EXPECT_EQ(slurp(whole / "frames" / f), slurp(sharded / "frames" / f)) << f;
  const auto enc = runTourgen({"encode", sharded.string(), "--quiet"});
  ASSERT_EQ(enc.status, 0) << enc.err;
  std::string why;
  const auto info = probeVideo((sharded / "tour.mp4").string(), why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->codec, "h264");
  EXPECT_EQ(info->pixel_format, "yuv420p");
  EXPECT_EQ(info->frames, static_cast<long>(all.size()));
  EXPECT_NEAR(info->fps, 10, 1e-6);
  // frames.csv from the parts equals the one-run file.
  EXPECT_EQ(slurp(sharded / "frames.csv"), slurp(whole / "frames.csv"));
  const std::string csv = slurp(whole / "frames.csv");
  EXPECT_EQ(csv.rfind("frame,t,visible_fraction,camera_h,sight_exact\n", 0), 0u);
}

TEST_F(CliRender, TheModelsAnimationIsDrawnAtTourTimePlusTheWorldsOffsetInAnyFrameRange) {
  // two_rooms.wrl with its crate's colour animated (red, blue, red over a looped 2 s cycle):
  // an offset of a whole cycle draws the same frames, half a cycle others; two frame ranges
  // draw the frames of one.
  const fs::path model = test::sourcePath("tests/data/scene/anim/two_rooms_tinted.wrl");
  auto tourWith = [&](const std::string& name, double offset) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << "model: " << model.string() << "\n"
                     << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                     << "render: {size: [64, 48], fps: 10, samples: 2}\nworld: {time_offset: " << offset << "}\n";
    return p;
  };
  const fs::path at0 = dir_ / "at0", cycle = dir_ / "cycle", half = dir_ / "half", sharded = dir_ / "sharded";
  const std::string t0 = tourWith("t0.yaml", 0);
  ASSERT_EQ(runTourgen({"render", t0, "--out", at0.string(), "--frames", "0:16", "--quiet"}).status, 0);
  ASSERT_EQ(runTourgen({"render", tourWith("cycle.yaml", 2), "--out", cycle.string(), "--frames", "0:16", "--quiet"}).status, 0);
  ASSERT_EQ(runTourgen({"render", tourWith("half.yaml", 1), "--out", half.string(), "--frames", "0:16", "--quiet"}).status, 0);
  for (const char* r : {"9:16", "0:9"}) ASSERT_EQ(runTourgen({"render", t0, "--out", sharded.string(), "--frames", r, "--quiet"}).status, 0);
  const std::vector<std::string> all = frames(at0);
  ASSERT_EQ(all.size(), 16u);
  ASSERT_EQ(frames(sharded), all);
  ASSERT_EQ(frames(half), all);
  int differing = 0;
  for (const std::string& f : all) {
    EXPECT_EQ(slurp(at0 / "frames" / f), slurp(cycle / "frames" / f)) << f;
    EXPECT_EQ(slurp(at0 / "frames" / f), slurp(sharded / "frames" / f)) << f;
    differing += slurp(at0 / "frames" / f) != slurp(half / "frames" / f);
  }
  EXPECT_GT(differing, static_cast<int>(all.size()) / 2) << "frames where the crate's colour shows half a cycle on";
}

TEST_F(CliRender, AMoverIsDrawnAsItsOwnObjectWhereItIsAtEachFramesTime) {
  // A 1 m cube shuttles across the guide's way (1 m/s, looped) in two_rooms.wrl.
  const std::string p = (dir_ / "mover.yaml").string();
  std::ofstream(p) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                   << "render: {size: [96, 72], fps: 10, samples: 2}\n"
                   << "world:\n  movers:\n    - {label: Cart, shape: {box: [1, 1, 1]}, path: [[1.5, 4], [4.5, 4]], speed: 1, loop: true}\n";
  const fs::path out = dir_ / "mover";
  const auto r = runTourgen({"render", p, "--out", out.string(), "--ids", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto objects = nlohmann::json::parse(slurp(out / "frames" / "objects.json"));
  int cart = -1;
  for (const auto& o : objects["objects"])
    if (o["name"] == "Cart") cart = o["value"];
  ASSERT_GT(cart, 0) << objects.dump();
  // Its pixels: in view in some frames, and not in the same place in all of them.
  std::vector<double> centroids;
  for (const std::string& f : frames(out)) {
    if (f.find(".ids.png") != std::string::npos) continue;  // the ID images themselves
    std::vector<uint16_t> ids;
    int w = 0, h = 0;
    std::string why;
    ASSERT_TRUE(readPngGrey16((out / "frames" / (f.substr(0, f.size() - 4) + ".ids.png")).string(), ids, w, h, why)) << why;
    double sum = 0;
    int n = 0;
    for (int i = 0; i < w * h; ++i)
      if (ids[i] == cart) sum += i % w, ++n;
    if (n > 20) centroids.push_back(sum / n);
  }
  ASSERT_GE(centroids.size(), 3u) << "frames that show the cart";
  const auto [lo, hi] = std::minmax_element(centroids.begin(), centroids.end());
  EXPECT_GT(*hi - *lo, 5.0) << "it moves across the picture";
}

TEST_F(CliRender, FramesSightExactSeesAMoverCutTheLineOfSightAtTheFramesOwnTime) {
  // A truck (2 m long, 2.5 m high, 1 m wide) shuttles x 1 .. 9 along z = 5 at 0.5 m/s, world
  // time = tour time + 9: planned without it, the camera has it in the way at some steps.
  const std::string still = (dir_ / "still.yaml").string(), moving = (dir_ / "moving.yaml").string();
  const std::string walk = "model: " + test::sourcePath("tests/data/good/two_rooms.wrl") +
                           "\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 1}\n"
                           "render: {size: [64, 48], fps: 10, samples: 1}\n";
  std::ofstream(still) << walk;
  std::ofstream(moving) << walk << "world:\n  time_offset: 9\n  movers:\n"
                        << "    - {label: Truck, shape: {box: [2, 2.5, 1]}, path: [[1, 5], [9, 5]], speed: 0.5, loop: true}\n";
  auto r = runTourgen({"plan", still, "--out", (dir_ / "plan").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  // The frames of that camera in the world with the truck.
  const fs::path out = dir_ / "cut";
  r = runTourgen({"render", moving, "--camera", (dir_ / "plan").string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  // The test's own look at each frame: the truck's box at the frame's world time against the
  // segments from the camera (camera.csv's row at the frame's time: 10 fps on 0.1 s steps) to
  // the guide's chest (1.3 m) and head (1.75 m), sampled at 2,000 points.
  const auto rows = [](const std::string& text) { return test::csvNumbers(text); };
  const auto cam = rows(slurp(dir_ / "plan" / "camera.csv")), guide = rows(slurp(dir_ / "plan" / "guide.csv"));
  const auto frames_csv = rows(slurp(out / "frames.csv"));
  int blocked = 0, agree = 0;
  for (const auto& f : frames_csv) {
    const std::size_t k = static_cast<std::size_t>(std::lround(f[1] / 0.1));
    ASSERT_LT(k, cam.size());
    const double s = std::fmod(0.5 * (f[1] + 9), 16.0), X = s < 8 ? 1 + s : 9 - (s - 8);
    bool hit = false;
    for (const double gy : {1.3, 1.75})
      for (int i = 0; i <= 2000 && !hit; ++i) {
        const double a = i / 2000.0;
        const double x = cam[k][1] + a * (guide[k][1] - cam[k][1]), z = cam[k][3] + a * (guide[k][3] - cam[k][3]);
        const double y = cam[k][2] + a * (gy - cam[k][2]);
        hit = std::fabs(x - X) < 1 && std::fabs(z - 5) < 0.5 && y < 2.5;
      }
    blocked += f[4] == 0;
    agree += (f[4] == 0) == hit;
  }
  EXPECT_GT(blocked, 0) << "the truck is in the way in some frames";
  EXPECT_EQ(agree, static_cast<int>(frames_csv.size())) << "sight_exact says so exactly where it is";
}

TEST_F(CliRender, RunWritesThePlanFramesAndVideoInOneFolder) {
  const fs::path out = dir_ / "run";
  const auto r = runTourgen({"run", tour(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"guide.csv", "camera.csv", "report.json", "map.png", "frames.csv", "tour.mp4"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  const int n = report["render"]["frames_total"];
  EXPECT_EQ(static_cast<int>(frames(out).size()), n);
  // The guide stays in view in 3D too on this open walk.
  EXPECT_GT(report["render"]["guide_visible_fraction"]["mean"].get<double>(), 0.9);
  std::string why;
  const auto info = probeVideo((out / "tour.mp4").string(), why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->frames, n);
  EXPECT_EQ(info->width, 64);
}

TEST_F(CliRender, TheViewAngleIsBoundByTheFrameRenderedNotTheToursSize) {
  // framing 10 deg with fov 60: fine in the tour's 64 x 48 frame (beta up to 22.7 deg),
  // not in a portrait 24 x 96 frame (half the horizontal field 8.2 deg, beta up to 4.9).
  const std::string t = (dir_ / "framed.yaml").string();
  std::ofstream(t) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                   << "camera: {fov: 60, framing: 10}\nrender: {size: [64, 48], fps: 10, samples: 1}\n";
  for (const char* cmd : {"render", "run"}) {
    const auto r = runTourgen({cmd, t, "--out", (dir_ / cmd).string(), "--quiet", "--size", "24x96"});
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("at most 4.9 deg with camera.fov 60 deg and a 24 x 96 frame"), std::string::npos) << r.err;
  }
  // Without the framing, every planned beta stays within the portrait frame's limit.
  std::ofstream(t) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 0.5}\n"
                   << "    - {position: [2, 8], dwell: 0.5}\n"
                   << "camera: {fov: 60}\nrender: {size: [64, 48], fps: 10, samples: 1}\n";
  const auto r = runTourgen({"run", t, "--out", (dir_ / "portrait").string(), "--quiet", "--size", "24x96"});
  ASSERT_EQ(r.status, 0) << r.err;
  const double limit_deg = 0.6 * std::atan(std::tan(30 * M_PI / 180) * 24 / 96) * 180 / M_PI;
  std::istringstream csv(slurp(dir_ / "portrait" / "camera.csv"));
  std::string line;
  std::getline(csv, line);
  double max_beta = 0;
  while (std::getline(csv, line)) max_beta = std::max(max_beta, std::fabs(std::stod(line.substr(line.rfind(',') + 1))));
  EXPECT_LE(max_beta, limit_deg + 1e-3);
  EXPECT_GT(max_beta, 0.5) << "the walk should turn the view at all, or the test tests nothing";
}

TEST_F(CliRender, AFractionalFrameRatePlaysAtItsRate) {
  const fs::path out = dir_ / "fps";
  const auto r = runTourgen({"run", tour(), "--out", out.string(), "--quiet", "--fps", "12.5"});
  ASSERT_EQ(r.status, 0) << r.err;
  std::string why;
  const auto info = probeVideo((out / "tour.mp4").string(), why);
  ASSERT_TRUE(info) << why;
  EXPECT_EQ(info->rate_num, 25);
  EXPECT_EQ(info->rate_den, 2);
  EXPECT_NEAR(info->duration_s, info->frames / 12.5, 1 / 12.5);
  // render then encode keeps the rate too.
  const fs::path parts = dir_ / "fps-parts";
  ASSERT_EQ(runTourgen({"render", tour(), "--out", parts.string(), "--quiet", "--fps", "12.5"}).status, 0);
  ASSERT_EQ(runTourgen({"encode", parts.string(), "--quiet"}).status, 0);
  const auto again = probeVideo((parts / "tour.mp4").string(), why);
  ASSERT_TRUE(again) << why;
  EXPECT_EQ(again->rate_num, 25);
  EXPECT_EQ(again->rate_den, 2);
}

TEST_F(CliRender, TheDemoTourWithARecordedDragKeepsTheGuideInEveryFrame) {
  // The executed camera of the demo tour under tours/factory-demo-drag.csv, rendered small
  // and at 5 frames/s: the 3D check sees the guide in every frame.
  const fs::path out = dir_ / "drag";
  const auto r = runTourgen({"run", test::sourcePath("tours/factory-demo.yaml"), "--commands",
                             test::sourcePath("tours/factory-demo-drag.csv"), "--out", out.string(), "--quiet", "--size",
                             "160x90", "--fps", "5", "--samples", "1"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_GT(report["online"]["accepted"].get<int>(), 50) << "the drag moved the camera";
  std::istringstream csv(slurp(out / "frames.csv"));
  std::string line;
  std::getline(csv, line);
  int frames = 0;
  double least = 1;
  while (std::getline(csv, line)) ++frames, least = std::min(least, std::stod(line.substr(line.rfind(',') + 1)));
  EXPECT_EQ(frames, report["render"]["frames_total"].get<int>());
  EXPECT_GT(least, 0.5) << "the guide must be in view in every frame";
  EXPECT_EQ(report["render"]["illegal_frames"], 0);
}

TEST_F(CliRender, BadOptionsExitTwoWithOneMessage) {
  const std::string t = tour();
  struct Case {
    std::vector<std::string> args;
    std::string words;
  } cases[] = {{{"--frames", "0:99999"}, "--frames: error: must be A:B with 0 <= A < B <="},
               {{"--frames", "5:5"}, "--frames: error"},
               {{"--shard", "3/3"}, "--shard: error: must be I/N"},
               {{"--size", "0x48"}, "--size: error: must be WIDTHxHEIGHT"},
               {{"--size", "9000x10"}, "--size: error"},
               // Numbers that sscanf("%d") wrapped: 4294967297 read as 1, 4294967296 as 0.
               {{"--size", "4294967297x1"}, "--size: error: must be WIDTHxHEIGHT"},
               {{"--size", "64x48 "}, "--size: error"},
               {{"--size", "+64x48"}, "--size: error"},
               {{"--frames", "4294967296:4294967298"}, "--frames: error: must be A:B"},
               {{"--frames", "0:2x"}, "--frames: error"},
               {{"--shard", "4294967296/4294967298"}, "--shard: error: must be I/N"},
               {{"--shard", "1/99999999999"}, "--shard: error"}};
  for (const Case& c : cases) {
    std::vector<std::string> args = {"render", t, "--out", (dir_ / "bad").string(), "--quiet"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = runTourgen(args);
    EXPECT_EQ(r.status, 2) << c.words;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto none = runTourgen({"encode", (dir_ / "nothing").string()});
  EXPECT_EQ(none.status, 2);
}

TEST_F(CliRender, FrameBuffersBeyondTheMemoryBudgetAreRefusedBeforeAnyRenderer) {
  // render.size [8192, 8192] with 8 samples used 2.8 GB under --max-memory 1G. The frame
  // buffers (w x h x samples x 8 per renderer, and the frames in flight) are estimated
  // before the tour is planned: exit 2 naming the figure and the field.
  const std::string p = (dir_ / "huge.yaml").string();
  std::ofstream(p) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                   << "render:\n  fps: 10\n  size: [8192, 8192]\n  samples: 8\n";
  for (const std::string cmd : {"render", "run"}) {
    std::vector<std::string> args = {"--max-memory", "1G", cmd, p, "--out", (dir_ / "huge").string(), "--quiet"};
    if (cmd == "render") args.insert(args.end(), {"--frames", "0:1"});
    const auto r = runTourgen(args);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("huge.yaml:8: error: rendering 8192 x 8192 frames with 8 samples needs about 5.77 GB, more than "
                         "the memory budget of 1.07 GB (--max-memory); make render.size smaller or render.samples fewer"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "huge" / "frames")) << cmd;
  }
  const auto flags = runTourgen({"--max-memory", "1G", "render", tour(), "--out", (dir_ / "flags").string(), "--size",
                                 "8192x8192", "--samples", "8", "--quiet"});
  EXPECT_EQ(flags.status, 2) << flags.err;
  EXPECT_NE(flags.err.find("--size: error: rendering 8192 x 8192 frames with 8 samples needs about"), std::string::npos)
      << flags.err;
  EXPECT_NE(flags.err.find("make --size smaller or --samples fewer"), std::string::npos) << flags.err;
  // What fits renders: the same tour at 64 x 48.
  EXPECT_EQ(runTourgen({"--max-memory", "1G", "render", p, "--out", (dir_ / "small").string(), "--size", "64x48",
                        "--frames", "0:1", "--quiet"})
                .status,
            0);
}

TEST_F(CliRender, AToursWorkIsEstimatedFromItsStopsBeforeAnyLegIsPlanned) {
  // 100,000 stops with dwell 3600 took 54 s before a refusal. The least duration (dwells
  // and straight lines at guide.speed) gives the steps and the least CT'' before the model
  // is loaded: exit 2 naming the figure and what to change.
  const auto stops = [&](int n, double dwell) {
    const std::string p = (dir_ / ("stops" + std::to_string(n) + ".yaml")).string();
    std::ofstream f(p);
    f << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
      << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - &s {position: [3, 5], dwell: " << dwell << "}\n";
    for (int k = 1; k < n; ++k) f << "    - *s\n";
    return p;
  };
  const std::string days = stops(1000, 3600);
  for (const char* cmd : {"plan", "render", "run"}) {
    const auto r = runTourgen({"--max-memory", "1G", cmd, days, "--out", (dir_ / "days").string()});
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("stops1000.yaml:5: error: time_step: the tour lasts at least 3.6e+06 s (1000 stops: 3.6e+06 s "
                         "of dwells and 2.962 m of straight lines at 1.2 m/s), 3.6e+07 steps of 0.1 s; that needs about "
                         "36.9 GB, more than the memory budget of 1.07 GB (--max-memory); make time_step larger, or the "
                         "dwells shorter"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // Within the memory budget, the camera's CT'' is more than the planners take: refused too.
  const auto ct = runTourgen({"--max-memory", "8G", "plan", stops(64, 3600), "--out", (dir_ / "ct").string()});
  EXPECT_EQ(ct.status, 2) << ct.err;
  EXPECT_NE(ct.err.find("stops64.yaml:5: error: the camera cannot be planned with these settings (CT'' would have at "
                        "least 8.578e+09 cells (2.304e+06 steps of 51 x 73), more than the 4.295e+09 the planners take; the "
                        "tour lasts at least 2.304e+05 s (64 stops: 2.304e+05 s of dwells"),
            std::string::npos)
      << ct.err;
  // A few stops plan as before.
  EXPECT_EQ(runTourgen({"plan", stops(3, 1), "--out", (dir_ / "three").string()}).status, 0);
}

TEST_F(CliRender, EncodeChecksThePartsItReadsBackLikeInput) {
  // A part's report is input to encode: "size": "huge" ended in "internal error:
  // [json.exception.type_error...]" (exit 1); now exit 2 naming the file and the field.
  const fs::path out = dir_ / "parts";
  ASSERT_EQ(runTourgen({"render", tour(), "--out", out.string(), "--quiet", "--size", "64x48"}).status, 0);
  fs::path part;
  for (const auto& e : fs::directory_iterator(out / "frames"))
    if (e.path().extension() == ".json" && e.path().filename().string().rfind("part_", 0) == 0) part = e.path();
  ASSERT_FALSE(part.empty());
  const std::string good = slurp(part);
  const struct {
    std::string from, to, field;
  } edits[] = {{"\"size\": [", "\"size\": \"huge\", \"was\": [", "size:"},
               {"\"frames_total\":", "\"frames_total\": \"many\", \"was\":", "frames_total:"},
               {"\"fps\":", "\"fps\": -1, \"was\":", "fps:"}};
  for (const auto& e : edits) {
    std::string bad = good;
    const std::size_t at = bad.find(e.from);
    ASSERT_NE(at, std::string::npos) << e.from << " in " << good;
    bad.replace(at, e.from.size(), e.to);
    std::ofstream(part) << bad;
    const auto r = runTourgen({"encode", out.string(), "--quiet"});
    EXPECT_EQ(r.status, 2) << e.field << ": " << r.err;
    EXPECT_NE(r.err.find(part.filename().string() + ": error: " + e.field), std::string::npos) << r.err;
  }
  std::ofstream(part) << "{ not json";
  const auto r = runTourgen({"encode", out.string(), "--quiet"});
  EXPECT_EQ(r.status, 2) << r.err;  // was skipped, then "no finished render part here"
  EXPECT_NE(r.err.find(part.filename().string() + ": error: is not the JSON report"), std::string::npos) << r.err;
  std::ofstream(part) << good;
  EXPECT_EQ(runTourgen({"encode", out.string(), "--quiet"}).status, 0);
}

TEST_F(CliRender, EncodeNeverWaitsOnAPartFileAFifoTookTheNameOf) {
  // encode opened a part's .json and .csv blocking: a FIFO under either name (a shared
  // folder) stopped it for ever; a file of gigabytes was read whole. Both are refused now,
  // named, exit 2 (the timeout only guards the test against the old hang).
  const fs::path out = dir_ / "fifo";
  ASSERT_EQ(runTourgen({"render", tour(), "--out", out.string(), "--quiet"}).status, 0);
  fs::path json;
  for (const auto& e : fs::directory_iterator(out / "frames"))
    if (e.path().extension() == ".json" && e.path().filename().string().rfind("part_", 0) == 0) json = e.path();
  ASSERT_FALSE(json.empty());
  const fs::path csv = fs::path(json).replace_extension(".csv");
  const std::string good_json = slurp(json), good_csv = slurp(csv);
  for (const fs::path& p : {json, csv}) {
    fs::remove(p);
    ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
    const auto r = runTourgen({"encode", out.string(), "--quiet"}, "timeout 20 ");
    EXPECT_EQ(r.status, 2) << p << ": " << r.err;
    EXPECT_NE(r.err.find(p.filename().string() + ": error: is not a regular file"), std::string::npos) << r.err;
    fs::remove(p);
    std::ofstream(p) << (p == json ? good_json : good_csv);
  }
  {  // rows far beyond what the part's frames take
    std::ofstream(csv, std::ios::app) << std::string(1 << 20, '9') << "\n";
    const auto r = runTourgen({"encode", out.string(), "--quiet"});
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(csv.filename().string() + ": error: is "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("a render part's file is at most"), std::string::npos) << r.err;
    std::ofstream(csv) << good_csv;
  }
  EXPECT_EQ(runTourgen({"encode", out.string(), "--quiet"}).status, 0);
}

TEST_F(CliRender, EncodeRefusesAPartWhoseRowsAnOlderTourgenWroteAndNamesIt) {
  // Two shards; the second's rows cut back to the old three columns (frame,t,visible_fraction).
  const std::string t = tour();
  const fs::path out = dir_ / "old_part";
  for (const char* s : {"0/2", "1/2"}) ASSERT_EQ(runTourgen({"render", t, "--out", out.string(), "--shard", s, "--quiet"}).status, 0);
  fs::path second;
  for (const auto& e : fs::directory_iterator(out / "frames"))
    if (e.path().extension() == ".csv" && e.path().filename().string().rfind("part_000000_", 0) != 0) second = e.path();
  ASSERT_FALSE(second.empty());
  std::istringstream in(slurp(second));
  std::string old_rows;
  for (std::string line; std::getline(in, line);) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), 4) << line;
    old_rows += line.substr(0, line.find(',', line.find(',', line.find(',') + 1) + 1)) + "\n";
  }
  std::ofstream(second, std::ios::trunc) << old_rows;
  const auto r = runTourgen({"encode", out.string(), "--quiet"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(second.filename().string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has rows of 3 columns"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("render this part again (tourgen render --frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "frames.csv"));
  // Rendered again, the part is merged.
  ASSERT_EQ(runTourgen({"render", t, "--out", out.string(), "--shard", "1/2", "--quiet"}).status, 0);
  const auto again = runTourgen({"encode", out.string(), "--quiet"});
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(slurp(out / "frames.csv").rfind("frame,t,visible_fraction,camera_h,sight_exact\n", 0), 0u);
}

TEST_F(CliRender, AFullDiskEndsWithOneMessageAndNoFolderThatLooksFinished) {
  // A file-size limit of 8 KB stands in for a full disk: the first frame or the video
  // that grows past it fails to write (EFBIG).
  const fs::path out = dir_ / "full";
  const auto r = runTourgen({"run", tour(), "--out", out.string(), "--quiet", "--size", "320x240"}, "ulimit -f 16; ");
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("error: cannot"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "a failed run leaves no output folder";
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".full.partial"), std::string::npos) << "the staging folder is removed";
  // render (shards write in place): the part gets no .done marker, so encode refuses it.
  const fs::path part = dir_ / "part";
  const auto rr = runTourgen({"render", tour(), "--out", part.string(), "--quiet", "--size", "320x240"}, "ulimit -f 16; ");
  EXPECT_EQ(rr.status, 2) << rr.err;
  for (const auto& e : fs::directory_iterator(part / "frames")) EXPECT_NE(e.path().extension(), ".done");
  EXPECT_EQ(runTourgen({"encode", part.string(), "--quiet"}).status, 2);
}

TEST_F(CliRender, AModelAsTheAvatarIsRenderedInstead) {
  // render.avatar: a tall box stands in for the guide; the frames differ from the
  // built-in figure's, and the guide is still seen (its visible share is measured).
  const std::string t = tour();
  const std::string figure = (dir_ / "figure.wrl").string();
  std::ofstream(figure) << "#VRML V2.0 utf8\nTransform { translation 0 0.9 0 children Shape { appearance Appearance { "
                           "material Material { diffuseColor 0 0.6 1 } } geometry Box { size 0.5 1.8 0.3 } } }\n";
  std::string text = slurp(t);
  text.replace(text.find("render: {"), 9, "render: {avatar: " + figure + ", ");
  std::ofstream(t) << text;
  const auto r = runTourgen({"render", t, "--out", (dir_ / "box").string(), "--frames", "0:3", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(frames(dir_ / "box").size(), 3u);
  const std::string csv = slurp(dir_ / "box" / "frames" / "part_000000_000003.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  const double visible = std::stod(csv.substr(csv.rfind(',') + 1));
  EXPECT_GT(visible, 0.0) << csv;
  // A missing avatar model is a tour error.
  text.replace(text.find(figure), figure.size(), (dir_ / "nope.wrl").string());
  std::ofstream(t) << text;
  const auto bad = runTourgen({"render", t, "--out", (dir_ / "nope").string(), "--frames", "0:3", "--quiet"});
  EXPECT_EQ(bad.status, 2) << bad.err;
}

TEST_F(CliRender, AnUnreadableTextureWarnsAndTheFrameRendersWithoutIt) {
  std::ofstream(dir_ / "broken.png") << "this is not an image\n";
  const fs::path model = dir_ / "textured.wrl";
  // The rooms inlined from beside the model (a reference outside its folder is not followed).
  fs::copy_file(test::sourcePath("tests/data/good/two_rooms.wrl"), dir_ / "two_rooms.wrl");
  std::ofstream(model) << "#VRML V2.0 utf8\n"
                       << "Inline { url \"two_rooms.wrl\" }\n"
                       << "Transform { translation 8 1 8 children Shape { appearance Appearance { texture ImageTexture "
                          "{ url \"broken.png\" } } geometry Box { size 1 1 1 } } }\n";
  const auto r = runTourgen({"render", tour(model.string()), "--out", (dir_ / "tex").string(), "--frames", "0:2", "--quiet"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("broken.png\" cannot be read"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("renders untextured"), std::string::npos) << r.err;
  EXPECT_EQ(frames(dir_ / "tex").size(), 2u);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(CliRenderCamera, AnEarlierPlansCameraRendersAChangedModelFrameByFrame) {
  // plan on two_rooms.wrl; render --camera of that plan: the same frames as the plan's own
  // render but for the CSV's rounding (within 1 % of the pixels of any frame); on a copy of
  // the model with a box added near the stop, --camera renders the same frames and tourgen
  // diff finds the box in some of them. A plan that does not match: exit 2 at its line.
  const test::ScratchDir dir("render_camera");
  std::ifstream in(test::sourcePath("tests/data/good/two_rooms.wrl"));
  const std::string model((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  dir.write("rooms.wrl", model);
  dir.write("changed.wrl", model + "\nTransform { translation 3.6 0.4 -4.4 children Shape { appearance Appearance { "
                                   "material Material { diffuseColor 1 0 0 } } geometry Box { size 0.3 0.8 0.3 } } }\n");
  auto tour = [&](const std::string& name, const std::string& m, double step) {
    return dir.write(name, "model: " + m + "\ntime_step: " + std::to_string(step) +
                               "\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                               "render: {size: [64, 48], fps: 10, samples: 2}\n");
  };
  const std::string a = tour("a.yaml", "rooms.wrl", 0.1), b = tour("b.yaml", "changed.wrl", 0.1);
  const fs::path plan = dir.dir / "plan", own = dir.dir / "own", again = dir.dir / "again", changed = dir.dir / "changed";
  ASSERT_EQ(runTourgen({"plan", a, "--out", plan.string()}).status, 0);
  ASSERT_EQ(runTourgen({"render", a, "--out", own.string(), "--quiet"}).status, 0);
  const auto r = runTourgen({"render", a, "--out", again.string(), "--quiet", "--camera", plan.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto same = runTourgen({"diff", (own / "frames").string(), (again / "frames").string(), "--fail-fraction", "0.01"});
  EXPECT_EQ(same.status, 0) << same.out << same.err;
  const auto rc = runTourgen({"render", b, "--out", changed.string(), "--quiet", "--camera", plan.string()});
  ASSERT_EQ(rc.status, 0) << rc.err;
  const auto found = runTourgen({"diff", (again / "frames").string(), (changed / "frames").string(), "--json"});
  EXPECT_EQ(found.status, 1) << found.err;
  const auto j = nlohmann::json::parse(found.out);
  EXPECT_GT(j["changed_frames"].get<int>(), 0);
  EXPECT_GT(j["frames"].get<int>(), 10);
  // Not one plan: camera.csv cut short; another time step.
  fs::create_directories(dir.dir / "cut");
  fs::copy_file(plan / "guide.csv", dir.dir / "cut" / "guide.csv");
  const std::string camera = slurp(plan / "camera.csv");
  dir.write("cut/camera.csv", camera.substr(0, camera.find('\n', camera.find('\n') + 1) + 1));
  const auto cut = runTourgen({"render", a, "--out", (dir.dir / "x").string(), "--camera", (dir.dir / "cut").string()});
  EXPECT_EQ(cut.status, 2);
  EXPECT_NE(cut.err.find("camera.csv: error: has 1 rows but guide.csv has"), std::string::npos) << cut.err;
  const std::string slow = tour("slow.yaml", "rooms.wrl", 0.2);
  const auto step = runTourgen({"render", slow, "--out", (dir.dir / "y").string(), "--camera", plan.string()});
  EXPECT_EQ(step.status, 2);
  EXPECT_NE(step.err.find("guide.csv:3: error: t = 0.1"), std::string::npos) << step.err;
  EXPECT_FALSE(fs::exists(dir.dir / "x" / "frames"));
}

}  // namespace
}  // namespace tourgen
