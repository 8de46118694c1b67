// Tour files: the demo tour reads; malformed tours give one line-numbered error each.
#include <gtest/gtest.h>

#include <algorithm>
#include <sys/stat.h>

#include <cmath>

#include <filesystem>
#include <fstream>

#include "test_paths.h"
#include "tourgen/tour/tour.h"
#include "tourgen/tour/tour_write.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

TEST(TourFile, TheDemoTourReads) {
  Diagnostics diag;
  auto t = readTourFile(test::sourcePath("tours/factory-demo.yaml"), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(t->name, "factory-demo");
  EXPECT_TRUE(fs::equivalent(t->model, test::sourcePath("models/factory.wrl")));
  EXPECT_GE(t->guide.stops.size(), 6u);
  EXPECT_LE(t->guide.stops.size(), 10u);
  EXPECT_EQ(t->guide.stops[0].label, "Entrance");
  EXPECT_DOUBLE_EQ(t->guide.stops[1].x_m, -15);
  EXPECT_DOUBLE_EQ(t->guide.stops[1].z_m, 13);
  ASSERT_TRUE(t->guide.stops[1].face_xz_m);
  EXPECT_DOUBLE_EQ(t->guide.start_heading_deg, 90);
  EXPECT_DOUBLE_EQ(t->camera.l_max_m, 6.0);
  EXPECT_EQ(t->preferences.size(), 3u);
  EXPECT_DOUBLE_EQ(t->preferences[1].w[2], 2.0);
  EXPECT_EQ(t->planner, "best-first");
  EXPECT_FALSE(t->floor_y_m);
  EXPECT_EQ(t->render.width_px, 1280);
}

/// A valid tour; each malformed case replaces one line of it (or appends one).
const char* kBase =
    "model: m.wrl\n"                                             // 1
    "time_step: 0.1\n"                                           // 2
    "layout:\n"                                                  // 3
    "  walk_band: [0.1, 2.0]\n"                                  // 4
    "guide:\n"                                                   // 5
    "  speed: 1.2\n"                                             // 6
    "  start: {position: [0, 0], heading: 0}\n"                  // 7
    "  stops:\n"                                                 // 8
    "    - {position: [1, 2], dwell: 3, label: A}\n"             // 9
    "    - position: [3, 4]\n"                                   // 10
    "      dwell: 2\n"                                           // 11
    "camera:\n"                                                  // 12
    "  distance: {min: 1, neutral: 3, max: 6}\n"                 // 13
    "  fov: 60\n"                                                // 14
    "preferences:\n"                                             // 15
    "  - {from: 0, to: 30, l0: 3, alpha0: 0, w: [1, 1, 1, 1]}\n"  // 16
    "planner: optimal\n"                                         // 17
    "render:\n"                                                  // 18
    "  size: [640, 480]\n";                                      // 19

std::string replaceLine(const std::string& text, int line, const std::string& with) {
  std::string out;
  int n = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string l = text.substr(start, end - start);
    out += (n == line ? with : l) + "\n";
    start = end + 1;
    ++n;
  }
  return out;
}

class TourFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_tours_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    fs::copy_file(test::sourcePath("tests/data/good/one_box.wrl"), dir_ / "m.wrl", fs::copy_options::overwrite_existing);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string p = (dir_ / ("t" + std::to_string(count_++) + ".yaml")).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
  int count_ = 0;
};

TEST_F(TourFiles, TheBaseTourIsValid) {
  Diagnostics diag;
  auto t = readTourFile(write(kBase), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(t->guide.stops.size(), 2u);
  EXPECT_EQ(t->guide.stops[1].line, 10);
  EXPECT_EQ(t->guide.stops[1].label, "Stop 2");
  EXPECT_EQ(t->planner, "optimal");
}

TEST_F(TourFiles, CameraHeightLevelsReadAndTheirBadValuesAreRefusedAtTheirLine) {
  // Levels, the vertical speed, h0 and the fifth weight, the ceiling; then a plain height.
  // (Replaced from the bottom up, so the earlier lines keep their numbers.)
  const std::string levels = replaceLine(
      replaceLine(replaceLine(kBase, 16, "  - {from: 0, to: 30, l0: 3, alpha0: 0, h0: 3.3, w: [1, 1, 1, 1, 0.5]}"), 14,
                  "  fov: 60\n  height: {min: 1.3, max: 4.1, step: 0.4, neutral: 2.1}\n  vertical_speed: 4"),
      4, "  walk_band: [0.1, 2.0]\n  ceiling: 6");
  Diagnostics diag;
  auto t = readTourFile(write(levels), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_TRUE(t->camera.height_levels);
  EXPECT_DOUBLE_EQ(t->camera.height_min_m, 1.3);
  EXPECT_DOUBLE_EQ(t->camera.height_max_m, 4.1);
  EXPECT_DOUBLE_EQ(t->camera.height_step_m, 0.4);
  EXPECT_DOUBLE_EQ(t->camera.height_neutral_m, 2.1);
  EXPECT_DOUBLE_EQ(t->camera.height_m, 2.1);
  EXPECT_DOUBLE_EQ(t->camera.vertical_speed_mps, 4);
  EXPECT_DOUBLE_EQ(t->preferences[0].h0_m, 3.3);
  EXPECT_DOUBLE_EQ(t->preferences[0].w5, 0.5);
  ASSERT_TRUE(t->ceiling_m);
  EXPECT_DOUBLE_EQ(*t->ceiling_m, 6);
  // One level (min == max) is one height: the 2D planner at it.
  auto one = readTourFile(write(replaceLine(kBase, 14, "  fov: 60\n  height: {min: 2, max: 2, step: 0.4}")), diag);
  ASSERT_TRUE(one);
  EXPECT_FALSE(one->camera.height_levels);
  EXPECT_DOUBLE_EQ(one->camera.height_m, 2);
  struct Case {
    int line;
    std::string with;
    int expect_line;
    const char* words;
  };
  const std::string h = "  fov: 60\n  height: ";
  const std::vector<Case> cases = {
      {14, h + "{min: 4, max: 2, step: 0.4}", 15, "camera.height.min must be <= camera.height.max"},
      {14, h + "{min: 1.3, max: 4.1, step: 0}", 15, "camera.height.step must be between 0.01 and 100 (got 0)"},
      {14, h + "{min: 0.1, max: 99, step: 0.01}", 15, "levels; at most 64: make camera.height.step larger"},
      {14, h + "{min: 1.3, max: 4.0, step: 0.4}", 15, "camera.height.max 4 is not a level"},
      {14, h + "{min: 1.3, max: 4.1, step: 0.4, neutral: 5}", 15, "camera.height.neutral must lie between min and max"},
      {14, h + "{min: 1.3, max: 4.1}", 15, "camera.height.step is missing"},
      {14, h + "{min: 1.3, max: 4.1, step: 0.4, top: 3}", 15, "unknown key \"camera.height.top\""},
      {14, h + "{min: 1.3, max: 1e9, step: 0.4}", 15, "camera.height.max must be between 0.05 and 100"},
      {14, "  fov: 60\n  vertical_speed: 0", 15, "camera.vertical_speed must be between 0.01 and 100 (got 0)"},
      {16, "  - {from: 0, to: 30, h0: 3}", 16, "preferences[0].h0 is a preferred camera height: it needs camera.height levels"},
      {16, "  - {from: 0, to: 30, w: [1, 1, 1, 1, 1]}", 16, "preferences[0].w[4] weighs the camera height term"},
      {4, "  ceiling: 0", 4, "layout.ceiling must be between 0.1 and 100 (got 0)"},
  };
  for (const Case& c : cases) {
    Diagnostics bad;
    EXPECT_FALSE(readTourFile(write(replaceLine(kBase, c.line, c.with)), bad)) << c.with;
    ASSERT_EQ(bad.errorCount(), 1) << c.with;
    EXPECT_EQ(bad.firstError()->line, c.expect_line) << c.with << ": " << formatDiagnostic(*bad.firstError());
    EXPECT_NE(bad.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*bad.firstError());
  }
  // h0 outside the levels, with levels.
  Diagnostics bad;
  EXPECT_FALSE(readTourFile(write(replaceLine(replaceLine(kBase, 16, "  - {from: 0, to: 30, h0: 5}"), 14,
                                              h + "{min: 1.3, max: 4.1, step: 0.4}")),
                            bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_NE(bad.firstError()->message.find("preferences[0].h0 must lie within camera.height's levels"), std::string::npos)
      << formatDiagnostic(*bad.firstError());
}

TEST_F(TourFiles, TheWorldsTimeOffsetReadsWrittenBackAndItsBadValuesAreRefusedAtTheirLine) {
  Diagnostics diag;
  auto none = readTourFile(write(kBase), diag);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->world.time_offset_s, 0.0);
  EXPECT_EQ(none->world.line, 0);
  auto t = readTourFile(write(std::string(kBase) + "world:\n  time_offset: -12.5\n"), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_DOUBLE_EQ(t->world.time_offset_s, -12.5);
  EXPECT_EQ(t->world.line, 21);
  // A saved tour keeps it (the page's save writes the tour back).
  std::string why;
  const std::string saved = (dir_ / "saved.yaml").string();
  ASSERT_TRUE(writeTourFile(*t, saved, why)) << why;
  auto back = readTourFile(saved, diag);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(back->world.time_offset_s, -12.5);
  // The boundary is taken; past it, and other keys, are refused at their line.
  EXPECT_TRUE(readTourFile(write(std::string(kBase) + "world:\n  time_offset: 86400\n"), diag));
  struct Case {
    std::string with;
    int line;
    const char* words;
  };
  const std::vector<Case> cases = {
      {"world:\n  time_offset: 86400.5\n", 21, "world.time_offset must be between -86400 and 86400"},
      {"world:\n  time_offset: nan\n", 21, "world.time_offset"},
      {"world:\n  time_offset: soon\n", 21, "world.time_offset"},
      {"world:\n  movers: []\n  time_offst: 2\n", 22, "unknown key \"world.time_offst\""},
      {"world: 5\n", 20, "world"},
  };
  for (const Case& c : cases) {
    Diagnostics bad;
    EXPECT_FALSE(readTourFile(write(std::string(kBase) + c.with), bad)) << c.with;
    ASSERT_EQ(bad.errorCount(), 1) << c.with;
    EXPECT_EQ(bad.firstError()->line, c.line) << c.with << ": " << formatDiagnostic(*bad.firstError());
    EXPECT_NE(bad.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*bad.firstError());
  }
}

/// kBase with world.movers: one mover per entry of `movers` (each the text after "- ").
std::string withMovers(const std::vector<std::string>& movers) {
  std::string text = std::string(kBase) + "world:\n  time_offset: 0\n  movers:\n";  // movers: line 22
  for (const std::string& m : movers) text += "    - " + m + "\n";
  return text;
}

TEST_F(TourFiles, MoversReadWithTheirDefaults) {
  Diagnostics diag;
  auto t = readTourFile(write(withMovers({
               "label: AGV_1\n      shape: {box: [1.2, 0.5, 0.8]}\n      path: [[-20, 3], [20, 3], [20, 6], [-20, 6]]\n"
               "      speed: 1.5\n      loop: true\n      start: 5.0\n      colour: [0.9, 0.6, 0.1]",
               "{shape: {cylinder: [0.4, 1.8]}, path: [[0, 0], [0, -5]]}"})),
                        diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  ASSERT_EQ(t->world.movers.size(), 2u);
  const MoverSpec& a = t->world.movers[0];
  EXPECT_EQ(a.label, "AGV_1");
  EXPECT_EQ(a.line, 23);
  EXPECT_EQ(a.shape, MoverSpec::Shape::Box);
  EXPECT_EQ(a.size_m[0], 1.2);
  EXPECT_EQ(a.size_m[1], 0.5);
  EXPECT_EQ(a.size_m[2], 0.8);
  ASSERT_EQ(a.path_xz_m.size(), 4u);
  EXPECT_EQ(a.path_xz_m[2], std::make_pair(20.0, 6.0));
  EXPECT_EQ(a.speed_mps, 1.5);
  EXPECT_TRUE(a.loop);
  EXPECT_EQ(a.start_s, 5.0);
  EXPECT_TRUE(a.has_colour);
  EXPECT_EQ(a.colour[1], 0.6);
  const MoverSpec& b = t->world.movers[1];  // the defaults
  EXPECT_EQ(b.label, "mover 2");
  EXPECT_EQ(b.shape, MoverSpec::Shape::Cylinder);
  EXPECT_EQ(b.size_m[0], 0.4);
  EXPECT_EQ(b.size_m[1], 1.8);
  EXPECT_EQ(b.speed_mps, 1.0);
  EXPECT_FALSE(b.loop);
  EXPECT_EQ(b.start_s, 0.0);
  EXPECT_FALSE(b.has_colour);
  // The bounds themselves are taken: 64 movers, 10,000 points in all, 20 m/s, 50 m, 1 mm.
  std::vector<std::string> many(kMaxMovers, "");
  for (std::size_t k = 0; k < many.size(); ++k) {
    std::string path = "[";
    const std::size_t points = k == 0 ? kMaxMoverPathPoints - 2 * (kMaxMovers - 1) : 2;
    // A zigzag 0.11 m a segment: 1.1 km for the first, within the 5 km a path may be.
    for (std::size_t i = 0; i < points; ++i)
      path += (i ? ", [" : "[") + std::string(i % 2 ? "0.1" : "0") + ", " + std::to_string(0.05 * i) + "]";
    many[k] = "{label: m" + std::to_string(k) + ", shape: {box: [50, 50, 50]}, speed: 20, path: " + path + "]}";
  }
  many[1] = "{label: m1, shape: {cylinder: [50, 0.001]}, path: [[0, 0], [0.001, 0]]}";
  auto full = readTourFile(write(withMovers(many)), diag);
  ASSERT_TRUE(full) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(full->world.movers.size(), kMaxMovers);
  EXPECT_EQ(full->world.movers[0].path_xz_m.size(), kMaxMoverPathPoints - 2 * (kMaxMovers - 1));
}

TEST_F(TourFiles, BadMoversAreRefusedAtTheirLineNamingTheField) {
  struct Case {
    std::vector<std::string> movers;
    int line;
    const char* words;
  };
  const std::string box = "shape: {box: [1.2, 0.5, 0.8]}";
  const std::string path = "path: [[0, 0], [4, 0]]";
  auto one = [&](const std::string& extra) { return std::vector<std::string>{"{" + box + ", " + path + extra + "}"}; };
  auto shaped = [&](const std::string& shape) { return std::vector<std::string>{"{shape: " + shape + ", " + path + "}"}; };
  auto pathed = [&](const std::string& p) { return std::vector<std::string>{"{" + box + ", path: " + p + "}"}; };
  std::string long_path = "[";
  for (std::size_t i = 0; i <= kMaxMoverPathPoints; ++i) long_path += (i ? ", [" : "[") + std::to_string(i) + ", 0]";
  long_path += "]";
  std::string half_path = "[";  // 5001 points 0.1 m apart: two of them are over the bound
  for (std::size_t i = 0; i <= kMaxMoverPathPoints / 2; ++i) half_path += (i ? ", [" : "[") + std::to_string(0.1 * i) + ", 0]";
  half_path += "]";
  const std::vector<Case> cases = {
      {pathed("[[0, 0]]"), 23, "world.movers[0].path must be a list of at least 2 points"},
      {pathed("[]"), 23, "world.movers[0].path must be a list of at least 2 points"},
      {pathed("[[0, 0], [1, 1], [1, 1]]"), 23, "world.movers[0].path[2] is the same point as the point before it"},
      {pathed("[[0, 0], [0.0004, 0]]"), 23, "world.movers[0].path[1] is 0.0004 m from the point before it"},
      {pathed("[[0, 0], [1, 0], [1, 1], [0, 0]], loop: true"), 23, "a loop closes by itself: remove the last point"},
      {pathed("[[0, 0], [1, 0, 2]]"), 23, "world.movers[0].path[1] must be a list of 2 numbers"},
      {pathed("[[0, 0], [1e6, 0]]"), 23, "world.movers[0].path[1] must lie within 100000 m"},
      {pathed("[[0, 0], [3000, 0], [3000, 2500]]"), 23, "world.movers[0].path is 5500 m long"},
      {pathed(long_path), 23, "world.movers[0].path holds 10001 points; world.movers take at most 10000 path points in all (10000 left"},
      {std::vector<std::string>(2, "{" + box + ", path: " + half_path + "}"), 24,
       "world.movers[1].path holds 5001 points; world.movers take at most 10000 path points in all (4999 left"},
      {one(", speed: 0"), 23, "world.movers[0].speed must be in (0, 20] m/s (got 0)"},
      {one(", speed: -1"), 23, "world.movers[0].speed must be in (0, 20] m/s"},
      {one(", speed: 1e9"), 23, "world.movers[0].speed must be in (0, 20] m/s (got 1e+09)"},
      {one(", speed: .nan"), 23, "world.movers[0].speed must be a finite number"},
      {one(", start: 1e6"), 23, "world.movers[0].start must be between -86400 and 86400"},
      {one(", loop: maybe"), 23, "world.movers[0].loop must be one of true, false"},
      {one(", colour: [1, 0.5, 2]"), 23, "world.movers[0].colour[2] must be in [0, 1]"},
      {one(", colour: [1, 0.5]"), 23, "world.movers[0].colour must be a list of 3 numbers"},
      {one(", label: \"\""), 23, "world.movers[0].label is empty"},
      {one(", sped: 2"), 23, "unknown key \"world.movers[0].sped\"; did you mean \"speed\"?"},
      {shaped("{box: [1.2, 0, 0.8]}"), 23, "world.movers[0].shape.box[1] must be in (0, 50] m (got 0)"},
      {shaped("{box: [1.2, 0.5, 1e9]}"), 23, "world.movers[0].shape.box[2] must be in (0, 50] m (got 1e+09)"},
      {shaped("{box: [1.2, 0.5]}"), 23, "world.movers[0].shape.box must be [length, height, width]"},
      {shaped("{cylinder: [-0.4, 1]}"), 23, "world.movers[0].shape.cylinder[0] must be in (0, 50] m"},
      {shaped("{cylinder: [0.4, 1, 2]}"), 23, "world.movers[0].shape.cylinder must be [radius, height]"},
      {shaped("{box: [1, 1, 1], cylinder: [1, 1]}"), 23, "world.movers[0].shape must be one of {box"},
      {shaped("{sphere: 1}"), 23, "unknown key \"world.movers[0].shape.sphere\""},
      {shaped("box"), 23, "world.movers[0].shape must be a mapping"},
      {{"{" + path + "}"}, 23, "world.movers[0].shape is missing"},
      {{"{" + box + "}"}, 23, "world.movers[0].path is missing"},
      {{"{label: AGV, " + box + ", " + path + "}", "{label: AGV, " + box + ", " + path + "}"}, 24,
       "world.movers[1].label \"AGV\" is the label of the mover at line 23 too"},
      {{"{label: mover 2, " + box + ", " + path + "}", "{" + box + ", " + path + "}"}, 24,
       "world.movers[1].label \"mover 2\" is the label of the mover at line 23 too"},
      {{"7"}, 23, "world.movers[0] must be a mapping"},
      {std::vector<std::string>(kMaxMovers + 1, "{" + box + ", " + path + "}"), 23, "world.movers holds 65 movers; at most 64"},
  };
  for (const Case& c : cases) {
    Diagnostics bad;
    const std::string text = withMovers(c.movers);
    EXPECT_FALSE(readTourFile(write(text), bad)) << text.substr(0, 600);
    ASSERT_EQ(bad.errorCount(), 1) << text.substr(0, 600);
    EXPECT_EQ(bad.firstError()->line, c.line) << formatDiagnostic(*bad.firstError());
    EXPECT_NE(bad.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*bad.firstError());
  }
  Diagnostics bad;
  EXPECT_FALSE(readTourFile(write(std::string(kBase) + "world:\n  movers: {label: AGV}\n"), bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_EQ(bad.firstError()->line, 21);
  EXPECT_NE(bad.firstError()->message.find("world.movers must be a list of movers"), std::string::npos)
      << formatDiagnostic(*bad.firstError());
}

TEST_F(TourFiles, MalformedToursGiveOneLineNumberedError) {
  struct Case {
    int line;  // the line replaced (0: the whole text is `with`)
    std::string with;
    int expect_line;
    const char* words;
  };
  const std::vector<Case> cases = {
      {0, "guide: [unclosed\n", 1, "not valid YAML"},  // noticed at the end: the last line is named
      {0, "", 1, "empty"},
      {0, "- just\n- a list\n", 1, "must be a mapping"},
      {1, "modle: m.wrl", 1, "did you mean \"model\"?"},
      {1, "name: x", 1, "model is missing"},
      {1, "model: no_such_model.wrl", 1, "not found"},
      {2, "time_step: fast", 2, "time_step must be a number (got \"fast\")"},
      {2, "time_step: 0", 2, "time_step must be between 0.001 and 10"},
      {2, "up: x", 2, "up must be one of auto, y, z"},
      {2, "units: -1", 2, "units must be between 1e-06 and 1e+06 (got -1)"},
      {2, "units: 1e-50", 2, "units must be between 1e-06 and 1e+06 (got 1e-50)"},
      {4, "  walk_band: [2.0, 0.1]", 4, "layout.walk_band must be [LO, HI] with LO < HI"},
      {4, "  walk_band: 2", 4, "layout.walk_band must be a list of 2 numbers"},
      {6, "  speed: 0", 6, "guide.speed must be between 0.05 and 20 (got 0)"},
      // Issue 15's numbers that took minutes and gigabytes, each refused at its line now.
      {6, "  speed: 1e-300", 6, "guide.speed must be between 0.05 and 20 (got 1e-300)"},
      {6, "  turn_rate: 1e-9", 6, "guide.turn_rate must be between 1 and 3600 (got 1e-09)"},
      {6, "  acceleration: 1e-9", 6, "guide.acceleration must be between 0.05 and 100 (got 1e-09)"},
      {6, "  radius: 100", 6, "guide.radius must be between 0.05 and 5 (got 100)"},
      {6, "  speed: 1.2\n  radius: 0.3\n  radius: -3", 8, "duplicate key \"guide.radius\""},
      {4, "  cell: 0.001", 4, "layout.cell must be between 0.01 and 2 (got 0.001)"},
      {4, "  cell: 100", 4, "layout.cell must be between 0.01 and 2 (got 100)"},
      {4, "  margin: 1e5", 4, "layout.margin must be between 0 and 100 (got 100000)"},
      {9, "    - {position: [1, 2], dwell: 1e9, label: A}", 9, "guide.stops[0].dwell must be between 0 and 3600 (got 1e+09)"},
      {9, "    - {position: [1, 2], dwell: 3, label: \"A\\0B\"}", 9, "guide.stops[0].label must not hold control characters"},
      {9, "    - {position: [1, 2], dwell: 3, label: A\xff\xfe" "B}", 9, "guide.stops[0].label is not valid UTF-8"},
      {1, "model: m.wrl\nname: \"tab\\there\"", 2, "name must not hold control characters"},
      {13, "  distance: {min: 1, neutral: 3, max: 1e6}", 13, "camera.distance.max must be between 0.01 and 1000 (got 1e+06)"},
      {14, "  fov: 60\n  angle: {step: 1e-6}", 15, "camera.angle.step must be in [0.1, 90] degrees (got 1e-06)"},
      {16, "  - {from: 0, to: 30, alpha0: 1e300}", 16, "preferences[0].alpha0 must be between -180 and 180 (got 1e+300)"},
      {16, "  - {from: 0, to: 30, w: [1, 1e308, 1, 1]}", 16, "preferences[0].w[1] must be at most 1e6"},
      {7, "  begin: {position: [0, 0]}", 7, "unknown key \"guide.begin\""},
      {0, "model: m.wrl\nguide:\n  start: {position: [0, 0]}\n  stops: []\n", 4, "at least one stop"},
      {9, "    - {position: [1, 2], dwel: 3}", 9, "did you mean \"dwell\"?"},
      {9, "    - {position: 5, dwell: 3}", 9, "guide.stops[0].position must be a list of 2 numbers"},
      {11, "      dwell: -2", 11, "guide.stops[1].dwell must be between 0 and 3600 (got -2)"},
      {13, "  distance: {min: 5, neutral: 3, max: 2}", 13, "camera.distance.min must be <= camera.distance.max"},
      {13, "  distance: {min: 1, neutral: 9, max: 6}", 13, "camera.distance.neutral must lie between min and max"},
      {14, "  fov: 200", 14, "camera.fov must be in (0, 180) degrees"},
      {14, "  framing: 75", 14, "camera.framing must be in (-60, 60) degrees"},
      {14, "  smoothing: maybe", 14, "camera.smoothing must be one of on, off (got \"maybe\")"},
      {14, "  smoothing: {max_accel: 0}", 14, "camera.smoothing.max_accel must be in (0, 100] m/s^2 (got 0)"},
      {14, "  smoothing: {max_jerk: -3}", 14, "camera.smoothing.max_jerk must be in (0, 10000] m/s^3 (got -3)"},
      {14, "  smoothing: {time_scale: 60}", 14, "camera.smoothing.time_scale must be in [0.05, 10] s (got 60)"},
      {14, "  smoothing: {max_acel: 2}", 14, "did you mean \"max_accel\"?"},
      {14, "  smoothing: [1, 2]", 14, "camera.smoothing must be a mapping"},
      {4, "  margin: -1", 4, "layout.margin must be between 0 and 100 (got -1)"},
      {16, "  - {from: 30, to: 10}", 16, "preferences[0] must have from < to"},
      {16, "  - {from: 0, to: 30, w: [1, 1, -1, 1]}", 16, "preferences[0].w[2] must be >= 0 (got -1)"},
      {17, "planner: fastest", 17, "planner must be one of best-first, optimal, reactive, receding"},
      // Issue 19: the receding camera's window and budget, the guide's perturbation.
      {14, "  window: 0", 14, "camera.window must be a whole number of time steps 1..100000, or whole (got 0)"},
      {14, "  window: 2.5", 14, "camera.window must be a whole number of time steps 1..100000, or whole (got 2.5)"},
      {14, "  window: soon", 14, "camera.window must be a number (got \"soon\")"},
      {14, "  budget_us: -5", 14, "camera.budget_us must be between 0 and 1e+07 (got -5)"},
      {6, "  perturb: {speed: 2}", 6, "guide.perturb.speed must be between 0 and 0.9 (got 2)"},
      {6, "  perturb: {pauses: -1}", 6, "guide.perturb.pauses must be a whole number 0..1000 (got -1)"},
      {6, "  perturb: {seed: 1.5}", 6, "guide.perturb.seed must be a whole number 0..4294967295 (got 1.5)"},
      {6, "  perturb: {pause: 1e9}", 6, "guide.perturb.pause must be between 0 and 600 (got 1e+09)"},
      {6, "  perturb: {every: 0}", 6, "guide.perturb.every must be between 0.1 and 3600 (got 0)"},
      {6, "  perturb: {detour: {before_stop: 0}}", 6, "guide.perturb.detour.via is missing"},
      {6, "  perturb: {detour: {via: [1, 1], before_stop: 5}}", 6, "guide.perturb.detour.before_stop must be the index of a stop, 0..1 (got 5)"},
      {6, "  perturb: {wobble: 1}", 6, "unknown key \"guide.perturb.wobble\""},
      {19, "  size: [640, 480]\nonline: {edits: [{at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}, {at: 1, box: [0, 0, 1, 1]}]}", 20, "online.edits holds 33 boxes; at most 32 are taken"},
      {19, "  size: [0, 480]", 19, "render.size must be [WIDTH, HEIGHT]"},
      {19, "  size: [640, 480]\nonline: {mode: safe-path, edits: [{at: 3, box: [2, 2, 1, 1]}]}", 20,
       "online.edits[0].box must be [min_x, min_z, max_x, max_z] with min < max"},
      {0, "model: m.wrl\nguide: 3\n", 2, "guide must be a mapping"},
  };
  ASSERT_GE(cases.size(), 20u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.words);
    const std::string text = c.line == 0 ? c.with : replaceLine(kBase, c.line, c.with);
    const std::string path = write(text);
    Diagnostics diag;
    EXPECT_FALSE(readTourFile(path, diag));
    ASSERT_EQ(diag.errorCount(), 1);
    const Diagnostic& e = *diag.firstError();
    EXPECT_EQ(e.file, path);
    EXPECT_EQ(e.line, c.expect_line) << formatDiagnostic(e);
    EXPECT_NE(e.message.find(c.words), std::string::npos) << formatDiagnostic(e);
  }
}

TEST_F(TourFiles, CameraSmoothingIsOnByDefaultAndTakesOffOrItsLimits) {
  Diagnostics d0, d1, d2;
  const auto base = readTourFile(write(kBase), d0);
  ASSERT_TRUE(base);
  EXPECT_TRUE(base->camera.smoothing);
  const auto off = readTourFile(write(replaceLine(kBase, 14, "  fov: 60\n  smoothing: off")), d1);
  ASSERT_TRUE(off) << formatDiagnostic(*d1.firstError());
  EXPECT_FALSE(off->camera.smoothing);
  const auto limits =
      readTourFile(write(replaceLine(kBase, 14, "  fov: 60\n  smoothing: {max_accel: 2.5, max_jerk: 12, time_scale: 0.6}")), d2);
  ASSERT_TRUE(limits) << formatDiagnostic(*d2.firstError());
  EXPECT_TRUE(limits->camera.smoothing);
  EXPECT_EQ(limits->camera.smooth_max_accel_mps2, 2.5);
  EXPECT_EQ(limits->camera.smooth_max_jerk_mps3, 12);
  EXPECT_EQ(limits->camera.smooth_time_scale_s, 0.6);
  EXPECT_EQ(limits->camera.smoothing_line, 15);
}

TEST_F(TourFiles, UnicodeLabelsAreKept) {
  Diagnostics diag;
  const auto t = readTourFile(write(replaceLine(kBase, 9, "    - {position: [1, 2], dwell: 3, label: \"Presse – Halle 2 ✓ 工厂\"}")), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(t->guide.stops[0].label, "Presse – Halle 2 ✓ 工厂");
}

TEST_F(TourFiles, AHugeStartHeadingIsTakenAsTheAngleItIs) {
  Diagnostics diag;
  const auto t = readTourFile(write(replaceLine(kBase, 7, "  start: {position: [0, 0], heading: 1e12}")), diag);
  ASSERT_TRUE(t) << formatDiagnostic(*diag.firstError());
  EXPECT_LE(std::fabs(t->guide.start_heading_deg), 180.0);
  EXPECT_NEAR(t->guide.start_heading_deg, std::remainder(1e12, 360.0), 1e-9);
}

TEST_F(TourFiles, AFifoADeviceAndAHugeFileAreNamedForWhatTheyAre) {
  const std::string fifo = (dir_ / "pipe.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Diagnostics d1, d2, d3;
  EXPECT_FALSE(readTourFile(fifo, d1));  // returns at once: a FIFO is never opened
  ASSERT_EQ(d1.errorCount(), 1);
  EXPECT_NE(d1.firstError()->message.find("is a FIFO (named pipe), not a tour file"), std::string::npos)
      << formatDiagnostic(*d1.firstError());
  EXPECT_FALSE(readTourFile(write(replaceLine(kBase, 1, "model: /dev/zero")), d2));
  ASSERT_EQ(d2.errorCount(), 1);
  EXPECT_EQ(d2.firstError()->line, 1);
  EXPECT_NE(d2.firstError()->message.find("is a character device, not a model file"), std::string::npos)
      << formatDiagnostic(*d2.firstError());
  std::string big = kBase;
  big += "# " + std::string(5u << 20, 'x') + "\n";
  EXPECT_FALSE(readTourFile(write(big), d3));
  ASSERT_EQ(d3.errorCount(), 1);
  EXPECT_NE(d3.firstError()->message.find("a tour file is at most 4 MB"), std::string::npos);
}

TEST_F(TourFiles, DeepNestingIsRefusedAtItsLineNotCalledABadFile) {
  // 5,000 nested brackets or 3,000 nested mappings: yaml-cpp said "not valid YAML: bad file".
  const std::string base = kBase;
  const std::string flow = base + "extra: " + std::string(5000, '[') + std::string(5000, ']') + "\n";
  std::string mappings = base + "extra: ";
  for (int k = 0; k < 3000; ++k) mappings += "{a: ";
  mappings += "1" + std::string(3000, '}') + "\n";
  std::string block = base + "extra:\n";
  for (int k = 1; k <= 40; ++k) block += std::string(2 * k, ' ') + "k" + std::to_string(k) + ":\n";
  const int extra_line = 1 + static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  struct Case {
    std::string text;
    int line;
  } cases[] = {{flow, extra_line}, {mappings, extra_line}, {block, extra_line + 32}};
  for (const Case& c : cases) {
    Diagnostics d;
    EXPECT_FALSE(readTourFile(write(c.text), d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, c.line) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("the YAML nests more than 32 levels deep here"), std::string::npos)
        << formatDiagnostic(*d.firstError());
  }
  // Every tour of the repository nests far less, and the base tour reads as before.
  Diagnostics ok;
  EXPECT_TRUE(readTourFile(write(kBase), ok));
}

TEST_F(TourFiles, NestingBehindAnApostropheIsCountedAndTheParsersLimitIsNamedInWords) {
  // An apostrophe inside plain text (x'y) was taken for a quote by the nesting pre-check,
  // which then skipped the brackets after it: yaml-cpp said "not valid YAML: bad file".
  const std::string base = kBase;
  const int extra_line = 1 + static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  const std::string deep = std::string(600, '[') + std::string(600, ']');
  for (const std::string& plain : {std::string("x'y"), std::string("-'y"), std::string("x:'y")}) {
    Diagnostics d;
    EXPECT_FALSE(readTourFile(write(base + "extra: [" + plain + ", " + deep + "]\n"), d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, extra_line) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("the YAML nests more than 32 levels deep here"), std::string::npos)
        << formatDiagnostic(*d.firstError());
  }
  // A quoted scalar over two lines still hides brackets from the pre-check; the parser's
  // limit is then said in words, at its line, not as "bad file".
  Diagnostics d;
  EXPECT_FALSE(readTourFile(write(base + "extra: ['x\n  [' , " + deep + "]]\n"), d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->line, extra_line + 1) << formatDiagnostic(*d.firstError());
  EXPECT_NE(d.firstError()->message.find("the YAML nests too deep here for the parser"), std::string::npos)
      << formatDiagnostic(*d.firstError());
  EXPECT_EQ(d.firstError()->message.find("bad file"), std::string::npos) << formatDiagnostic(*d.firstError());
  // Quotes where a scalar begins still hide what they hold: brackets in a label are text.
  Diagnostics ok;
  EXPECT_TRUE(readTourFile(write(replaceLine(kBase, 9, "    - {position: [1, 2], dwell: 3, label: '" + std::string(40, '[') + "'}")),
                           ok))
      << formatDiagnostic(*ok.firstError());
}

TEST_F(TourFiles, ACommandsLineOverTheBoundIsRefusedAtItsLineEvenAComment) {
  // A `#` comment of 1.5 GB was read whole (2.1 GB) and skipped: exit 0. Every line is now
  // read with a bound (line_reader.h): 5,000 bytes are refused at their line.
  const std::string ok_row = "t,dl,dalpha\n0.5,0.1,0\n";
  const struct {
    std::string text;
    int line;
  } cases[] = {{ok_row + "# " + std::string(5000, 'x') + "\n1.0,0,0\n", 3},
               {ok_row + std::string(5000, ' ') + "\n", 3},
               {"#" + std::string(4096, 'y'), 1}};  // one past the bound, no line break
  for (const auto& c : cases) {
    const std::string p = (dir_ / "long.csv").string();
    std::ofstream(p, std::ios::binary) << c.text;
    Diagnostics d;
    EXPECT_FALSE(readCommandsFile(p, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, c.line) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("the line is longer than 4096 bytes"), std::string::npos)
        << formatDiagnostic(*d.firstError());
  }
  {  // strtod stopped at a NUL: "0.7,0,0\0junk" was taken as 0.7,0,0
    const std::string p = (dir_ / "nul.csv").string();
    std::ofstream(p, std::ios::binary) << ok_row << std::string("0.7,0,0\0junk\n", 13);
    Diagnostics d;
    EXPECT_FALSE(readCommandsFile(p, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, 3);
    EXPECT_NE(d.firstError()->message.find("holds a NUL byte"), std::string::npos) << formatDiagnostic(*d.firstError());
  }
  // At the bound (a comment of exactly 4,096 bytes, then a row) it reads.
  const std::string p = (dir_ / "at.csv").string();
  std::ofstream(p, std::ios::binary) << "#" + std::string(4095, 'y') + "\n1.5,0.2,-3\n";
  Diagnostics d;
  const auto rows = readCommandsFile(p, d);
  ASSERT_TRUE(rows) << formatDiagnostic(*d.firstError());
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].line, 2);
  EXPECT_DOUBLE_EQ((*rows)[0].dalpha_deg, -3);
}

TEST_F(TourFiles, ACommandsRowTakesAnOptionalHeightPushAndRefusesItsBadValuesAtTheirLine) {
  const std::string p = (dir_ / "dh.csv").string();
  {  // three columns (dh 0) and four mixed, under the four-column header
    std::ofstream(p) << "t,dl,dalpha,dh\n0.5,0.1,0\n1.0,0,-3,0.4\n1.5, 0 , 0 , -0.4 \n2.0,0,0,10\n";
    Diagnostics d;
    const auto rows = readCommandsFile(p, d);
    ASSERT_TRUE(rows) << formatDiagnostic(*d.firstError());
    ASSERT_EQ(rows->size(), 4u);
    EXPECT_EQ((*rows)[0].dh_m, 0);
    EXPECT_DOUBLE_EQ((*rows)[1].dh_m, 0.4);
    EXPECT_DOUBLE_EQ((*rows)[1].dalpha_deg, -3);
    EXPECT_DOUBLE_EQ((*rows)[2].dh_m, -0.4);
    EXPECT_DOUBLE_EQ((*rows)[3].dh_m, 10);  // the bound itself
    EXPECT_EQ((*rows)[2].line, 4);
  }
  const struct {
    std::string text;
    int line;
    std::string words;
  } cases[] = {{"t,dl,dalpha,dh\n0.5,0,0,0.4\n1,0,0,10.5\n", 3, "dh must be within -10 .. 10 m per step (got 10.5)"},
               {"1,0,0,0,0\n", 1, "more than 4 values; a row is t,dl,dalpha[,dh]"},
               {"1,0,0,nan\n", 1, "column 4 is not a finite number"},
               {"1,0,0,1e400\n", 1, "column 4 is not a finite number"},
               {"1,0,0,\n", 1, "column 4 is not a finite number"},
               {"1,0,0;0.4\n", 1, "expected 3 or 4 comma-separated values t,dl,dalpha[,dh]"},
               {"1,0\n", 1, "expected 3 or 4 comma-separated values"}};
  for (const auto& c : cases) {
    std::ofstream(p) << c.text;
    Diagnostics d;
    EXPECT_FALSE(readCommandsFile(p, d)) << c.text;
    ASSERT_EQ(d.errorCount(), 1) << c.text;
    EXPECT_EQ(d.firstError()->line, c.line) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*d.firstError());
  }
}

TEST_F(TourFiles, AnOnlineCommandsWindowTakesAHeightPushWithinItsBound) {
  const std::string with = replaceLine(kBase, 19, "  size: [640, 480]\nonline:\n  commands:\n    - {from: 1, to: 2, height: 0.4}");
  Diagnostics d;
  const auto t = readTourFile(write(with), d);
  ASSERT_TRUE(t) << formatDiagnostic(*d.firstError());
  ASSERT_EQ(t->online_commands.size(), 1u);
  EXPECT_DOUBLE_EQ(t->online_commands[0].dh_m, 0.4);
  EXPECT_EQ(t->online_commands[0].dl_m, 0);
  Diagnostics bad;
  EXPECT_FALSE(readTourFile(
      write(replaceLine(kBase, 19, "  size: [640, 480]\nonline:\n  commands:\n    - {from: 1, to: 2, height: -11}")), bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_EQ(bad.firstError()->line, 22);
  EXPECT_NE(bad.firstError()->message.find("height"), std::string::npos) << formatDiagnostic(*bad.firstError());
  EXPECT_NE(bad.firstError()->message.find("in -10 .. 10 m per step"), std::string::npos)
      << formatDiagnostic(*bad.firstError());
}

TEST_F(TourFiles, TheStopsAreCountedBeforeAnyIsRead) {
  // 100,000 stops in 0.9 MB by YAML aliases planned for 52 s: more than 1,000 are refused
  // at guide.stops' line before a stop is read.
  const auto withAliases = [](int aliases) {
    std::string many;
    for (int k = 0; k < aliases; ++k) many += std::string(k ? "\n" : "") + "    - *s";
    const std::string text = replaceLine(replaceLine(kBase, 9, "    - &s {position: [1, 2], dwell: 3, label: A}"), 11, "");
    return replaceLine(text, 10, many);
  };
  Diagnostics d;
  std::string text = withAliases(1000);
  EXPECT_FALSE(readTourFile(write(text), d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->line, 9) << formatDiagnostic(*d.firstError());  // the list begins on its first item
  EXPECT_NE(d.firstError()->message.find("guide.stops holds 1001 stops; a tour takes at most 1000"), std::string::npos)
      << formatDiagnostic(*d.firstError());
  // 1,000 stops read.
  Diagnostics ok;
  const auto t = readTourFile(write(withAliases(999)), ok);
  ASSERT_TRUE(t) << formatDiagnostic(*ok.firstError());
  EXPECT_EQ(t->guide.stops.size(), 1000u);
}

TEST_F(TourFiles, KeysThatAreNotWordsAreNamedNotCalledABadConversion) {
  // yaml-cpp's as<std::string> threw "bad conversion" for a key that is a list, a mapping
  // or empty; the user read "cannot read the tour: bad conversion".
  const struct {
    std::string line;
    const char* words;
  } cases[] = {{"[a, b]: 1", "a key at the top is a list; keys are plain words"},
               {"{a: 1}: 2", "a key at the top is a mapping"},
               {": 3", "a key at the top is empty"}};
  for (const auto& c : cases) {
    Diagnostics d;
    EXPECT_FALSE(readTourFile(write(std::string(kBase) + c.line + "\n"), d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, 20) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*d.firstError());
    EXPECT_EQ(d.firstError()->message.find("bad conversion"), std::string::npos) << formatDiagnostic(*d.firstError());
  }
  Diagnostics d;
  EXPECT_FALSE(readTourFile(write(replaceLine(kBase, 13, "  ? [min]\n  : 1")), d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_NE(d.firstError()->message.find("a key in camera is a list"), std::string::npos) << formatDiagnostic(*d.firstError());
}

TEST_F(TourFiles, MissingTourFileAndFolder) {
  Diagnostics d1, d2;
  EXPECT_FALSE(readTourFile((dir_ / "nope.yaml").string(), d1));
  EXPECT_NE(d1.firstError()->message.find("no such tour file"), std::string::npos);
  EXPECT_FALSE(readTourFile(dir_.string(), d2));
  EXPECT_EQ(d2.errorCount(), 1);
}

}  // namespace
}  // namespace tourgen
