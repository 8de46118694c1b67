// A glTF file's node animation read through assimp into Scene::animation
// (assimp_animation.h): one looped clock per animation, a curve per channel (STEP as a jump
// at each key), an AnimNode per animated node with the static matrices above it, objects
// attached to the nearest animated node. tests/data/scene/anim/arm.gltf is written by
// make_arm_gltf.py next to it; the expected values are worked out by hand from it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

int objectNamed(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].name == name) return static_cast<int>(i);
  return -1;
}

/// The point p moved by m.
std::vector<double> apply(const Mat4d& m, double x, double y, double z) {
  std::vector<double> o(3);
  for (int r = 0; r < 3; ++r) o[static_cast<std::size_t>(r)] = m.m[r] * x + m.m[4 + r] * y + m.m[8 + r] * z + m.m[12 + r];
  return o;
}

void expectPoint(const std::vector<double>& got, double x, double y, double z, const std::string& what) {
  EXPECT_NEAR(got[0], x, 1e-5) << what;
  EXPECT_NEAR(got[1], y, 1e-5) << what;
  EXPECT_NEAR(got[2], z, 1e-5) << what;
}

TEST(GltfAnimation, NodeChannelsBecomeAClockCurvesAndAMovingNode) {
  Diagnostics d;
  const auto s = loadScene(test::sourcePath("tests/data/scene/anim/arm.gltf"), {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(d.warningCount(), 0) << (d.warnings().empty() ? "" : formatDiagnostic(d.warnings().front()));
  const AnimationSet& a = s->animation;
  EXPECT_TRUE(animationProblems(a, s->objects.size(), s->materials.size()).empty());
  ASSERT_EQ(a.clocks.size(), 1u);
  EXPECT_EQ(a.clocks[0].name, "Wave");
  EXPECT_DOUBLE_EQ(a.clocks[0].cycle_s, 2);
  EXPECT_TRUE(a.clocks[0].loop);
  EXPECT_DOUBLE_EQ(a.clocks[0].start_s, 0);
  // Only the channels the file has (assimp adds a scale key of the rest value: not a curve).
  ASSERT_EQ(a.curves.size(), 2u);
  const AnimCurve& move = a.curves[0];
  EXPECT_EQ(move.kind, CurveKind::Position);
  EXPECT_EQ(std::vector<float>(a.keys.begin() + move.key_first, a.keys.begin() + move.key_first + move.key_count),
            (std::vector<float>{0, 0.5f, 1}));
  EXPECT_EQ(std::vector<float>(a.values.begin() + move.value_first, a.values.begin() + move.value_first + 9),
            (std::vector<float>{0, 1, 0, 1, 1, 0, 0, 1, 0}));
  const AnimCurve& turn = a.curves[1];
  EXPECT_EQ(turn.kind, CurveKind::Orientation);
  // STEP: the key at 1 s doubled, the value before it up to it.
  EXPECT_EQ(std::vector<float>(a.keys.begin() + turn.key_first, a.keys.begin() + turn.key_first + turn.key_count),
            (std::vector<float>{0, 0.5f, 0.5f}));
  EXPECT_NEAR(a.values[turn.value_first + 4 * 2 + 1], 1, 1e-6);  // the last key: about +Y
  EXPECT_NEAR(a.values[turn.value_first + 4 * 2 + 3], M_PI / 2, 1e-6);
  EXPECT_NEAR(a.values[turn.value_first + 4 * 1 + 3], 0, 1e-6);
  ASSERT_EQ(a.nodes.size(), 1u);
  const AnimNode& arm = a.nodes[0];
  EXPECT_EQ(arm.name, "Arm");
  EXPECT_EQ(arm.parent, -1);
  EXPECT_NEAR(arm.above.m[12], 2, 1e-9);  // Base's translation, above the animated node
  EXPECT_NEAR(arm.translation[1], 1, 1e-9);
  ASSERT_EQ(a.routes.size(), 2u);
  EXPECT_EQ(a.routes[0].field, AnimField::Translation);
  EXPECT_EQ(a.routes[1].field, AnimField::Rotation);
  ASSERT_EQ(a.object_node.size(), s->objects.size());
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(*s, "Arm"))], 0);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(*s, "Base"))], -1);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(*s, "Still"))], -1);

  // The arm's origin (2, 1, 0) and its quad's corner (3, 1, 0) at rest, moved.
  AnimPose p;
  evaluateAt(a, 0.5, p);  // a quarter: half way to (1 1 0), not turned yet
  expectPoint(apply(p.node_delta[0], 2, 1, 0), 2.5, 1, 0, "origin at 0.5 s");
  expectPoint(apply(p.node_delta[0], 3, 1, 0), 3.5, 1, 0, "corner at 0.5 s");
  evaluateAt(a, 1.0, p);  // at the STEP key: turned (the later value from the key on)
  expectPoint(apply(p.node_delta[0], 3, 1, 0), 3, 1, -1, "corner at 1 s");
  evaluateAt(a, 1.5, p);  // three quarters: back half way, turned 90 degrees about +Y
  expectPoint(apply(p.node_delta[0], 2, 1, 0), 2.5, 1, 0, "origin at 1.5 s");
  expectPoint(apply(p.node_delta[0], 3, 1, 0), 2.5, 1, -1, "corner at 1.5 s");
}

TEST(GltfAnimation, AnAnimationOfNoDurationIsNotPlayedWithAWarningAndTheModelLoads) {
  Diagnostics d;
  const auto s = loadScene(test::sourcePath("tests/data/scene/anim/still.gltf"), {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 6u);
  EXPECT_TRUE(s->animation.empty());
  bool said = false;
  for (const Diagnostic& w : d.warnings())
    said |= w.message == "animation \"Wave\" lasts 0 s (it must last > 0 s): it is not played (what it moves stays at rest)";
  EXPECT_TRUE(said);
}

}  // namespace
}  // namespace tourgen
