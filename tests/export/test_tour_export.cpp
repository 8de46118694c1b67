// The tour as VRML97/X3D (issue 7): decimated keyframes within the stated bounds when the
// exported interpolators are evaluated (read back from the file text, VRML97 rules), no
// long-way-round orientation keys, tour.wrl that Coin reads without a warning, tour.x3d
// that is well-formed X3D with the same keyframes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <regex>
#include <sstream>

#include "test_paths.h"
#include "tourgen/export/tour_export.h"
#include "tourgen/scene/load.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// A camera circling a guide that walks a wavy line, looking at it (with pitch): 600 steps.
std::vector<TourPoseSample> wavyTour() {
  std::vector<TourPoseSample> out;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k;
    TourPoseSample s;
    s.t_s = t;
    s.guide = {0.8 * t, 0, -3 * std::sin(0.2 * t)};
    s.guide_yaw_rad = std::atan2(0.6 * std::cos(0.2 * t), 0.8) + (k > 300 ? 2 * M_PI : 0.0);  // a full turn of the number
    const double a = 0.15 * t;
    s.camera = {s.guide[0] - 3 * std::cos(a), 1.7, s.guide[2] + 3 * std::sin(a)};
    s.look = {s.guide[0], 1.3, s.guide[2]};
    out.push_back(s);
  }
  return out;
}

double angleDeg(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return Eigen::Quaterniond(a[0], a[1], a[2], a[3]).angularDistance(Eigen::Quaterniond(b[0], b[1], b[2], b[3])) * 180 / M_PI;
}

std::vector<double> numbers(const std::string& s) {
  std::vector<double> v;
  std::string t = s;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

/// Keyframes read back from an interpolator pair in tour.wrl: "DEF NAMEPath ... key [..]
/// keyValue [..]" and "DEF NAMETurn ...".
std::vector<Keyframe> readBack(const std::string& wrl, const std::string& name, double duration) {
  auto field = [&](const std::string& node, const std::string& f) {
    const std::regex re("DEF " + node + " \\w+ \\{ key \\[ ([^\\]]*) \\] keyValue \\[ ([^\\]]*) \\]");
    std::smatch m;
    EXPECT_TRUE(std::regex_search(wrl, m, re)) << node;
    return numbers(m[f == "key" ? 1 : 2].str());
  };
  const auto keys = field(name + "Path", "key"), pos = field(name + "Path", "value");
  const auto keys2 = field(name + "Turn", "key"), rot = field(name + "Turn", "value");
  EXPECT_EQ(keys, keys2);
  std::vector<Keyframe> out;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    Keyframe f;
    f.t_s = keys[k] * duration;
    f.position = {pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]};
    const Eigen::Quaterniond q(Eigen::AngleAxisd(rot[4 * k + 3], Eigen::Vector3d(rot[4 * k], rot[4 * k + 1], rot[4 * k + 2]).normalized()));
    f.q = {q.w(), q.x(), q.y(), q.z()};
    out.push_back(f);
  }
  return out;
}

class TourExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_export_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TourExportTest, InterpolatorsReadBackFromTheFileStayWithinTheStatedBoundsAtEveryStep) {
  const auto samples = wavyTour();
  const std::string model = test::sourcePath("tests/data/good/one_box.wrl");
  const TourExport e = makeTourExport(samples, {"a", "b"}, {10, 40}, 1.0, fs::relative(model, dir_).string(), "wavy");
  EXPECT_LT(e.camera.size(), samples.size() / 3) << "decimation keeps far fewer keys than steps";
  EXPECT_LT(e.guide.size(), samples.size() / 3);
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir_ / "tour.wrl").string(), why)) << why;
  std::ifstream in(dir_ / "tour.wrl");
  const std::string wrl((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(wrl.find("within 2 cm of the plan and their orientation within 0.50 deg"), std::string::npos);
  for (int who = 0; who < 2; ++who) {
    const std::vector<Keyframe> keys = readBack(wrl, who ? "Guide" : "Camera", e.duration_s);
    ASSERT_EQ(keys.size(), who ? e.guide.size() : e.camera.size());
    // Neighbouring orientation keys: far less than 180 deg apart.
    for (std::size_t k = 1; k < keys.size(); ++k) EXPECT_LT(angleDeg(keys[k - 1].q, keys[k].q), 90.0);
    double worst_m = 0, worst_deg = 0;
    for (const TourPoseSample& s : samples) {
      const Keyframe f = interpolateKeyframes(keys, s.t_s);
      const std::array<double, 3>& p = who ? s.guide : s.camera;
      const auto q = who ? yawRotation(s.guide_yaw_rad) : lookRotation(s.camera, s.look);
      worst_m = std::max(worst_m, std::hypot(f.position[0] - p[0], f.position[1] - p[1], f.position[2] - p[2]));
      worst_deg = std::max(worst_deg, angleDeg(f.q, q));
    }
    EXPECT_LE(worst_m, 0.02) << (who ? "guide" : "camera");
    EXPECT_LE(worst_deg, 0.5) << (who ? "guide" : "camera");
    std::printf("%s: %zu steps -> %zu keys, worst %.4f m, %.3f deg\n", who ? "guide" : "camera", samples.size(), keys.size(),
                worst_m, worst_deg);
  }
}

TEST_F(TourExportTest, ACameraThatChangesHeightKeepsItsHeightsWithinTheBoundsAtEveryStep) {
  // A guide walking straight at 1 m/s, the camera 3 m beside it at 1.7 m, rising to 3.3 m
  // over 4 s from t = 20 s (0.04 m a step), then staying: the keys carry the height.
  std::vector<TourPoseSample> samples;
  for (int k = 0; k < 400; ++k) {
    TourPoseSample s;
    s.t_s = 0.1 * k;
    s.guide = {s.t_s, 0, 0};
    const double h = 1.7 + 1.6 * std::clamp((s.t_s - 20) / 4, 0.0, 1.0);
    s.camera = {s.t_s, h, 3};
    s.look = {s.t_s, 1.3, 0};
    samples.push_back(s);
  }
  const TourExport e = makeTourExport(samples, {}, {}, 1.0, "m.wrl", "climb");
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir_ / "tour.wrl").string(), why)) << why;
  const std::vector<Keyframe> keys = readBack(test::slurp(dir_ / "tour.wrl"), "Camera", e.duration_s);
  int low = 0, high = 0;
  for (const Keyframe& k : keys) low += std::fabs(k.position[1] - 1.7) < 1e-4, high += std::fabs(k.position[1] - 3.3) < 1e-4;
  EXPECT_GT(low, 0);
  EXPECT_GT(high, 0);
  double worst_m = 0;
  for (const TourPoseSample& s : samples) {
    const Keyframe f = interpolateKeyframes(keys, s.t_s);
    worst_m = std::max(worst_m, std::hypot(f.position[0] - s.camera[0], f.position[1] - s.camera[1], f.position[2] - s.camera[2]));
  }
  EXPECT_LE(worst_m, e.tol.position_m) << "the position tolerance holds in 3D, height included";
}

TEST_F(TourExportTest, AKeyThatIsNotANumberIsAnInternalErrorAndNoFile) {
  auto samples = wavyTour();
  samples[17].camera[1] = std::nan("");  // a camera step without a height
  const TourExport e = makeTourExport(samples, {"a"}, {10}, 1.0, "m.wrl", "nan");
  const struct {
    const char* name;
    bool (*write)(const TourExport&, const std::string&, std::string&);
  } writers[] = {{"tour.wrl", writeTourVrml}, {"tour.x3d", writeTourX3d}, {"camera_keyframes.json", writeCameraKeyframesJson}};
  for (const auto& w : writers) {
    std::string why;
    EXPECT_FALSE(w.write(e, (dir_ / w.name).string(), why)) << w.name;
    EXPECT_EQ(why.rfind("internal error: the camera's key ", 0), 0u) << why;
    EXPECT_NE(why.find(" at t = 1.7 s is not a number"), std::string::npos) << why;
    EXPECT_FALSE(fs::exists(dir_ / w.name)) << w.name;
  }
}

TEST_F(TourExportTest, CoinReadsTourWrlWithoutAWarningAndX3dIsWellFormedWithTheSameKeys) {
  const auto samples = wavyTour();
  const std::string model = test::sourcePath("tests/data/good/one_box.wrl");
  const TourExport e = makeTourExport(samples, {"Entrance", "Press \"A\""}, {10, 40}, 0.9,
                                      fs::relative(model, dir_).string(), "wavy <tour>");
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir_ / "tour.wrl").string(), why)) << why;
  ASSERT_TRUE(writeTourX3d(e, (dir_ / "tour.x3d").string(), why)) << why;
  ASSERT_TRUE(writeCameraKeyframesJson(e, (dir_ / "camera_keyframes.json").string(), why)) << why;
  // Coin, through our loader (Inline resolved relative to tour.wrl; the model lies outside
  // tour.wrl's folder, so the asset root is the whole file system).
  LoadOptions anywhere;
  anywhere.asset_root = "/";
  Diagnostics diag;
  const auto scene = loadScene((dir_ / "tour.wrl").string(), anywhere, diag);
  ASSERT_TRUE(scene);
  EXPECT_EQ(diag.errorCount(), 0);
  EXPECT_TRUE(diag.warnings().empty()) << formatDiagnostic(diag.warnings().front());
  Diagnostics d2;
  const auto box = loadScene(model, {}, d2);
  EXPECT_GT(scene->triangleCount(), box->triangleCount()) << "the model is inlined, and the guide added";
  ASSERT_GE(scene->viewpoints.size(), 3u);  // the tour, two stops (then the model's own)
  EXPECT_EQ(scene->viewpoints[0].description, "Tour");
  EXPECT_EQ(scene->viewpoints[1].description, "Stop 1: Entrance");
  EXPECT_EQ(scene->viewpoints[2].description, "Stop 2: Press \"A\"");
  EXPECT_NEAR(scene->viewpoints[0].position.x, e.camera.front().position[0], 1e-4);
  EXPECT_NEAR(scene->viewpoints[0].field_of_view_rad, 0.9, 1e-6);
  // X3D: a real XML parser, the header, the same keyframes.
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_file((dir_ / "tour.x3d").c_str());
  ASSERT_TRUE(r) << r.description();
  const pugi::xml_node x3d = doc.child("X3D");
  ASSERT_TRUE(x3d);
  EXPECT_STREQ(x3d.attribute("profile").value(), "Immersive");
  EXPECT_STREQ(x3d.attribute("version").value(), "3.3");
  const pugi::xml_node sceneNode = x3d.child("Scene");
  ASSERT_TRUE(sceneNode);
  std::ifstream in(dir_ / "tour.wrl");
  const std::string wrl((std::istreambuf_iterator<char>(in)), {});
  for (const char* name : {"CameraPath", "CameraTurn", "GuidePath", "GuideTurn"}) {
    const pugi::xml_node n = sceneNode.find_child_by_attribute("DEF", name);
    ASSERT_TRUE(n) << name;
    const std::regex re(std::string("DEF ") + name + " \\w+ \\{ key \\[ ([^\\]]*) \\] keyValue \\[ ([^\\]]*) \\]");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(wrl, m, re)) << name;
    EXPECT_EQ(numbers(n.attribute("key").value()), numbers(m[1].str())) << name;
    EXPECT_EQ(numbers(n.attribute("keyValue").value()), numbers(m[2].str())) << name;
  }
  EXPECT_EQ(std::distance(sceneNode.children("ROUTE").begin(), sceneNode.children("ROUTE").end()), 8);
  EXPECT_STREQ(sceneNode.child("Viewpoint").attribute("description").value(), "Tour");
  // tour.x3d loads back through tourgen's X3D front end as tour.wrl does through Coin: the
  // model by its Inline, the guide's figure (at the tour's start), the same Viewpoints.
  Diagnostics d3;
  const auto x3d_back = loadScene((dir_ / "tour.x3d").string(), anywhere, d3);
  ASSERT_TRUE(x3d_back) << formatDiagnostic(*d3.firstError());
  EXPECT_TRUE(d3.warnings().empty()) << formatDiagnostic(d3.warnings().front());
  EXPECT_EQ(x3d_back->format, "X3D");
  EXPECT_EQ(x3d_back->triangleCount(), scene->triangleCount());
  EXPECT_EQ(x3d_back->positions, scene->positions);
  ASSERT_EQ(x3d_back->viewpoints.size(), scene->viewpoints.size());
  for (std::size_t i = 0; i < scene->viewpoints.size(); ++i)
    EXPECT_EQ(x3d_back->viewpoints[i].description, scene->viewpoints[i].description) << i;
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(TourExportEmbed, TheModelsTrianglesGoIntoBothFilesInsteadOfAnInline) {
  const fs::path dir = fs::temp_directory_path() / ("tourgen_embed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Diagnostics diag;
  const auto box = loadScene(test::sourcePath("tests/data/good/one_box.wrl"), {}, diag);
  ASSERT_TRUE(box);
  TourExport e = makeTourExport(wavyTour(), {"a"}, {3}, 1.0, "", "embedded");
  e.embed = &*box;
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir / "tour.wrl").string(), why)) << why;
  ASSERT_TRUE(writeTourX3d(e, (dir / "tour.x3d").string(), why)) << why;
  std::ifstream in(dir / "tour.wrl");
  const std::string wrl((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(wrl.find("Inline"), std::string::npos);
  Diagnostics d2;
  const auto back = loadScene((dir / "tour.wrl").string(), {}, d2);
  ASSERT_TRUE(back);
  EXPECT_TRUE(d2.warnings().empty());
  // The model's triangles, with the same bounds, plus the guide's shapes.
  EXPECT_GT(back->triangleCount(), box->triangleCount());
  const Bounds3f a = box->bounds(), b = back->bounds();
  EXPECT_LE(b.min.x, a.min.x + 1e-3);
  EXPECT_GE(b.max.y, a.max.y - 1e-3);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir / "tour.x3d").c_str()));
  const pugi::xml_node shape = doc.child("X3D").child("Scene").child("Shape");
  ASSERT_TRUE(shape);
  EXPECT_TRUE(shape.child("IndexedFaceSet").child("Coordinate"));
  fs::remove_all(dir);
}

TEST(TourExportEmbed, ATextureWithAnOddNameIsWrittenAsAnEscapedUrlThatLoadsBack) {
  // The embedded model's ImageTexture URLs were its file paths unescaped: a loader read
  // "a%20b.png" as "a b.png". Written as URLs, the odd name reads back as the same file.
  const test::ScratchDir scratch("embed_tex");
  const fs::path& dir = scratch.dir;
  fs::create_directories(dir / "odd dir");
  fs::copy_file(test::sourcePath("tests/data/good/checker.png"), dir / "odd dir" / "a%20b c#1.png");
  std::ofstream(dir / "odd dir" / "m.wrl")
      << "#VRML V2.0 utf8\nShape { appearance Appearance { texture ImageTexture { url \"a%2520b%20c%231.png\" } }"
         " geometry Box { } }\n";
  Diagnostics diag;
  const auto box = loadScene((dir / "odd dir" / "m.wrl").string(), {}, diag);
  ASSERT_TRUE(box) << formatDiagnostic(*diag.firstError());
  ASSERT_TRUE(diag.warnings().empty()) << formatDiagnostic(diag.warnings()[0]);
  ASSERT_EQ(box->materials.size(), 1u);
  ASSERT_EQ(fs::path(box->materials[0].texture_file).filename(), "a%20b c#1.png");
  TourExport e = makeTourExport(wavyTour(), {"a"}, {3}, 1.0, "", "embedded");
  e.embed = &*box;
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir / "tour.wrl").string(), why)) << why;
  std::ifstream in(dir / "tour.wrl");
  const std::string wrl((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(wrl.find("odd%20dir/a%2520b%20c%231.png\""), std::string::npos);
  Diagnostics d2;
  const auto back = loadScene((dir / "tour.wrl").string(), {}, d2);
  ASSERT_TRUE(back);
  EXPECT_TRUE(d2.warnings().empty()) << formatDiagnostic(d2.warnings()[0]);  // the texture was found
  bool textured = false;
  for (const Material& m : back->materials) textured |= m.texture_file == box->materials[0].texture_file;
  EXPECT_TRUE(textured);
}

}  // namespace
}  // namespace tourgen
