// The plan's files with a camera that changes height (pipeline.h writePlanFiles): camera.csv's
// y, the keys of tour.wrl, tour.x3d and camera_keyframes.json, and the map's height ramp
// all come from each step's planned height (CameraStep::h_m); a plan at one height draws
// today's map; a step without a height writes nothing and says so as an internal error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_paths.h"
#include "tourgen/pipeline/pipeline.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

std::string firstError(const Diagnostics& d) {
  const Diagnostic* e = d.firstError();
  return e ? formatDiagnostic(*e) : "";
}

/// The short serve tour, planned (one height: every step at camera.height).
void planShortTour(PlannedTour& t) {
  ASSERT_EQ(readTour(test::sourcePath("tests/data/serve/short.yaml"), t), PipelineStatus::Ok) << firstError(t.diag);
  ASSERT_EQ(planTour(PipelineOptions{}, t), PipelineStatus::Ok) << firstError(t.diag);
  ASSERT_GT(t.camera_as_executed.steps.size(), 10u);
}

/// The y of every position of a VRML/X3D PositionInterpolator DEF'd `name` in `text`.
std::vector<double> interpolatorYs(const std::string& text, const std::string& name, bool x3d) {
  const std::regex re(x3d ? "DEF=\"" + name + "\" key=\"[^\"]*\" keyValue=\"([^\"]*)\""
                          : "DEF " + name + " PositionInterpolator \\{ key \\[[^\\]]*\\] keyValue \\[([^\\]]*)\\]");
  std::smatch m;
  if (!std::regex_search(text, m, re)) return {};
  std::string values = m[1];
  for (char& c : values) c = c == ',' ? ' ' : c;
  std::istringstream in(values);
  std::vector<double> ys;
  for (double x, y, z; in >> x >> y >> z;) ys.push_back(y);
  return ys;
}

/// camera.csv's y column.
std::vector<double> csvYs(const fs::path& file) {
  std::istringstream in(test::slurp(file));
  std::string line;
  std::getline(in, line);
  std::vector<double> ys;
  while (std::getline(in, line)) ys.push_back(std::stod(line.substr(line.find(',', line.find(',') + 1) + 1)));
  return ys;
}

TEST(PlanHeights, EveryFileOfThePlanShowsEachStepsHeight) {
  PlannedTour t;
  planShortTour(t);
  std::vector<CameraStep>& steps = t.camera_as_executed.steps;
  const std::size_t n = steps.size();
  // The camera climbs from 1.7 m to 3.3 m at the middle of the tour.
  for (std::size_t k = 0; k < n; ++k) steps[k].h_m = k < n / 2 ? 1.7 : 3.3;
  test::ScratchDir dir("plan_heights");
  ASSERT_TRUE(writePlanFiles(t, dir.dir.string())) << firstError(t.diag);
  const double floor = t.layout->floor_y_m;

  const std::vector<double> ys = csvYs(dir.dir / "camera.csv");
  ASSERT_EQ(ys.size(), n);
  for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(ys[k], floor + steps[k].h_m, 1e-4) << "camera.csv row " << k;

  // The keyframes: at every step the keys' linear interpolation is within the tolerance
  // of the step's position, its height included (a 3D tolerance).
  const nlohmann::json j = nlohmann::json::parse(test::slurp(dir.dir / "camera_keyframes.json"));
  const nlohmann::json& keys = j["keyframes"];
  ASSERT_GE(keys.size(), 2u);
  const double tol = j["tolerance"]["position_m"].get<double>();
  std::vector<double> key_ys;
  int low = 0, high = 0;
  for (const auto& key : keys) {
    key_ys.push_back(key["position"][1].get<double>());
    low += std::fabs(key_ys.back() - floor - 1.7) < 1e-9, high += std::fabs(key_ys.back() - floor - 3.3) < 1e-9;
  }
  EXPECT_TRUE(low > 0 && high > 0) << "keys at both heights";
  std::size_t q = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double ts = t.walk.samples[k].t_s;
    while (q + 2 < keys.size() && keys[q + 1]["t_s"].get<double>() < ts) ++q;
    const double t0 = keys[q]["t_s"], t1 = keys[q + 1]["t_s"];
    const double f = std::clamp((ts - t0) / (t1 - t0), 0.0, 1.0);
    const double y = key_ys[q] + f * (key_ys[q + 1] - key_ys[q]);
    EXPECT_LE(std::fabs(y - (floor + steps[k].h_m)), tol + 1e-9) << "step " << k << " at t = " << ts;
  }
  // tour.wrl and tour.x3d hold the same keys (to their 0.1 mm).
  for (const bool x3d : {false, true}) {
    const std::vector<double> file_ys = interpolatorYs(test::slurp(dir.dir / (x3d ? "tour.x3d" : "tour.wrl")), "CameraPath", x3d);
    ASSERT_EQ(file_ys.size(), key_ys.size()) << (x3d ? "tour.x3d" : "tour.wrl");
    for (std::size_t k = 0; k < key_ys.size(); ++k) EXPECT_NEAR(file_ys[k], key_ys[k], 1e-4) << "key " << k;
  }

  // The map: the path by height (a gradient in the legend), not today's green line.
  const std::string svg = test::slurp(dir.dir / "map.svg");
  EXPECT_NE(svg.find("linearGradient"), std::string::npos) << "the height legend's ramp";
  PlannedTour flat;
  planShortTour(flat);
  test::ScratchDir flat_dir("plan_flat");
  ASSERT_TRUE(writePlanFiles(flat, flat_dir.dir.string())) << firstError(flat.diag);
  const std::string flat_svg = test::slurp(flat_dir.dir / "map.svg");
  EXPECT_EQ(flat_svg.find("linearGradient"), std::string::npos) << "one height: no legend";
  EXPECT_NE(flat_svg, svg);
  for (const double y : csvYs(flat_dir.dir / "camera.csv")) EXPECT_NEAR(y, floor + flat.tour->camera.height_m, 1e-4);
}

TEST(PlanHeights, AStepWithoutAHeightWritesNoFileAndIsAnInternalError) {
  PlannedTour t;
  planShortTour(t);
  EXPECT_EQ(planHeightsError(t), "");
  t.camera_as_executed.steps[3].h_m = std::nan("");
  EXPECT_NE(planHeightsError(t).find("camera step 3 of"), std::string::npos) << "what the CLI exits 1 on";
  test::ScratchDir dir("plan_no_height");
  EXPECT_FALSE(writePlanFiles(t, dir.dir.string()));
  ASSERT_NE(t.diag.firstError(), nullptr);
  const std::string e = t.diag.firstError()->message;
  EXPECT_NE(e.find("internal error: camera step 3 of"), std::string::npos) << e;
  EXPECT_EQ(e.find("nan"), std::string::npos) << e;
  EXPECT_TRUE(fs::is_empty(dir.dir)) << "nothing written";
}

}  // namespace
}  // namespace tourgen
