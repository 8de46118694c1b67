// A VRML97 model's animation as the loader extracts it (vrml_animation.h, the walk): the
// clocks' fields, the curves' keys and values, the routes and the animated Transform
// instances with their rest matrices, objects split at moving parts, routed materials kept
// apart, the set through the loader's child process, and the animations refused with a
// warning while the rest of the model loads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/SbTime.h>
#include <Inventor/VRMLnodes/SoVRMLMaterial.h>
#include <Inventor/VRMLnodes/SoVRMLTransform.h>
#include <Inventor/fields/SoSFTime.h>
#include <Inventor/nodes/SoSeparator.h>
#include <Inventor/sensors/SoSensorManager.h>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

using test::sourcePath;

Scene loadAnim(const std::string& file, Diagnostics& diag, LoadOptions o = {}) {
  std::optional<Scene> s = loadScene(sourcePath("tests/data/scene/anim/" + file), o, diag);
  if (!s) {
    ADD_FAILURE() << file << ": " << (diag.firstError() ? diag.firstError()->message : "no scene");
    return Scene();
  }
  return std::move(*s);
}

template <class T>
int indexNamed(const std::vector<T>& v, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i].name == name) return static_cast<int>(i);
  return -1;
}

int objectNamed(const Scene& s, const std::string& name) { return indexNamed(s.objects, name); }

std::vector<float> keysOf(const AnimationSet& a, const AnimCurve& c) {
  return {a.keys.begin() + c.key_first, a.keys.begin() + c.key_first + c.key_count};
}
std::vector<float> valuesOf(const AnimationSet& a, const AnimCurve& c) {
  return {a.values.begin() + c.value_first, a.values.begin() + c.value_first + c.key_count * c.width};
}

/// The route setting `field`, or nullptr.
const AnimRoute* routeTo(const AnimationSet& a, AnimField field, int target) {
  for (const AnimRoute& r : a.routes)
    if (r.field == field && r.target == target) return &r;
  return nullptr;
}

/// The material of the first triangle of object `o`.
uint32_t materialOfObject(const Scene& s, int o) {
  for (std::size_t t = 0; t < s.triangleCount(); ++t)
    if (static_cast<int>(s.object_ids[t]) == o) return s.material_ids[t];
  ADD_FAILURE() << "object " << o << " has no triangles";
  return 0;
}

void expectMatrix(const Mat4d& m, const std::vector<double>& want) {
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(m.m[k], want[static_cast<std::size_t>(k)], 1e-6) << "element " << k;
}

TEST(VrmlAnimation, ClockFieldsAsWritten) {
  Diagnostics diag;
  const Scene s = loadAnim("arm.wrl", diag);
  EXPECT_TRUE(diag.warnings().empty()) << formatDiagnostic(diag.warnings().front());
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.clocks.size(), 2u);
  const AnimClock& clock = a.clocks[static_cast<std::size_t>(indexNamed(a.clocks, "Clock"))];
  EXPECT_DOUBLE_EQ(clock.cycle_s, 4);
  EXPECT_DOUBLE_EQ(clock.start_s, 1);
  EXPECT_DOUBLE_EQ(clock.stop_s, 0.5);
  EXPECT_TRUE(clock.loop);
  EXPECT_TRUE(clock.enabled);
  ASSERT_GE(indexNamed(a.clocks, "Slow"), 0);
  const AnimClock& slow = a.clocks[static_cast<std::size_t>(indexNamed(a.clocks, "Slow"))];
  EXPECT_DOUBLE_EQ(slow.cycle_s, 10);
  EXPECT_DOUBLE_EQ(slow.start_s, 2);
  EXPECT_DOUBLE_EQ(slow.stop_s, 30);
  EXPECT_FALSE(slow.loop);
  EXPECT_FALSE(slow.enabled);
}

TEST(VrmlAnimation, CurvesKeysValuesAndClocks) {
  Diagnostics diag;
  const Scene s = loadAnim("arm.wrl", diag);
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.curves.size(), 4u);
  const int clock = indexNamed(a.clocks, "Clock"), slow = indexNamed(a.clocks, "Slow");
  const AnimCurve& spin = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Spin"))];
  EXPECT_EQ(spin.kind, CurveKind::Orientation);
  EXPECT_EQ(spin.width, 4u);
  EXPECT_EQ(spin.clock, clock);
  EXPECT_EQ(keysOf(a, spin), (std::vector<float>{0, 0.5f, 1}));
  const std::vector<float> sv = valuesOf(a, spin);
  ASSERT_EQ(sv.size(), 12u);
  EXPECT_NEAR(sv[5], 1, 1e-6);  // key 1: axis (0 1 0), angle 3.14159
  EXPECT_NEAR(sv[7], 3.14159f, 1e-5);
  const AnimCurve& lift = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Lift"))];
  EXPECT_EQ(lift.kind, CurveKind::Position);
  EXPECT_EQ(lift.clock, slow);
  EXPECT_EQ(valuesOf(a, lift), (std::vector<float>{0, 1, 0, 0, 2, 0}));
  const AnimCurve& glow = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Glow"))];
  EXPECT_EQ(glow.kind, CurveKind::Color);
  EXPECT_EQ(keysOf(a, glow), (std::vector<float>{0, 0.25f, 1}));
  EXPECT_EQ(valuesOf(a, glow), (std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  const AnimCurve& fade = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Fade"))];
  EXPECT_EQ(fade.kind, CurveKind::Scalar);
  EXPECT_EQ(valuesOf(a, fade), (std::vector<float>{0, 0.5f}));
}

TEST(VrmlAnimation, ArmOnARotatingBase) {
  Diagnostics diag;
  const Scene s = loadAnim("arm.wrl", diag);
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.nodes.size(), 3u);
  const int base = indexNamed(a.nodes, "Base"), arm = indexNamed(a.nodes, "Arm"), tool = indexNamed(a.nodes, "Tool");
  ASSERT_GE(base, 0);
  ASSERT_GE(arm, 0);
  ASSERT_GE(tool, 0);
  const AnimNode& b = a.nodes[static_cast<std::size_t>(base)];
  const AnimNode& m = a.nodes[static_cast<std::size_t>(arm)];
  EXPECT_EQ(b.parent, -1);
  EXPECT_EQ(m.parent, base);
  expectMatrix(b.above, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  expectMatrix(m.above, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  EXPECT_DOUBLE_EQ(b.translation[0], 2);
  EXPECT_NEAR(b.rotation[1], 1, 1e-6);
  EXPECT_NEAR(b.rotation[3], 0.5, 1e-6);
  EXPECT_NEAR(b.center[1], 0.3, 1e-6);
  // Tool sits under a static turn and lift inside Base: `above` is that static matrix alone
  // (Base's rest pose, its centre included, taken out), R_z(90 deg) then up 0.5.
  const AnimNode& t = a.nodes[static_cast<std::size_t>(tool)];
  EXPECT_EQ(t.parent, base);
  expectMatrix(t.above, {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0.5, 0, 1});
  ASSERT_NE(routeTo(a, AnimField::Scale, tool), nullptr);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(s, "Tool"))], tool);
  EXPECT_DOUBLE_EQ(m.translation[1], 1);
  EXPECT_DOUBLE_EQ(m.center[1], -0.5);
  const int spin = indexNamed(a.curves, "Spin"), lift = indexNamed(a.curves, "Lift");
  ASSERT_NE(routeTo(a, AnimField::Rotation, base), nullptr);
  EXPECT_EQ(routeTo(a, AnimField::Rotation, base)->curve, spin);
  ASSERT_NE(routeTo(a, AnimField::Translation, arm), nullptr);
  EXPECT_EQ(routeTo(a, AnimField::Translation, arm)->curve, lift);
  // Objects: each moving part its own, attached to its node; the others static.
  ASSERT_EQ(a.object_node.size(), s.objects.size());
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(s, "Base"))], base);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(s, "Arm"))], arm);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(s, "Floor"))], -1);
  EXPECT_EQ(a.object_node[static_cast<std::size_t>(objectNamed(s, "Other"))], -1);
}

TEST(VrmlAnimation, RoutedMaterialIsNotShared) {
  Diagnostics diag;
  const Scene s = loadAnim("arm.wrl", diag);
  const AnimationSet& a = s.animation;
  // Lamp and Other's material have equal values; only Lamp is routed.
  const uint32_t lamp = materialOfObject(s, objectNamed(s, "Arm")), other = materialOfObject(s, objectNamed(s, "Other"));
  EXPECT_NE(lamp, other);
  EXPECT_EQ(std::memcmp(&s.materials[lamp].diffuse, &s.materials[other].diffuse, sizeof(Vec3f)), 0);
  ASSERT_NE(routeTo(a, AnimField::DiffuseColor, static_cast<int>(lamp)), nullptr);
  EXPECT_EQ(routeTo(a, AnimField::DiffuseColor, static_cast<int>(lamp))->curve, indexNamed(a.curves, "Glow"));
  ASSERT_NE(routeTo(a, AnimField::Transparency, static_cast<int>(lamp)), nullptr);
  EXPECT_EQ(routeTo(a, AnimField::Transparency, static_cast<int>(lamp))->curve, indexNamed(a.curves, "Fade"));
  for (const AnimRoute& r : a.routes)
    if (r.field >= AnimField::DiffuseColor) {
      EXPECT_EQ(r.target, static_cast<int>(lamp));
    }
}

TEST(VrmlAnimation, ProtoUsedTwiceSplitsItsMovingArm) {
  Diagnostics diag;
  const Scene s = loadAnim("proto.wrl", diag);
  EXPECT_TRUE(diag.warnings().empty());
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.nodes.size(), 2u);  // one per instance
  std::string names;
  for (const SceneObject& o : s.objects) names += o.name + "; ";
  ASSERT_EQ(s.objects.size(), 4u) << names;
  for (const char* cell : {"PlaceA", "PlaceB"}) {
    const int fixed = objectNamed(s, cell), arm = objectNamed(s, std::string(cell) + "/armRotation");
    ASSERT_GE(fixed, 0) << cell << " in " << names;
    ASSERT_GE(arm, 0) << cell << " in " << names;
    EXPECT_EQ(a.object_node[static_cast<std::size_t>(fixed)], -1);
    const int node = a.object_node[static_cast<std::size_t>(arm)];
    ASSERT_GE(node, 0);
    EXPECT_EQ(a.nodes[static_cast<std::size_t>(node)].parent, -1);
    ASSERT_NE(routeTo(a, AnimField::Rotation, node), nullptr);
    std::size_t arm_triangles = 0;
    for (std::size_t t = 0; t < s.triangleCount(); ++t) arm_triangles += static_cast<int>(s.object_ids[t]) == arm;
    EXPECT_EQ(arm_triangles, 12u) << cell;  // the arm's box only
  }
  // CellB's body stands at (5, 0, 0): its arm's frame lies there.
  const int b = a.object_node[static_cast<std::size_t>(objectNamed(s, "PlaceB/armRotation"))];
  expectMatrix(a.nodes[static_cast<std::size_t>(b)].above, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1});
}

TEST(VrmlAnimation, AUsedTransformMovesInEachPlace) {
  Diagnostics diag;
  const Scene s = loadAnim("use.wrl", diag);
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.nodes.size(), 2u);
  ASSERT_EQ(a.routes.size(), 2u);
  EXPECT_EQ(a.routes[0].curve, a.routes[1].curve);
  EXPECT_NE(a.routes[0].target, a.routes[1].target);
  ASSERT_EQ(s.objects.size(), 2u);  // a USE is an object of its own
  EXPECT_NE(a.object_node[0], a.object_node[1]);
  expectMatrix(a.nodes[0].above, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  expectMatrix(a.nodes[1].above, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1});
}

void expectSameAnimation(const AnimationSet& x, const AnimationSet& y) {
  ASSERT_EQ(x.clocks.size(), y.clocks.size());
  for (std::size_t i = 0; i < x.clocks.size(); ++i) {
    EXPECT_EQ(x.clocks[i].name, y.clocks[i].name);
    EXPECT_EQ(x.clocks[i].cycle_s, y.clocks[i].cycle_s);
    EXPECT_EQ(x.clocks[i].start_s, y.clocks[i].start_s);
    EXPECT_EQ(x.clocks[i].stop_s, y.clocks[i].stop_s);
    EXPECT_EQ(x.clocks[i].loop, y.clocks[i].loop);
    EXPECT_EQ(x.clocks[i].enabled, y.clocks[i].enabled);
  }
  ASSERT_EQ(x.curves.size(), y.curves.size());
  for (std::size_t i = 0; i < x.curves.size(); ++i) {
    EXPECT_EQ(x.curves[i].name, y.curves[i].name);
    EXPECT_EQ(x.curves[i].kind, y.curves[i].kind);
    EXPECT_EQ(x.curves[i].clock, y.curves[i].clock);
    EXPECT_EQ(x.curves[i].key_first, y.curves[i].key_first);
    EXPECT_EQ(x.curves[i].key_count, y.curves[i].key_count);
    EXPECT_EQ(x.curves[i].value_first, y.curves[i].value_first);
    EXPECT_EQ(x.curves[i].width, y.curves[i].width);
  }
  EXPECT_EQ(x.keys, y.keys);
  EXPECT_EQ(x.values, y.values);
  ASSERT_EQ(x.routes.size(), y.routes.size());
  for (std::size_t i = 0; i < x.routes.size(); ++i) {
    EXPECT_EQ(x.routes[i].curve, y.routes[i].curve);
    EXPECT_EQ(x.routes[i].field, y.routes[i].field);
    EXPECT_EQ(x.routes[i].target, y.routes[i].target);
  }
  ASSERT_EQ(x.nodes.size(), y.nodes.size());
  for (std::size_t i = 0; i < x.nodes.size(); ++i) {
    EXPECT_EQ(x.nodes[i].name, y.nodes[i].name);
    EXPECT_EQ(x.nodes[i].parent, y.nodes[i].parent);
    EXPECT_EQ(std::memcmp(x.nodes[i].above.m, y.nodes[i].above.m, sizeof x.nodes[i].above.m), 0);
    EXPECT_EQ(std::memcmp(x.nodes[i].translation, y.nodes[i].translation, sizeof(double) * 3), 0);
    EXPECT_EQ(std::memcmp(x.nodes[i].rotation, y.nodes[i].rotation, sizeof(double) * 4), 0);
    EXPECT_EQ(std::memcmp(x.nodes[i].scale, y.nodes[i].scale, sizeof(double) * 3), 0);
    EXPECT_EQ(std::memcmp(x.nodes[i].scale_orientation, y.nodes[i].scale_orientation, sizeof(double) * 4), 0);
    EXPECT_EQ(std::memcmp(x.nodes[i].center, y.nodes[i].center, sizeof(double) * 3), 0);
  }
  EXPECT_EQ(x.object_node, y.object_node);
}

TEST(VrmlAnimation, ComesBackFromTheChildProcessWhole) {
  for (const char* file : {"arm.wrl", "proto.wrl"}) {
    Diagnostics d1, d2;
    LoadOptions in_process;
    in_process.in_process = true;
    const Scene child = loadAnim(file, d1), here = loadAnim(file, d2, in_process);
    ASSERT_FALSE(here.animation.empty()) << file;
    expectSameAnimation(child.animation, here.animation);
  }
}

TEST(VrmlAnimation, UpAxisAndUnitsTurnTheRootNodesOnly) {
  Diagnostics diag;
  LoadOptions o;
  o.up = UpAxis::Z;
  o.metres_per_unit = 2;
  const Scene s = loadAnim("arm.wrl", diag, o);
  const AnimationSet& a = s.animation;
  // (x, y, z) -> 2 (x, z, -y): columns x -> (2, 0, 0), y -> (0, 0, -2), z -> (0, 2, 0).
  expectMatrix(a.nodes[static_cast<std::size_t>(indexNamed(a.nodes, "Base"))].above,
               {2, 0, 0, 0, 0, 0, -2, 0, 0, 2, 0, 0, 0, 0, 0, 1});
  expectMatrix(a.nodes[static_cast<std::size_t>(indexNamed(a.nodes, "Arm"))].above,
               {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
}

bool warned(const Diagnostics& d, const std::string& part, int line = -1) {
  for (const Diagnostic& w : d.warnings())
    if (w.message.find(part) != std::string::npos && (line < 0 || w.line == line)) return true;
  return false;
}

TEST(VrmlAnimation, BadAnimationsAreSkippedWithAWarningAndTheRestLoads) {
  Diagnostics diag;
  const Scene s = loadAnim("bad.wrl", diag);
  EXPECT_EQ(s.triangleCount(), 60u);  // five boxes
  EXPECT_TRUE(warned(diag, "Backwards: its keys decrease", 10));
  EXPECT_TRUE(warned(diag, "Miscounted has 2 keys but 3 keyValues", 11));
  EXPECT_TRUE(warned(diag, "Outside: key 1 is 1.5", 12));
  EXPECT_TRUE(warned(diag, "TimeSensor Stopped: cycleInterval 0", 9));
  EXPECT_TRUE(warned(diag, "1 route from Scripts (the first ROUTE S.v TO A.scale) is dropped: tourgen runs no scripts", 36));
  EXPECT_TRUE(warned(diag, "ROUTE Number.value_changed TO D.set_translation was not connected", 26));
  EXPECT_TRUE(warned(diag, "ROUTE Touch.touchTime TO Clock.startTime: no event fires", 31));
  EXPECT_TRUE(warned(diag, "ROUTE Dim.value_changed TO Bulb.intensity: tourgen animates only Transform and Material", 35));
  // Only the good one animates.
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.routes.size(), 1u);
  ASSERT_EQ(a.nodes.size(), 1u);
  EXPECT_EQ(a.nodes[0].name, "E");
  EXPECT_EQ(a.curves[static_cast<std::size_t>(a.routes[0].curve)].name, "Good");
}

/// The value of a linear curve at fraction f, by hand (the test's own reading of VRML97's
/// interpolators, not the library's evaluation).
std::vector<float> linearAt(const AnimationSet& a, const AnimCurve& c, double f) {
  const std::vector<float> k = keysOf(a, c), v = valuesOf(a, c);
  std::size_t i = 0;
  while (i + 2 < k.size() && f > k[i + 1]) ++i;
  const double u = std::clamp((f - k[i]) / (k[i + 1] - k[i]), 0.0, 1.0);
  std::vector<float> out(c.width);
  for (std::size_t j = 0; j < c.width; ++j)
    out[j] = static_cast<float>((1 - u) * v[i * c.width + j] + u * v[(i + 1) * c.width + j]);
  return out;
}

TEST(VrmlAnimation, CoinPlayingTheModelAgreesWithTheExtractedCurves) {
  // Coin runs the model's TimeSensor when its clock starts at 0 before the read and only
  // moves forward; the extracted keys, values and clock give the same values at each time.
  Diagnostics diag;
  LoadOptions in_process;
  in_process.in_process = true;
  const Scene s = loadAnim("oracle.wrl", diag, in_process);
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.clocks.size(), 1u);
  ASSERT_EQ(a.curves.size(), 2u);
  const AnimCurve& move = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Move"))];
  const AnimCurve& tint = a.curves[static_cast<std::size_t>(indexNamed(a.curves, "Tint"))];
  const AnimClock& clock = a.clocks[0];

  SoDB::init();
  SoDB::enableRealTimeSensor(FALSE);
  auto* real_time = static_cast<SoSFTime*>(SoDB::getGlobalField("realTime"));
  const SbTime was = real_time->getValue();
  real_time->setValue(SbTime(0.0));
  const std::string text = test::slurp(sourcePath("tests/data/scene/anim/oracle.wrl"));
  SoInput in;
  in.setBuffer(text.data(), text.size());
  SoSeparator* root = SoDB::readAll(&in);
  ASSERT_NE(root, nullptr);
  root->ref();
  SoNodeList found;
  ASSERT_GT(SoNode::getByName("Box1", found), 0);
  auto* box = static_cast<SoVRMLTransform*>(found[found.getLength() - 1]);
  found.truncate(0);
  ASSERT_GT(SoNode::getByName("Paint", found), 0);
  auto* paint = static_cast<SoVRMLMaterial*>(found[found.getLength() - 1]);
  for (double t : {0.5, 1.7, 2.9, 3.6, 5.3, 9.1}) {
    real_time->setValue(SbTime(t));
    SoDB::getSensorManager()->processDelayQueue(FALSE);
    const double f = std::fmod(t - clock.start_s, clock.cycle_s) / clock.cycle_s;
    const std::vector<float> p = linearAt(a, move, f), c = linearAt(a, tint, f);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(box->translation.getValue()[j], p[static_cast<std::size_t>(j)], 1e-4) << "t " << t;
      EXPECT_NEAR(paint->diffuseColor.getValue()[j], c[static_cast<std::size_t>(j)], 1e-4) << "t " << t;
    }
  }
  root->unref();
  real_time->setValue(was);
  SoDB::enableRealTimeSensor(TRUE);
}

TEST(VrmlAnimation, AStillModelHasNoAnimation) {
  Diagnostics diag;
  std::optional<Scene> s = loadScene(sourcePath("models/hall-heights.wrl"), {}, diag);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->animation.empty());
  EXPECT_TRUE(s->animation.nodes.empty());
  EXPECT_TRUE(s->animation.object_node.empty());
}

}  // namespace
}  // namespace tourgen
