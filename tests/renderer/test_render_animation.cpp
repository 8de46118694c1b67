// The renderer draws the model's own animation at a world time: moving objects where their
// pose puts them (ID pass), static ones unchanged, routed colours, switches; and the same
// frame as view3dscene at the same time from the same viewpoint (the oracle).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/gl_test.h"
#include "test_paths.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

constexpr int kW = 320, kH = 240;

/// The camera of the test scene: on +Z looking down -Z (as a VRML Viewpoint with no
/// rotation), fieldOfView 0.7 rad (vertical: the frame is wider than tall).
RenderCamera testCamera() {
  RenderCamera c;
  c.eye[0] = 0, c.eye[1] = 1.2, c.eye[2] = 9;
  c.target[0] = 0, c.target[1] = 1.2, c.target[2] = 0;
  c.fov_y_rad = 0.7;
  return c;
}

/// Pixel coordinates (x right, y down from the top row's top edge) of a world point seen by
/// testCamera(): a pinhole written here for the axis-aligned camera, not the renderer's
/// matrices.
void project(const double p[3], double& px, double& py) {
  const RenderCamera c = testCamera();
  const double depth = c.eye[2] - p[2], focal = 1.0 / std::tan(c.fov_y_rad / 2);
  const double ndc_x = focal * kH / kW * (p[0] - c.eye[0]) / depth, ndc_y = focal * (p[1] - c.eye[1]) / depth;
  px = (ndc_x * 0.5 + 0.5) * kW, py = (0.5 - ndc_y * 0.5) * kH;
}

struct Mask {
  std::vector<uint8_t> on;
  int count = 0;
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;  // bounding box of the pixels [px edges]
};
template <typename Pred>
Mask maskOf(Pred in) {
  Mask m;
  m.on.assign(std::size_t(kW) * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (in(std::size_t(y) * kW + x)) {
        m.on[std::size_t(y) * kW + x] = 1, ++m.count;
        m.x0 = std::min<double>(m.x0, x), m.x1 = std::max<double>(m.x1, x + 1);
        m.y0 = std::min<double>(m.y0, y), m.y1 = std::max<double>(m.y1, y + 1);
      }
  return m;
}
double iou(const Mask& a, const Mask& b) {
  long both = 0, either = 0;
  for (std::size_t k = 0; k < a.on.size(); ++k) both += a.on[k] && b.on[k], either += a.on[k] || b.on[k];
  return either ? double(both) / either : 1.0;
}

uint32_t objectNamed(const Scene& s, const std::string& name) {
  for (uint32_t o = 0; o < s.objects.size(); ++o)
    if (s.objects[o].name == name) return o;
  ADD_FAILURE() << "no object " << name;
  return 0;
}

/// The pixel box of object o's rest-pose triangles moved by `d` (every vertex projected).
void projectedBox(const Scene& s, uint32_t o, const Mat4d& d, double& x0, double& x1, double& y0, double& y1) {
  x0 = y0 = 1e9, x1 = y1 = -1e9;
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    if (s.object_ids[t] != o) continue;
    for (int v = 0; v < 3; ++v) {
      const float* p = &s.positions[9 * t + 3 * v];
      double w[3], px, py;
      for (int r = 0; r < 3; ++r) w[r] = d.m[r] * p[0] + d.m[4 + r] * p[1] + d.m[8 + r] * p[2] + d.m[12 + r];
      project(w, px, py);
      x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
  }
}

class RenderAnimation : public test::GLTest {
 protected:
  void SetUp() override {
    test::GLTest::SetUp();
    Diagnostics diag;
    auto s = loadScene(test::sourcePath("tests/data/renderer/anim_flat.wrl"), {}, diag);
    ASSERT_TRUE(s) << (diag.firstError() ? diag.firstError()->message : "");
    scene_ = std::move(*s);
    ASSERT_FALSE(scene_.animation.empty());
    mover_ = objectNamed(scene_, "Mover"), turner_ = objectNamed(scene_, "Turner");
    still_ = objectNamed(scene_, "Still"), lamp_ = objectNamed(scene_, "Lamp");
  }
  /// The ID pass (and the colour frame) at world time t.
  void drawAt(SceneRenderer& r, double t, std::vector<uint16_t>& ids, std::vector<uint8_t>* rgb = nullptr) {
    std::vector<uint8_t> own;
    r.setWorldTime(t);
    r.draw(testCamera(), nullptr, rgb ? *rgb : own);
    ASSERT_TRUE(r.drawIds(testCamera(), nullptr, ids)) << r.error();
  }
  Scene scene_;
  uint32_t mover_ = 0, turner_ = 0, still_ = 0, lamp_ = 0;
};

TEST_F(RenderAnimation, MovingObjectsAreWhereThePoseSaysAndStaticOnesStay) {
  Diagnostics diag;
  SceneRenderer r(scene_, kW, kH, 4, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(diag.warningCount(), 0);
  const int node = scene_.animation.object_node.at(mover_);
  ASSERT_GE(node, 0);
  std::vector<Mask> mover, still;
  for (double t : {0.5, 1.5}) {
    std::vector<uint16_t> ids;
    drawAt(r, t, ids);
    AnimPose pose;
    evaluateAt(scene_.animation, t, pose);
    double x0, x1, y0, y1;
    projectedBox(scene_, mover_, pose.node_delta[node], x0, x1, y0, y1);
    const Mask m = maskOf([&](std::size_t k) { return ids[k] == objectIdValue(mover_); });
    ASSERT_GT(m.count, 500) << "t " << t;
    // The silhouette's box is the projected vertices' box, to a pixel.
    EXPECT_NEAR(m.x0, x0, 1.0) << "t " << t;
    EXPECT_NEAR(m.x1, x1, 1.0) << "t " << t;
    EXPECT_NEAR(m.y0, y0, 1.0) << "t " << t;
    EXPECT_NEAR(m.y1, y1, 1.0) << "t " << t;
    mover.push_back(m);
    still.push_back(maskOf([&](std::size_t k) { return ids[k] == objectIdValue(still_); }));
    // The bar's tip, turned with its node: the bar's there.
    const Mat4d& d = pose.node_delta[scene_.animation.object_node.at(turner_)];
    const double tip[3] = {2 + 0.7, 2.6, 0.15};  // at rest, near the +x end of its front face
    double w[3], px, py;
    for (int k = 0; k < 3; ++k) w[k] = d.m[k] * tip[0] + d.m[4 + k] * tip[1] + d.m[8 + k] * tip[2] + d.m[12 + k];
    project(w, px, py);
    EXPECT_EQ(ids[std::size_t(py) * kW + std::size_t(px)], objectIdValue(turner_)) << "t " << t;
  }
  EXPECT_LT(iou(mover[0], mover[1]), 0.1) << "the box travels";
  EXPECT_EQ(still[0].on, still[1].on) << "the floor does not move";
  EXPECT_GT(still[0].count, 2000);
}

TEST_F(RenderAnimation, AColourInterpolatorChangesThePixelsColour) {
  Diagnostics diag;
  SceneRenderer r(scene_, kW, kH, 4, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  const double centre[3] = {-2.5, 2.6, 0.3};  // the lamp's front face
  double px, py;
  project(centre, px, py);
  const std::size_t at = (std::size_t(py) * kW + std::size_t(px)) * 3;
  for (double t : {0.5, 1.5, 3.0}) {
    std::vector<uint16_t> ids;
    std::vector<uint8_t> rgb;
    drawAt(r, t, ids, &rgb);
    ASSERT_EQ(ids[at / 3], objectIdValue(lamp_));
    // Emissive only: the interpolated colour itself, (1 - t / 4, 1, 1).
    EXPECT_NEAR(rgb[at], 255 * (1 - t / 4), 2) << "t " << t;
    EXPECT_NEAR(rgb[at + 1], 255, 1) << "t " << t;
    EXPECT_NEAR(rgb[at + 2], 255, 1) << "t " << t;
  }
}

TEST_F(RenderAnimation, AFrameDependsOnItsTimeAloneNotOnTheTimesBefore) {
  Diagnostics diag;
  SceneRenderer a(scene_, kW, kH, 4, diag), b(scene_, kW, kH, 4, diag);
  std::vector<uint8_t> first, again, other;
  std::vector<uint16_t> ids_first, ids_again, ids;
  drawAt(a, 2.7, ids_first, &first);
  drawAt(b, 0.3, ids, &other);
  drawAt(b, 7.1, ids, &other);
  drawAt(b, 2.7, ids_again, &again);
  EXPECT_NE(first, other);
  EXPECT_EQ(first, again);
  EXPECT_EQ(ids_first, ids_again);
}

/// Two one-sided unit squares facing the camera, objects "left" (x -2..-1) and "right"
/// (x 1..2), in the plane z = 0.
Scene twoSquares() {
  Scene s;
  s.materials.resize(1);
  s.objects = {{"left"}, {"right"}};
  for (uint32_t o = 0; o < 2; ++o) {
    const float x0 = o == 0 ? -2.0f : 1.0f, x1 = x0 + 1;
    const float c[4][3] = {{x0, 0, 0}, {x1, 0, 0}, {x1, 1, 0}, {x0, 1, 0}};
    const int tris[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto& tri : tris) {
      for (int v = 0; v < 3; ++v) {
        s.positions.insert(s.positions.end(), {c[tri[v]][0], c[tri[v]][1], c[tri[v]][2]});
        s.normals.insert(s.normals.end(), {0, 0, 1});
      }
      s.object_ids.push_back(o), s.material_ids.push_back(0), s.one_sided.push_back(1);
    }
  }
  return s;
}

long idCount(const std::vector<uint16_t>& ids, uint32_t object) { return std::count(ids.begin(), ids.end(), objectIdValue(object)); }

TEST_F(RenderAnimation, AMirroringScaleDrawsTheFrontsItTurnsAway) {
  // The right square scaled by (-1, 1, 1) from t = 0: it lands on x -2..-1, where the left
  // one was (moved 50 m up, out of view), and its triangles wind the other way; one-sided,
  // they would be culled as backs.
  Scene s = twoSquares();
  AnimationSet& a = s.animation;
  a.clocks.push_back({1, 0, 0, true, true, "Clock"});
  a.keys = {0};
  a.values = {-1, 1, 1, 0, 50, 0};
  AnimCurve scale;
  scale.kind = CurveKind::Position, scale.clock = 0, scale.key_count = 1, scale.width = 3, scale.name = "Mirror";
  AnimCurve away = scale;
  away.value_first = 3, away.name = "Away";
  a.curves = {scale, away};
  a.nodes.resize(2);
  a.object_node = {1, 0};  // left moves with node 1 (up and away), right with node 0 (mirrored)
  a.routes = {{0, AnimField::Scale, 0}, {1, AnimField::Translation, 1}};
  ASSERT_TRUE(animationProblems(a, s.objects.size(), s.materials.size()).empty());
  Diagnostics diag;
  SceneRenderer r(s, kW, kH, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  std::vector<uint16_t> ids;
  drawAt(r, 0.5, ids);
  EXPECT_EQ(idCount(ids, 0), 0) << "the left square is out of view";
  EXPECT_GT(idCount(ids, 1), 500) << "the mirrored square is drawn";
  const double centre[3] = {-1.5, 0.5, 0};  // where the mirror puts it
  double px, py;
  project(centre, px, py);
  EXPECT_EQ(ids[std::size_t(py) * kW + std::size_t(px)], objectIdValue(1));
}

TEST_F(RenderAnimation, ASwitchHidesItsOtherChoicesAndTheIdPassFollows) {
  // Two squares, the two choices of a switch stepped by an integer sequencer: choice 0 for
  // the first half of each 2 s cycle, choice 1 for the second.
  Scene s = twoSquares();
  AnimationSet& a = s.animation;
  a.clocks.push_back({2, 0, 0, true, true, "Clock"});
  a.keys = {0, 0.5f};
  a.values = {0, 1};
  AnimCurve curve;
  curve.kind = CurveKind::Integer, curve.clock = 0, curve.key_count = 2, curve.name = "Seq";
  a.curves.push_back(curve);
  a.switches.push_back({0, {{0, 0u}, {1, 1u}}, "Choice"});
  a.routes.push_back({0, AnimField::WhichChoice, 0});
  ASSERT_TRUE(animationProblems(a, s.objects.size(), s.materials.size()).empty());
  Diagnostics diag;
  SceneRenderer r(s, kW, kH, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(diag.warningCount(), 0);
  for (double t : {0.25, 1.25, 2.25}) {
    std::vector<uint16_t> ids;
    std::vector<uint8_t> rgb;
    r.setWorldTime(t);
    r.draw(testCamera(), nullptr, rgb);
    ASSERT_TRUE(r.drawIds(testCamera(), nullptr, ids));
    const bool first_half = std::fmod(t, 2.0) < 1.0;
    EXPECT_EQ(idCount(ids, 0) > 100, first_half) << "t " << t;
    EXPECT_EQ(idCount(ids, 1) > 100, !first_half) << "t " << t;
  }
}

TEST_F(RenderAnimation, AnAnimationThatIsNotValidIsDrawnAtRestWithAWarning) {
  Scene s = scene_;
  s.animation.clocks.at(0).cycle_s = 0;  // animationProblems refuses it
  Diagnostics diag;
  SceneRenderer r(s, kW, kH, 1, diag), rest(scene_, kW, kH, 1, diag);
  ASSERT_EQ(diag.warningCount(), 1);
  EXPECT_NE(diag.items()[0].message.find("not drawn"), std::string::npos) << diag.items()[0].message;
  std::vector<uint16_t> ids;
  drawAt(r, 1.5, ids);
  // At rest the box is at x = -2 (its Transform's translation), not at t = 1.5's x = 1.
  const double centre[3] = {-2, 1, 0.5};
  double px, py;
  project(centre, px, py);
  EXPECT_EQ(ids[std::size_t(py) * kW + std::size_t(px)], objectIdValue(mover_));
}

TEST_F(RenderAnimation, TwoHundredMovingObjectsArePosedInUnderAMillisecond) {
  // 200 boxes, each its own Transform on one clock: the pose, materials and boxes per frame.
  const test::ScratchDir scratch("anim200");  // made here, removed with what is in it
  const fs::path& dir = scratch.dir;
  {
    std::ofstream f(dir / "many.wrl");
    f << "#VRML V2.0 utf8\nDEF Clock TimeSensor { cycleInterval 5 loop TRUE }\n"
         "DEF Move PositionInterpolator { key [0 0.5 1] keyValue [0 0 0, 1 0 2, 0 0 0] }\n"
         "DEF Spin OrientationInterpolator { key [0 0.5 1] keyValue [0 1 0 0, 0 1 0 3, 0 1 0 6] }\n"
         "ROUTE Clock.fraction_changed TO Move.set_fraction\nROUTE Clock.fraction_changed TO Spin.set_fraction\n";
    for (int k = 0; k < 200; ++k) {
      f << "Transform { translation " << (k % 20) * 2 << " 0 " << (k / 20) * 2 << " children DEF M" << k
        << " Transform { children Shape { geometry Box { } } } }\n";
      f << "ROUTE " << (k % 2 ? "Move.value_changed TO M" : "Spin.value_changed TO M") << k
        << (k % 2 ? ".set_translation\n" : ".set_rotation\n");
    }
  }
  Diagnostics diag;
  auto s = loadScene((dir / "many.wrl").string(), {}, diag);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->animation.nodes.size(), 200u);
  SceneRenderer r(*s, 64, 48, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  std::vector<double> us;
  for (int k = 0; k < 101; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    r.setWorldTime(0.05 * k);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(us.begin(), us.begin() + 50, us.end());
  RecordProperty("median_us", std::to_string(us[50]));
  std::printf("setWorldTime, 200 moving objects: median %.1f us\n", us[50]);
  EXPECT_LT(us[50], 1000.0);
}

// ---- The oracle: view3dscene at the same world time from the same viewpoint -------------

bool onPath(const char* exe) {
  const char* path = std::getenv("PATH");
  std::string all = path ? path : "/usr/bin:/bin";
  for (std::size_t b = 0; b <= all.size();) {
    const std::size_t e = std::min(all.find(':', b), all.size());
    if (e > b && ::access((all.substr(b, e - b) + "/" + exe).c_str(), X_OK) == 0) return true;
    b = e + 1;
  }
  return false;
}

TEST_F(RenderAnimation, MasksMatchView3dsceneAtTheSameWorldTime) {
  for (const char* exe : {"view3dscene", "xvfb-run", "xauth", "timeout"})
    if (!onPath(exe)) GTEST_SKIP() << exe << " is not installed (Debian: view3dscene, xvfb, xauth)";
  const test::ScratchDir scratch("v3d");  // made here, removed with what is in it
  const fs::path& dir = scratch.dir;
  {
    // The wrapper: testCamera() as a Viewpoint (no rotation: looking down -Z; fieldOfView
    // is the smaller angle, here the vertical one), no headlight, black sky: the emissive
    // colours as they are.
    std::ofstream f(dir / "wrap.wrl");
    f << "#VRML V2.0 utf8\nNavigationInfo { headlight FALSE type \"NONE\" }\nBackground { skyColor 0 0 0 }\n"
         "Viewpoint { position 0 1.2 9 orientation 0 0 1 0 fieldOfView 0.7 }\n"
         "Inline { url \"" << test::sourcePath("tests/data/renderer/anim_flat.wrl") << "\" }\n";
  }
  const double t0 = 0.5, dt = 1.0;
  const int shots = 3;
  const std::string cmd = "cd '" + dir.string() + "' && timeout 60 xvfb-run -a -s '-screen 0 1024x768x24' view3dscene wrap.wrl --geometry " +
                          std::to_string(kW) + "x" + std::to_string(kH) + " --screenshot-range " + std::to_string(t0) + " " +
                          std::to_string(dt) + " " + std::to_string(shots) + " 'shot@counter(1).png' > v3d.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << test::slurp(dir / "v3d.log");
  Diagnostics diag;
  SceneRenderer r(scene_, kW, kH, 4, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  for (int k = 0; k < shots; ++k) {
    const double t = t0 + k * dt;
    std::vector<uint8_t> shot;
    int w = 0, h = 0;
    std::string why;
    ASSERT_TRUE(readPng((dir / ("shot" + std::to_string(k + 1) + ".png")).string(), shot, w, h, why)) << why;
    ASSERT_EQ(w, kW);
    ASSERT_EQ(h, kH);
    std::vector<uint16_t> ids;
    drawAt(r, t, ids);
    // Each object by its flat colour there, by its ID value here.
    struct Which {
      uint32_t object;
      int channel;  // the one channel of its colour (red, green, blue)
      const char* name;
    };
    for (const Which& o : {Which{mover_, 0, "Mover"}, Which{turner_, 1, "Turner"}, Which{still_, 2, "Still"}}) {
      const Mask theirs = maskOf([&](std::size_t p) {
        for (int c = 0; c < 3; ++c)
          if ((c == o.channel) != (shot[3 * p + c] > 128)) return false;
        return true;
      });
      const Mask ours = maskOf([&](std::size_t p) { return ids[p] == objectIdValue(o.object); });
      ASSERT_GT(theirs.count, 200) << o.name << " at t " << t;
      EXPECT_GE(iou(ours, theirs), 0.9) << o.name << " at t " << t << ": " << ours.count << " vs " << theirs.count << " pixels";
    }
  }
}

}  // namespace
}  // namespace tourgen
