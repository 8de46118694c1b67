// An X3D model's animation (XML and classic encodings): TimeSensors, interpolators and ROUTEs
// carried by the X3D front end into the VRML97 text, so that the VRML97 extractor reads them.
// The twins of tests/data/scene/anim/arm.wrl and proto.wrl are Castle's tovrmlx3d output (an
// independent writer of X3D): each must give the VRML97 file's AnimationSet and triangles.
// What the front end cannot carry is left out with a warning at the ROUTE's line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

using test::sourcePath;

struct Folder : test::ScratchDir {
  Folder() : test::ScratchDir("x3danim") {}
};

Scene loadFile(const std::string& path, Diagnostics& diag) {
  std::optional<Scene> s = loadScene(path, {}, diag);
  if (!s) {
    ADD_FAILURE() << path << ": " << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "no scene");
    return Scene();
  }
  return std::move(*s);
}

Scene loadAnim(const std::string& file, Diagnostics& diag) {
  return loadFile(sourcePath("tests/data/scene/anim/" + file), diag);
}

constexpr double kTol = 1e-6;  // the twins write Coin's floats as doubles: equal as floats

void expectNear(const double* a, const double* b, int n, const std::string& what) {
  for (int i = 0; i < n; ++i) EXPECT_NEAR(a[i], b[i], kTol) << what << " [" << i << "]";
}

void expectSameAnimation(const AnimationSet& want, const AnimationSet& got) {
  ASSERT_EQ(got.clocks.size(), want.clocks.size());
  for (std::size_t i = 0; i < want.clocks.size(); ++i) {
    const AnimClock &w = want.clocks[i], &g = got.clocks[i];
    EXPECT_EQ(g.name, w.name);
    EXPECT_NEAR(g.cycle_s, w.cycle_s, kTol) << w.name;
    EXPECT_NEAR(g.start_s, w.start_s, kTol) << w.name;
    EXPECT_NEAR(g.stop_s, w.stop_s, kTol) << w.name;
    EXPECT_EQ(g.loop, w.loop) << w.name;
    EXPECT_EQ(g.enabled, w.enabled) << w.name;
  }
  ASSERT_EQ(got.curves.size(), want.curves.size());
  for (std::size_t i = 0; i < want.curves.size(); ++i) {
    const AnimCurve &w = want.curves[i], &g = got.curves[i];
    EXPECT_EQ(g.name, w.name);
    EXPECT_EQ(g.kind, w.kind) << w.name;
    EXPECT_EQ(g.clock, w.clock) << w.name;
    EXPECT_EQ(g.width, w.width) << w.name;
    ASSERT_EQ(g.key_count, w.key_count) << w.name;
    for (std::uint32_t k = 0; k < w.key_count; ++k)
      EXPECT_NEAR(got.keys[g.key_first + k], want.keys[w.key_first + k], kTol) << w.name << " key " << k;
    for (std::uint32_t v = 0; v < w.key_count * w.width; ++v)
      EXPECT_NEAR(got.values[g.value_first + v], want.values[w.value_first + v], kTol) << w.name << " value " << v;
  }
  ASSERT_EQ(got.routes.size(), want.routes.size());
  for (std::size_t i = 0; i < want.routes.size(); ++i) {
    EXPECT_EQ(got.routes[i].curve, want.routes[i].curve) << "route " << i;
    EXPECT_EQ(got.routes[i].field, want.routes[i].field) << "route " << i;
    EXPECT_EQ(got.routes[i].target, want.routes[i].target) << "route " << i;
  }
  ASSERT_EQ(got.nodes.size(), want.nodes.size());
  for (std::size_t i = 0; i < want.nodes.size(); ++i) {
    const AnimNode &w = want.nodes[i], &g = got.nodes[i];
    EXPECT_EQ(g.name, w.name);
    EXPECT_EQ(g.parent, w.parent) << w.name;
    expectNear(g.above.m, w.above.m, 16, w.name + " above");
    expectNear(g.translation, w.translation, 3, w.name + " translation");
    expectNear(g.rotation, w.rotation, 4, w.name + " rotation");
    expectNear(g.scale, w.scale, 3, w.name + " scale");
    expectNear(g.scale_orientation, w.scale_orientation, 4, w.name + " scaleOrientation");
    expectNear(g.center, w.center, 3, w.name + " center");
  }
  EXPECT_EQ(got.object_node, want.object_node);
  EXPECT_EQ(got.switches.size(), want.switches.size());
}

void expectSameTriangles(const Scene& want, const Scene& got) {
  ASSERT_EQ(got.triangleCount(), want.triangleCount());
  ASSERT_EQ(got.positions.size(), want.positions.size());
  for (std::size_t i = 0; i < want.positions.size(); ++i)
    ASSERT_NEAR(got.positions[i], want.positions[i], 1e-5) << "position float " << i;
  EXPECT_EQ(got.object_ids, want.object_ids);
  EXPECT_EQ(got.material_ids, want.material_ids);
  ASSERT_EQ(got.objects.size(), want.objects.size());
  for (std::size_t o = 0; o < want.objects.size(); ++o) EXPECT_EQ(got.objects[o].name, want.objects[o].name);
  ASSERT_EQ(got.materials.size(), want.materials.size());
  for (std::size_t m = 0; m < want.materials.size(); ++m) {
    EXPECT_NEAR(got.materials[m].diffuse.x, want.materials[m].diffuse.x, kTol) << "material " << m;
    EXPECT_NEAR(got.materials[m].transparency, want.materials[m].transparency, kTol) << "material " << m;
  }
}

class X3dTwin : public ::testing::TestWithParam<const char*> {};

TEST_P(X3dTwin, GivesTheVrml97FilesAnimationAndTriangles) {
  const std::string twin = GetParam();
  const std::string wrl = twin.substr(0, twin.find('.')) + ".wrl";
  Diagnostics dw, dx;
  const Scene want = loadAnim(wrl, dw), got = loadAnim(twin, dx);
  EXPECT_EQ(dx.warningCount(), 0) << (dx.warnings().empty() ? "" : formatDiagnostic(dx.warnings().front()));
  EXPECT_EQ(got.format, "X3D");
  ASSERT_FALSE(want.animation.empty());
  expectSameAnimation(want.animation, got.animation);
  expectSameTriangles(want, got);
  // The same pose at any time, as the same data must give: spot-check one.
  AnimPose pw, pg;
  evaluateAt(want.animation, 2.7, pw);
  evaluateAt(got.animation, 2.7, pg);
  ASSERT_EQ(pg.node_delta.size(), pw.node_delta.size());
  for (std::size_t n = 0; n < pw.node_delta.size(); ++n)
    expectNear(pg.node_delta[n].m, pw.node_delta[n].m, 16, "delta at 2.7 s of node " + std::to_string(n));
}

INSTANTIATE_TEST_SUITE_P(AnimTwins, X3dTwin,
                         ::testing::Values("arm.x3d", "arm.x3dv", "proto.x3d", "proto.x3dv"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string n = p.param;
                           std::replace(n.begin(), n.end(), '.', '_');
                           return n;
                         });

/// The warning at `line` containing `words`, or a failure.
void expectWarningAt(const Diagnostics& d, int line, const std::string& words) {
  for (const Diagnostic& w : d.warnings())
    if (w.line == line && w.message.find(words) != std::string::npos) return;
  std::string all;
  for (const Diagnostic& w : d.warnings()) all += "\n  " + formatDiagnostic(w);
  ADD_FAILURE() << "no warning at line " << line << " saying \"" << words << "\"; the warnings:" << all;
}

class X3dBadRoutes : public ::testing::TestWithParam<const char*> {};

TEST_P(X3dBadRoutes, AreLeftOutAtTheirLinesAndTheRestLoads) {
  Diagnostics d;
  const Scene s = loadAnim(GetParam(), d);
  // The one good chain: Clock -> Lift -> Arm.translation.
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.clocks.size(), 1u);
  EXPECT_EQ(a.clocks[0].name, "Clock");
  EXPECT_DOUBLE_EQ(a.clocks[0].cycle_s, 2);
  ASSERT_EQ(a.routes.size(), 1u);
  ASSERT_EQ(a.nodes.size(), 1u);
  EXPECT_EQ(a.nodes[0].name, "Arm");
  EXPECT_EQ(a.routes[0].field, AnimField::Translation);
  EXPECT_EQ(s.triangleCount(), 24u);  // both boxes: nothing but the animation is left out
  const bool xml = std::string(GetParam()).find(".x3dv") == std::string::npos;
  const int k = xml ? 1 : 0;  // the XML file's lines are one below the classic one's
  expectWarningAt(d, 5 + k, "TimeSensor field pauseTime");
  expectWarningAt(d, 5 + k, "TimeSensor field resumeTime");
  expectWarningAt(d, 12 + k, "no node is DEF'd \"Nobody\"");
  expectWarningAt(d, 13 + k, "has no field \"set_nofield\"");
  expectWarningAt(d, 14 + k, "<IntegerSequencer>: X3D's sequencers");
  expectWarningAt(d, 16 + k, "<TouchSensor>: tourgen fires no events");
  expectWarningAt(d, 17 + k, "set_fraction is an input");
  expectWarningAt(d, 18 + k, "X3D-only fields (TimeSensor.elapsedTime)");
  expectWarningAt(d, 20, "Switch's whichChoice");  // the XML file has no line for the classic file's line 19
  expectWarningAt(d, 22, "nodes IMPORTed from an Inline: IMPORT is not supported yet");
  if (!xml) expectWarningAt(d, 19, "a ROUTE is 'ROUTE node.field TO node.field'");
}

INSTANTIATE_TEST_SUITE_P(AnimBad, X3dBadRoutes, ::testing::Values("routes_bad.x3d", "routes_bad.x3dv"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string n = p.param;
                           std::replace(n.begin(), n.end(), '.', '_');
                           return n;
                         });

std::string x3d(const std::string& head, const std::string& scene) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Immersive\" version=\"3.3\">\n<head>" + head +
         "</head>\n<Scene>\n" + scene + "</Scene>\n</X3D>\n";
}

TEST(X3dAnimation, RoutesInsideNodesAndPrototypeBodiesAndFieldAliases) {
  // A ROUTE inside a Group (written after the Group's statement), one inside a prototype's
  // body, X3D's aliases of an inputOutput field (translation, translation_changed), an
  // interpolator among a Transform's children, a renamed DEF name ("Arm.1").
  Folder f;
  Diagnostics d;
  const std::string text = x3d(
      "", "<ProtoDeclare name='Mover'><ProtoInterface>"
          "<field accessType='inputOutput' type='SFVec3f' name='at' value='0 0 0'/></ProtoInterface><ProtoBody>"
          "<Transform DEF='Body'><IS><connect nodeField='translation' protoField='at'/></IS>"
          "<Shape><Box/></Shape>"
          "<TimeSensor DEF='Tick' cycleInterval='3' loop='true'/>"
          "<ScalarInterpolator DEF='Grow' key='0 1' keyValue='1 2'/></Transform>"
          "<PositionInterpolator DEF='Wobble' key='0 1' keyValue='1 1 1 2 2 2'/>"
          "<ROUTE fromNode='Tick' fromField='fraction_changed' toNode='Wobble' toField='set_fraction'/>"
          "<ROUTE fromNode='Wobble' fromField='value_changed' toNode='Body' toField='scale'/>"
          "</ProtoBody></ProtoDeclare>\n"
          "<Group>\n"
          "  <Transform DEF='Arm.1' translation='0 1 0'><Shape><Box/></Shape>\n"
          "    <PositionInterpolator DEF='Lift' key='0 1' keyValue='0 1 0 0 2 0'/></Transform>\n"
          "  <TimeSensor DEF='Clock' cycleInterval='4' loop='true'/>\n"
          "  <ROUTE fromNode='Clock' fromField='fraction_changed' toNode='Lift' toField='set_fraction'/>\n"
          "  <ROUTE fromNode='Lift' fromField='value_changed' toNode='Arm.1' toField='translation'/>\n"
          "</Group>\n"
          "<Transform DEF='Follower' translation='5 0 0'><Shape><Box/></Shape></Transform>\n"
          "<ROUTE fromNode='Arm.1' fromField='translation_changed' toNode='Follower' toField='set_translation'/>\n"
          "<ProtoInstance name='Mover' DEF='M'/>\n");
  const Scene s = loadFile(f.write("aliases.x3d", text), d);
  // Follower's route, from Arm.1's translation_changed, reaches Coin: the extractor says it
  // takes only an interpolator's value_changed (the one warning), at the ROUTE's line.
  EXPECT_EQ(d.warningCount(), 1);
  expectWarningAt(d, 14, "only an interpolator's value_changed animates a field");
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.clocks.size(), 2u);
  // Arm.1 moved by Lift, Body's scale by Wobble in each instance (one here).
  std::vector<std::string> nodes;
  for (const AnimNode& n : a.nodes) nodes.push_back(n.name);
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "Arm.1"), nodes.end()) << "the X3D name given back";
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "Body"), nodes.end());
  bool scaled = false;
  for (const AnimRoute& r : a.routes) scaled |= r.field == AnimField::Scale;
  EXPECT_TRUE(scaled) << "the prototype body's route";
}

TEST(X3dAnimation, AClassicRouteInsideANodeOrAnInstanceIsCarried) {
  // VRML97's grammar (and classic X3D's) lets a ROUTE stand among a node's fields, of a
  // prototype's instance too.
  Folder f;
  Diagnostics d;
  const Scene s = loadFile(f.write("inside.x3dv", "#X3D V3.3 utf8\n"
                                                  "PROTO Part [ inputOutput SFVec3f at 0 0 0 ] {\n"
                                                  "  Transform { translation IS at children Shape { geometry Box { } } } }\n"
                                                  "DEF Clock TimeSensor { cycleInterval 4 loop TRUE }\n"
                                                  "DEF Lift PositionInterpolator { key [0 1] keyValue [0 0 0, 0 1 0] }\n"
                                                  "DEF Arm Transform { children Shape { geometry Box { } }\n"
                                                  "  ROUTE Clock.fraction_changed TO Lift.set_fraction }\n"
                                                  "DEF P Part { ROUTE Lift.value_changed TO P.set_at }\n"
                                                  "ROUTE Lift.value_changed TO Arm.set_translation\n"),
                           d);
  EXPECT_EQ(d.warningCount(), 0) << (d.warnings().empty() ? "" : formatDiagnostic(d.warnings().front()));
  EXPECT_EQ(s.animation.clocks.size(), 1u);
  EXPECT_EQ(s.animation.nodes.size(), 2u) << "Arm, and the Transform inside P";
  EXPECT_EQ(s.animation.routes.size(), 2u);
}

TEST(X3dAnimation, AngleUnitTurnsOrientationKeysIntoRadians) {
  Folder f;
  Diagnostics d;
  const Scene s = loadFile(
      f.write("degrees.x3d",
              x3d("<unit category='angle' name='degree' conversionFactor='0.017453292519943295'/>",
                  "<Transform DEF='Arm'><Shape><Box/></Shape></Transform>\n"
                  "<TimeSensor DEF='Clock' cycleInterval='4' loop='true'/>\n"
                  "<OrientationInterpolator DEF='Spin' key='0 1' keyValue='0 1 0 0 0 1 0 90'/>\n"
                  "<ROUTE fromNode='Clock' fromField='fraction_changed' toNode='Spin' toField='set_fraction'/>\n"
                  "<ROUTE fromNode='Spin' fromField='value_changed' toNode='Arm' toField='set_rotation'/>\n")),
      d);
  const AnimationSet& a = s.animation;
  ASSERT_EQ(a.curves.size(), 1u);
  ASSERT_EQ(a.curves[0].key_count, 2u);
  EXPECT_NEAR(a.values[a.curves[0].value_first + 7], 1.5707963267948966, 1e-6);
}

}  // namespace
}  // namespace tourgen
