// tourgen slice: the files it writes, and its bad-option and bad-model behaviour.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;
using test::sourcePath;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("tourgen_slice_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(CliSlice, WritesTheGridsTheirYamlLayoutJsonAndTheMap) {
  const fs::path out = scratch("ok");
  const auto r = runTourgen({"slice", sourcePath("tests/data/good/use_instances.wrl"), "--floor", "-1", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"walk.pgm", "walk.yaml", "sight.pgm", "sight.yaml", "layout.json", "obstacles.json", "map.svg",
                        "map.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  // PGM: P5, width height, 255, then rows top (largest v) first; 0 blocked, 254 free.
  const std::string pgm = slurp(out / "walk.pgm");
  ASSERT_EQ(pgm.rfind("P5\n", 0), 0u);
  const auto layout = nlohmann::json::parse(slurp(out / "layout.json"));
  const int w = layout["width"], h = layout["height"];
  const std::string size_line = "\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  const std::size_t at = pgm.find(size_line);
  ASSERT_NE(at, std::string::npos);
  const std::string pixels = pgm.substr(at + size_line.size());
  ASSERT_EQ(pixels.size(), static_cast<std::size_t>(w) * h);
  std::size_t blocked = 0;
  for (unsigned char p : pixels) {
    EXPECT_TRUE(p == 0 || p == 254);
    blocked += p == 0;
  }
  EXPECT_EQ(blocked, layout["walk_blocked_cells"].get<std::size_t>());
  EXPECT_GT(blocked, 0u);
  // The three racks (boxes 1 x 2 x 3 m at x = 0, 3, 6) sit on the given floor at -1 m.
  EXPECT_DOUBLE_EQ(layout["floor_y_m"].get<double>(), -1.0);
  EXPECT_EQ(layout["floor"], "given");
  const std::string yaml = slurp(out / "walk.yaml");
  EXPECT_NE(yaml.find("image: walk.pgm"), std::string::npos);
  EXPECT_NE(yaml.find("resolution: 0.100000"), std::string::npos);
  const double u0 = layout["origin_m"][0], v0 = layout["origin_m"][1];
  char origin[96];
  std::snprintf(origin, sizeof origin, "origin: [%.6f, %.6f, 0.0]", u0, v0);
  EXPECT_NE(yaml.find(origin), std::string::npos) << yaml;
  EXPECT_NE(slurp(out / "map.svg").find("<svg"), std::string::npos);
  EXPECT_NE(r.out.find("walkable component"), std::string::npos) << r.out;
  // No staging folder is left beside the result.
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("." + out.filename().string() + ".partial"), std::string::npos);
  fs::remove_all(out);
}

TEST(CliSlice, BadOptionsAndModelsExitTwoWithOneMessage) {
  const std::string model = sourcePath("tests/data/good/one_box.wrl");
  const std::string walls = sourcePath("tests/data/good/no_floor_sheet.wrl");
  struct Case {
    std::vector<std::string> args;
    const char* words;
  } cases[] = {
      {{"slice", model, "--walk-band", "2:0.1"}, "walk band must have LO < HI"},
      {{"slice", model, "--walk-band", "low:high"}, "--walk-band must be LO:HI"},
      {{"slice", model, "--sight-band", "1.5"}, "--sight-band must be LO:HI"},
      {{"slice", model, "--cell", "0"}, "cell size must be > 0"},
      {{"slice", model, "--cell", "0.0001"}, "over the limit of 16384"},
      {{"slice", model, "--floor", "ground"}, "--floor must be a height"},
      {{"slice", model, "--floor", "30"}, "nothing of the model lies in the walk band"},
      {{"slice", walls, "--floor", "auto"}, "no floor found"},
      {{"slice", sourcePath("tests/data/bad/truncated.wrl")}, "truncated.wrl:"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.words);
    const fs::path out = scratch("bad");
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--out", out.string()});
    const auto r = runTourgen(args);
    ASSERT_TRUE(r.exited);
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "a failed slice must not leave an output folder";
  }
}

TEST(CliSlice, AFailedRunKeepsThePreviousResult) {
  const fs::path out = scratch("keep");
  ASSERT_EQ(runTourgen({"slice", sourcePath("tests/data/good/one_box.wrl"), "--floor", "0", "--out", out.string()}).status, 0);
  const std::string before = slurp(out / "layout.json");
  EXPECT_EQ(runTourgen({"slice", sourcePath("tests/data/good/one_box.wrl"), "--cell", "-1", "--out", out.string()}).status, 2);
  EXPECT_EQ(slurp(out / "layout.json"), before);
  fs::remove_all(out);
}

}  // namespace
}  // namespace tourgen
