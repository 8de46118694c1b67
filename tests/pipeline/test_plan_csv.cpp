// Plan CSVs read back (plan_csv.h: --guide, render --camera): every line read with a bound,
// every value in range, each refusal one error at its line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tourgen/pipeline/plan_csv.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

class PlanCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_plan_csv_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

const char* kGuideHeader = "t,x,y,z,heading\n";
const char* kCameraHeader = "t,x,y,z,look_x,look_y,look_z,l,alpha,beta\n";

TEST_F(PlanCsv, AGuideWalkReadsBack) {
  GuidePlan walk;
  Diagnostics d;
  ASSERT_TRUE(readGuideCsv(write("g.csv", std::string(kGuideHeader) + "0.000,1,0,2,90\n0.100,1.1,0,2,90\n"), 0.1, walk, d));
  ASSERT_EQ(walk.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(walk.samples[1].u_m, 1.1);
  EXPECT_DOUBLE_EQ(walk.samples[1].v_m, -2);
}

TEST_F(PlanCsv, AWriteThatFailsSaysItsOwnReasonNotAnEarlierErrno) {
  // The pipeline took the reason from errno after a chain of writers: an errno left by an
  // earlier call could name an unrelated reason. The writers now give their own.
  GuidePlan walk;
  walk.samples.push_back({0, 1, 2, 0, 0});
  CameraPlan cam;
  cam.steps.resize(1);
  cam.steps[0].h_m = 1.7;
  const std::string missing = (dir_ / "no-such-folder" / "guide.csv").string();
  for (int which = 0; which < 2; ++which) {
    errno = ENOSPC;  // stale: nothing below runs out of space
    std::string why;
    const bool ok = which == 0 ? writeGuideCsv(walk, 0, missing, why) : writeCameraCsv(cam, walk, 0, 1.3, missing, why);
    EXPECT_FALSE(ok);
    EXPECT_NE(why.find("no-such-folder"), std::string::npos) << why;
    EXPECT_EQ(why.find("No space left"), std::string::npos) << why;
  }
  std::string why;
  EXPECT_TRUE(writeGuideCsv(walk, 0, (dir_ / "guide.csv").string(), why)) << why;
}

TEST_F(PlanCsv, ALineOverTheBoundIsRefusedAtItsLine) {
  // Lines were read whole (std::getline): one of 1.5 GB took 1.5 GB and more. Now at most
  // 4,096 bytes of it, then one error at its line.
  const std::string row = "0.000,1,0,2,90\n";
  const struct {
    std::string text;
    int line;
  } cases[] = {{std::string(kGuideHeader) + row + std::string(5000, '1') + "\n", 3},
               {std::string(kGuideHeader) + row + "0.1" + std::string(5000, ' ') + ",1,0,2,90\n", 3},
               {std::string(5000, 't') + "\n" + row, 1}};
  for (const auto& c : cases) {
    GuidePlan walk;
    Diagnostics d;
    EXPECT_FALSE(readGuideCsv(write("long.csv", c.text), 0.1, walk, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, c.line) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("the line is longer than 4096 bytes"), std::string::npos)
        << formatDiagnostic(*d.firstError());
  }
}

TEST_F(PlanCsv, ANulByteIsRefusedNotCutAt) {
  // strtod stopped at the NUL: "0.100,1,0,2,90\0,7" read as a row of five.
  GuidePlan walk;
  Diagnostics d;
  EXPECT_FALSE(readGuideCsv(write("nul.csv", std::string(kGuideHeader) + "0.000,1,0,2,90\n" + std::string("0.100,1,0,2,9\0000,7\n", 18)),
                            0.1, walk, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->line, 3);
  EXPECT_NE(d.firstError()->message.find("holds a NUL byte"), std::string::npos) << formatDiagnostic(*d.firstError());
}

TEST_F(PlanCsv, ValuesOutOfRangeAreRefusedAtTheirLineAndColumn) {
  // A heading of 1e308 was taken (and later blamed on the tour's time_step); a coordinate
  // of 1e308 printed with 309 digits in the guide's "outside the model" message.
  const struct {
    std::string row;
    const char* words;
  } cases[] = {{"0.100,1,0,2,1e308\n", "heading = 1e+308 is out of range; heading is in degrees"},
               {"0.100,1e308,0,2,90\n", "x = 1e+308 is out of range; x is in metres"},
               {"0.100,1,0,-2e6,90\n", "z = -2e+06 is out of range"},
               {"0.100,1,1e7,2,90\n", "y = 1e+07 is out of range"}};
  for (const auto& c : cases) {
    GuidePlan walk;
    Diagnostics d;
    EXPECT_FALSE(readGuideCsv(write("far.csv", std::string(kGuideHeader) + "0.000,1,0,2,90\n" + c.row), 0.1, walk, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, 3) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find(c.words), std::string::npos) << formatDiagnostic(*d.firstError());
    EXPECT_LT(d.firstError()->message.size(), 200u) << formatDiagnostic(*d.firstError());
  }
  // At the limits they read: 10^6 m and 10^6 degrees.
  GuidePlan walk;
  Diagnostics d;
  EXPECT_TRUE(readGuideCsv(write("edge.csv", std::string(kGuideHeader) + "0.000,1e6,0,-1e6,-1e6\n0.100,1,0,2,1e6\n"), 0.1,
                           walk, d));
}

TEST_F(PlanCsv, AnEarlierPlansCameraIsCheckedLikeItsGuide) {
  const fs::path plan = dir_ / "plan";
  fs::create_directories(plan);
  std::ofstream(plan / "guide.csv") << kGuideHeader << "0.000,1,0,2,90\n0.100,1.1,0,2,90\n";
  std::ofstream(plan / "camera.csv") << kCameraHeader << "0.000,0,1.7,2,1,1.3,2,1,0,0\n"
                                     << "0.100,0,1.7,2,1.1,1.3,2,1e300,0,0\n";
  GuidePlan walk;
  CameraPlan cam;
  Diagnostics d;
  EXPECT_FALSE(readPlanCsv(plan.string(), 0.1, walk, cam, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->line, 3);
  EXPECT_NE(d.firstError()->message.find("l = 1e+300 is out of range"), std::string::npos) << formatDiagnostic(*d.firstError());
  std::ofstream(plan / "camera.csv") << kCameraHeader << "0.000,0,1.7,2,1,1.3,2,1,0,0\n"
                                     << "0.100,0,1.7,2,1.1,1.3,2,1.1,0,0\n";
  Diagnostics ok;
  EXPECT_TRUE(readPlanCsv(plan.string(), 0.1, walk, cam, ok)) << formatDiagnostic(*ok.firstError());
}

/// camera.csv's column `col` (0-based) of every row.
std::vector<double> column(const fs::path& file, int col) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // the header
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (int c = 0; c <= col; ++c) std::getline(ss, cell, ',');
    out.push_back(std::stod(cell));
  }
  return out;
}

/// Three guide samples along +u and a camera 2 m behind at the heights `h`.
void threeSteps(GuidePlan& walk, CameraPlan& cam, const std::vector<double>& h) {
  for (int k = 0; k < 3; ++k) {
    walk.samples.push_back({0.1 * k, 0.1 * k, 2, 0, 1});
    CameraStep s;
    s.u_m = 0.1 * k - 2, s.v_m = 2, s.l_m = 2, s.h_m = h[k];
    cam.steps.push_back(s);
  }
}

TEST_F(PlanCsv, CamerasYIsEachStepsPlannedHeightAndReadsBackAsIt) {
  GuidePlan walk;
  CameraPlan cam;
  threeSteps(walk, cam, {1.7, 2.5, 3.3});
  const fs::path plan = dir_ / "heights";
  fs::create_directories(plan);
  std::string why;
  ASSERT_TRUE(writeGuideCsv(walk, 0.5, (plan / "guide.csv").string(), why)) << why;
  ASSERT_TRUE(writeCameraCsv(cam, walk, 0.5, 1.3, (plan / "camera.csv").string(), why)) << why;
  EXPECT_EQ(column(plan / "camera.csv", 2), (std::vector<double>{2.2, 3.0, 3.8})) << "y = floor + h_m";
  EXPECT_EQ(column(plan / "camera.csv", 5), (std::vector<double>{1.8, 1.8, 1.8})) << "look_y: the look-at height";
  GuidePlan walk2;
  CameraPlan cam2;
  Diagnostics d;
  ASSERT_TRUE(readPlanCsv(plan.string(), 0.1, walk2, cam2, d)) << formatDiagnostic(*d.firstError());
  ASSERT_EQ(cam2.steps.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(cam2.steps[k].h_m, cam.steps[k].h_m, 1e-9) << "above guide.csv's floor (0.5 m)";
    EXPECT_EQ(cam2.steps[k].h, 0);
  }
}

TEST_F(PlanCsv, AStepWithoutAHeightIsAnInternalErrorAndNoFile) {
  GuidePlan walk;
  CameraPlan cam;
  threeSteps(walk, cam, {1.7, std::nan(""), 1.7});
  const fs::path file = dir_ / "camera.csv";
  std::string why;
  EXPECT_FALSE(writeCameraCsv(cam, walk, 0, 1.3, file.string(), why));
  EXPECT_EQ(why.rfind("internal error: camera step 1 of 3 has no planned height", 0), 0u) << why;
  EXPECT_FALSE(fs::exists(file)) << "never a row of \"nan\"";
}

TEST_F(PlanCsv, ACameraAtOrBelowTheFloorIsRefusedAtItsLine) {
  const fs::path plan = dir_ / "plan";
  fs::create_directories(plan);
  std::ofstream(plan / "guide.csv") << kGuideHeader << "0.000,1,0.5,2,90\n0.100,1.1,0.5,2,90\n";
  std::ofstream(plan / "camera.csv") << kCameraHeader << "0.000,0,2.2,2,1,1.8,2,1,0,0\n"
                                     << "0.100,0,0.5,2,1.1,1.8,2,1.1,0,0\n";
  GuidePlan walk;
  CameraPlan cam;
  Diagnostics d;
  EXPECT_FALSE(readPlanCsv(plan.string(), 0.1, walk, cam, d));
  ASSERT_EQ(d.errorCount(), 1);
  EXPECT_EQ(d.firstError()->line, 3);
  EXPECT_NE(d.firstError()->message.find("y = 0.5 puts the camera 0 m above the floor"), std::string::npos)
      << formatDiagnostic(*d.firstError());
}

}  // namespace
}  // namespace tourgen
