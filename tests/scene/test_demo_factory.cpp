// The demo factory (models/factory.wrl): a hall with the size and content of one, and its
// animation (the robots' arms swing inside their fences, the conveyors' parts travel on them).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <regex>
#include <set>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

TEST(DemoFactory, LoadsWithoutWarningsAndHasTheSizeAndContentOfAHall) {
  const std::string path = test::sourcePath("models/factory.wrl");
  Diagnostics diag;
  auto s = loadScene(path, {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  for (const Diagnostic& w : diag.warnings()) ADD_FAILURE() << formatDiagnostic(w);
  EXPECT_GE(s->triangleCount(), 20000u);
  EXPECT_LE(s->triangleCount(), 300000u);
  const Vec3f size = s->bounds().size();
  EXPECT_GE(size.x, 60.0f);
  EXPECT_GE(size.z, 40.0f);
  EXPECT_TRUE(s->has_background);
  EXPECT_GE(s->lights.size(), 2u);
  EXPECT_GE(s->viewpoints.size(), 2u);
  EXPECT_GE(s->objects.size(), 50u);
  EXPECT_GE(s->materials.size(), 8u);

  // At least four machine kinds as PROTOs, each instanced.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::set<std::string> protos;
  const std::regex proto_re("PROTO\\s+([A-Za-z_][A-Za-z0-9_]*)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), proto_re); it != std::sregex_iterator(); ++it)
    protos.insert((*it)[1]);
  EXPECT_GE(protos.size(), 4u);
  for (const std::string& p : protos) {
    const std::regex use_re("\\b" + p + "\\s*\\{");
    auto uses = std::distance(std::sregex_iterator(text.begin(), text.end(), use_re), std::sregex_iterator());
    EXPECT_GE(uses, 1) << "PROTO " << p << " is never instanced";
  }
}

const Scene& factory() {
  static const Scene scene = [] {
    Diagnostics diag;
    std::optional<Scene> s = loadScene(test::sourcePath("models/factory.wrl"), {}, diag);
    if (!s) ADD_FAILURE() << "models/factory.wrl did not load";
    return s ? std::move(*s) : Scene();
  }();
  return scene;
}

int objectNamed(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].name == name) return static_cast<int>(i);
  return -1;
}

const AnimClock* clockNamed(const AnimationSet& a, const std::string& name) {
  for (const AnimClock& c : a.clocks)
    if (c.name == name) return &c;
  return nullptr;
}

std::array<double, 3> apply(const Mat4d& m, const float* p) {
  std::array<double, 3> r{};
  for (int k = 0; k < 3; ++k) r[k] = m.m[k] * p[0] + m.m[4 + k] * p[1] + m.m[8 + k] * p[2] + m.m[12 + k];
  return r;
}

/// The 8 corners of the rest bounding box of object `o`'s triangles (24 floats).
std::array<float, 24> restCorners(const Scene& s, int o) {
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    if (static_cast<int>(s.object_ids[t]) != o) continue;
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], s.positions[9 * t + 3 * v + k]), hi[k] = std::max(hi[k], s.positions[9 * t + 3 * v + k]);
  }
  std::array<float, 24> c{};
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) c[static_cast<std::size_t>(3 * i + k)] = (i >> k) & 1 ? hi[k] : lo[k];
  return c;
}

/// Where a set of moving objects went over one cycle, sampled: the box of every triangle
/// vertex at every sample, and the largest move of any point between two consecutive
/// samples (the largest over the objects' rest boxes' corners, which bounds every point of
/// a rigid part).
struct Sweep {
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  double step_m = 0;
  int samples = 0;
};

Sweep sweepObjects(const Scene& s, const std::vector<int>& objects, double cycle_s, int samples) {
  const AnimationSet& a = s.animation;
  struct Part {
    std::size_t node;
    std::vector<float> points;  // its triangles' vertices at rest
    std::array<float, 24> corners;
  };
  std::vector<Part> parts;
  for (int o : objects) {
    Part p{static_cast<std::size_t>(a.object_node[static_cast<std::size_t>(o)]), {}, restCorners(s, o)};
    for (std::size_t t = 0; t < s.triangleCount(); ++t)
      if (static_cast<int>(s.object_ids[t]) == o) p.points.insert(p.points.end(), &s.positions[9 * t], &s.positions[9 * t] + 9);
    parts.push_back(std::move(p));
  }
  Sweep out;
  out.samples = samples;
  AnimPose pose;
  std::vector<std::array<double, 3>> prev(8 * parts.size()), cur(prev.size());
  for (int k = 0; k <= samples; ++k) {
    evaluateAt(a, cycle_s * k / samples, pose);
    for (std::size_t n = 0; n < parts.size(); ++n) {
      const Mat4d& d = pose.node_delta[parts[n].node];
      for (std::size_t v = 0; v < parts[n].points.size(); v += 3) {
        const auto p = apply(d, &parts[n].points[v]);
        for (int c = 0; c < 3; ++c) out.lo[c] = std::min(out.lo[c], p[c]), out.hi[c] = std::max(out.hi[c], p[c]);
      }
      for (std::size_t i = 0; i < 8; ++i) {
        cur[8 * n + i] = apply(d, &parts[n].corners[3 * i]);
        if (k == 0) continue;
        const auto& p = prev[8 * n + i];
        const auto& q = cur[8 * n + i];
        out.step_m = std::max(out.step_m, std::hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]));
      }
    }
    std::swap(prev, cur);
  }
  return out;
}

TEST(DemoFactory, ItsArmsSwingAndItsPartsTravelFromTheRestPose) {
  const Scene& s = factory();
  const AnimationSet& a = s.animation;
  ASSERT_TRUE(animationProblems(a, s.objects.size(), s.materials.size()).empty());
  EXPECT_EQ(s.triangleCount(), 123610u);  // the still model's (models/README.md)
  const std::pair<const char*, double> clocks[] = {{"clockRobotCell_A", 7},       {"clockRobotCell_B", 9},
                                                   {"clockRobotCell_C", 11},      {"clockConveyorLine_1", 29.6},
                                                   {"clockConveyorLine_2", 53.6}};
  ASSERT_EQ(a.clocks.size(), 5u);
  for (const auto& [name, cycle] : clocks) {
    const AnimClock* c = clockNamed(a, name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_NEAR(c->cycle_s, cycle, 1e-9) << name;
    EXPECT_TRUE(c->loop && c->enabled) << name;
    EXPECT_EQ(c->start_s, 0) << name;
  }
  std::vector<std::string> moving;
  for (const char* cell : {"RobotCell_A", "RobotCell_B", "RobotCell_C"})
    for (const char* joint : {"/baseRotation", "/shoulderRotation", "/elbowRotation"}) moving.push_back(std::string(cell) + joint);
  for (int k = 1; k <= 4; ++k) moving.push_back("ConveyorLine_1_Part_" + std::to_string(k));
  for (int k = 1; k <= 6; ++k) moving.push_back("ConveyorLine_2_Part_" + std::to_string(k));
  std::size_t moving_objects = 0;
  for (std::size_t o = 0; o < a.object_node.size(); ++o) moving_objects += a.object_node[o] >= 0;
  EXPECT_EQ(moving_objects, moving.size());
  for (const std::string& name : moving) {
    const int o = objectNamed(s, name);
    ASSERT_GE(o, 0) << name;
    EXPECT_GE(a.object_node[static_cast<std::size_t>(o)], 0) << name;
  }
  // Every curve starts at its target's rest value: at t = 0 nothing has moved.
  AnimPose pose;
  evaluateAt(a, 0, pose);
  const Mat4d identity;
  for (std::size_t n = 0; n < pose.node_delta.size(); ++n)
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(pose.node_delta[n].m[k], identity.m[k], 1e-6) << a.nodes[n].name;
  // ... and later they have: every node is somewhere else at some time of its cycle.
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    double moved = 0;
    for (double t = 0.5; t < 60; t += 0.5) {
      evaluateAt(a, t, pose);
      for (int k = 0; k < 16; ++k) moved = std::max(moved, std::abs(pose.node_delta[n].m[k] - identity.m[k]));
    }
    EXPECT_GT(moved, 0.05) << a.nodes[n].name;
  }
}

// Oracle-independent: the arms' triangles, moved by the loaded animation over a whole cycle,
// stay inside the fence (x in [c - 3, c + 3], z in [-18.75, -14.25]). Sampling bound: 2000
// samples a cycle; between two samples no point of an arm moves more than step_m (the
// largest move of its parts' rest-box corners), so each sampled vertex must lie step_m inside
// the fence for the path between samples to stay inside.
TEST(DemoFactory, EveryArmStaysInsideItsFenceAtEveryAngle) {
  const Scene& s = factory();
  for (const auto& [cell, x_c] : {std::pair<const char*, double>{"RobotCell_A", 8.5}, {"RobotCell_B", 17.0}, {"RobotCell_C", 25.5}}) {
    std::vector<int> arm;
    for (const char* joint : {"/baseRotation", "/shoulderRotation", "/elbowRotation"})
      arm.push_back(objectNamed(s, std::string(cell) + joint));
    ASSERT_TRUE(std::all_of(arm.begin(), arm.end(), [](int o) { return o >= 0; })) << cell;
    const AnimClock* c = clockNamed(s.animation, std::string("clock") + cell);
    ASSERT_NE(c, nullptr);
    const Sweep w = sweepObjects(s, arm, c->cycle_s, 2000);
    EXPECT_LT(w.step_m, 0.02) << cell;
    EXPECT_GE(w.lo[0] - w.step_m, x_c - 3) << cell;
    EXPECT_LE(w.hi[0] + w.step_m, x_c + 3) << cell;
    EXPECT_GE(w.lo[2] - w.step_m, -18.75) << cell;
    EXPECT_LE(w.hi[2] + w.step_m, -14.25) << cell;
    EXPECT_GE(w.lo[1], 0.0) << cell;  // above the floor
    // The swing is a real one: the arm's swept box is wider than the rest pose's.
    const Sweep rest = sweepObjects(s, arm, 0, 1);
    EXPECT_GT((w.hi[0] - w.lo[0]) * (w.hi[2] - w.lo[2]), 1.3 * (rest.hi[0] - rest.lo[0]) * (rest.hi[2] - rest.lo[2])) << cell;
    std::printf("%s: swept x [%.3f, %.3f] z [%.3f, %.3f] y [%.3f, %.3f], step %.4f m; margin to the fence %.3f m\n", cell,
                w.lo[0] - x_c, w.hi[0] - x_c, w.lo[2] + 16.5, w.hi[2] + 16.5, w.lo[1], w.hi[1], w.step_m,
                std::min({w.lo[0] - x_c + 3, x_c + 3 - w.hi[0], w.lo[2] + 18.75, -14.25 - w.hi[2]}));
  }
}

// The parts stay on top of their conveyor (inside its footprint x in [x0, x1],
// z in [-7.45, -6.55], resting on the rollers' top at 0.85 m) at every sample of a cycle;
// they move in straight lines between keys (a translation) and the footprint is a
// rectangle, so between two samples on one key interval they stay inside too. At the end
// of the line a part jumps back to its start (two equal keys): no path in between.
TEST(DemoFactory, EveryConveyorPartStaysOnItsConveyor) {
  const Scene& s = factory();
  struct Line {
    const char* name;
    int parts;
    double x0, x1;
  };
  for (const Line& l : {Line{"ConveyorLine_1", 4, 4.5, 12.5}, Line{"ConveyorLine_2", 6, 15.0, 29.0}}) {
    const AnimClock* c = clockNamed(s.animation, std::string("clock") + l.name);
    ASSERT_NE(c, nullptr);
    for (int k = 1; k <= l.parts; ++k) {
      const std::string name = std::string(l.name) + "_Part_" + std::to_string(k);
      const int o = objectNamed(s, name);
      ASSERT_GE(o, 0) << name;
      const Sweep w = sweepObjects(s, {o}, c->cycle_s, 4000);
      EXPECT_GE(w.lo[0], l.x0) << name;
      EXPECT_LE(w.hi[0], l.x1) << name;
      EXPECT_GE(w.lo[2], -7.45) << name;
      EXPECT_LE(w.hi[2], -6.55) << name;
      EXPECT_NEAR(w.lo[1], 0.85, 1e-4) << name;
      EXPECT_GT(w.hi[0] - w.lo[0], 0.8 * (l.x1 - l.x0)) << name;  // it travels the line's length
    }
  }
}

}  // namespace
}  // namespace tourgen
