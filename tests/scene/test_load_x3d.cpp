// The X3D front end (issue 16, first part): X3D's XML encoding read as the VRML97 it
// translates to. Expected triangle counts are worked out by hand: a Box is 12 triangles.
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

namespace fs = std::filesystem;

struct Folder : test::ScratchDir {
  Folder() : test::ScratchDir("x3d") {}
};

std::string x3d(const std::string& scene) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Interchange\" version=\"3.3\">\n<Scene>\n" + scene +
         "</Scene>\n</X3D>\n";
}

std::optional<Scene> load(const std::string& path, Diagnostics& d) { return loadScene(path, {}, d); }

TEST(LoadX3d, ADefUsedUnderAnotherTransformIsDrawnOncePerUseWithItsTransform) {
  Folder f;
  Diagnostics d;
  auto s = load(f.write("use.x3d", x3d("<Transform><Shape DEF='Crate'><Box/></Shape></Transform>\n"
                                       "<Transform translation='5 0 0'><Shape USE='Crate'/></Transform>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->format, "X3D");
  EXPECT_EQ(s->triangleCount(), 24u);
  const Bounds3f b = s->bounds();
  EXPECT_FLOAT_EQ(b.min.x, -1.0f);
  EXPECT_FLOAT_EQ(b.max.x, 6.0f);
  EXPECT_EQ(d.warningCount(), 0);
}

TEST(LoadX3d, SwitchTakesItsChoiceAndLodItsMostDetailedLevel) {
  // LOD: Box (12) before a Cone; Switch 1: the Box (12), not the Cone; Switch -1: nothing.
  Folder f;
  Diagnostics d;
  auto s = load(f.write("switch.x3d", x3d("<LOD range='10'><Shape><Box/></Shape><Shape><Cone/></Shape></LOD>\n"
                                          "<Switch whichChoice='1'><Shape><Cone/></Shape><Shape><Box/></Shape></Switch>\n"
                                          "<Switch whichChoice='-1'><Shape><Box/></Shape></Switch>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 24u);
}

TEST(LoadX3d, X3dNodesWithAVrml97EquivalentAreCarried) {
  // StaticGroup, CADAssembly > CADPart (moved by 10) > CADFace > Shape; PhysicalMaterial's
  // base colour is the diffuse colour; a ColorRGBA face set (alpha dropped); CoordinateDouble;
  // OrthoViewpoint as a Viewpoint. Box 12 + face set 1 = 13 triangles.
  Folder f;
  Diagnostics d;
  auto s = load(f.write("cad.x3d",
                        x3d("<StaticGroup><CADAssembly name='A'><CADPart name='P' translation='10 0 0'>\n"
                            "<CADFace name='F'><Shape containerField='shape'>\n"
                            "  <Appearance><PhysicalMaterial baseColor='0.1 0.2 0.3' metallic='0.5'/></Appearance>\n"
                            "  <Box/></Shape></CADFace></CADPart></CADAssembly></StaticGroup>\n"
                            "<Shape><IndexedFaceSet coordIndex='0 1 2 -1' colorPerVertex='false'>\n"
                            "  <CoordinateDouble point='0 0 0 1 0 0 0 1 0'/><ColorRGBA color='1 0 0 0.5'/>\n"
                            "</IndexedFaceSet></Shape>\n"
                            "<OrthoViewpoint position='0 0 20' centerOfRotation='1 1 1' description='Top'/>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 13u);
  EXPECT_FLOAT_EQ(s->bounds().max.x, 11.0f);  // the Box moved by CADPart
  bool base = false, red = false;
  for (const Material& m : s->materials) {
    base |= m.diffuse.x == 0.1f && m.diffuse.y == 0.2f && m.diffuse.z == 0.3f;
    red |= m.diffuse.x == 1.0f && m.diffuse.y == 0.0f && m.diffuse.z == 0.0f;
  }
  EXPECT_TRUE(base) << "PhysicalMaterial.baseColor";
  EXPECT_TRUE(red) << "ColorRGBA as the face's colour";
  ASSERT_EQ(s->viewpoints.size(), 1u);
  EXPECT_EQ(s->viewpoints[0].description, "Top");
  EXPECT_EQ(d.warningCount(), 0);
}

TEST(LoadX3d, ComposedGeometryBecomesTrianglesWithItsWinding) {
  // On the unit square Q (4 points, counter-clockwise seen from +z): IndexedTriangleSet 2,
  // TriangleSet of 6 points 2, IndexedQuadSet 1 quad = 2, QuadSet 2, IndexedTriangleStripSet
  // of 4 and 3 indices 2 + 1, IndexedTriangleFanSet of 4 indices 2, TriangleStripSet of 4
  // points in zigzag order 2, TriangleFanSet 3 + 3 points 1 + 1: 17 triangles, every one facing +z (a strip's
  // every other triangle is turned to keep the winding).
  Folder f;
  Diagnostics d;
  auto s = load(f.write("composed.x3d",
                        x3d("<Shape><IndexedTriangleSet index='0 1 2 0 2 3'>"
                            "<Coordinate DEF='Q' point='0 0 0 1 0 0 1 1 0 0 1 0'/></IndexedTriangleSet></Shape>\n"
                            "<Shape><TriangleSet><Coordinate point='0 0 0 1 0 0 1 1 0 5 5 5 6 5 5 6 6 5'/></TriangleSet></Shape>\n"
                            "<Shape><IndexedQuadSet index='0 1 2 3'><Coordinate USE='Q'/></IndexedQuadSet></Shape>\n"
                            "<Shape><QuadSet><Coordinate USE='Q'/></QuadSet></Shape>\n"
                            "<Shape><IndexedTriangleStripSet index='0 1 3 2 -1 0 1 2'><Coordinate USE='Q'/></IndexedTriangleStripSet></Shape>\n"
                            "<Shape><IndexedTriangleFanSet index='0 1 2 3'><Coordinate USE='Q'/></IndexedTriangleFanSet></Shape>\n"
                            "<Shape><TriangleStripSet stripCount='4'><Coordinate point='0 0 0 1 0 0 0 1 0 1 1 0'/>"
                            "</TriangleStripSet></Shape>\n"
                            "<Shape><TriangleFanSet fanCount='3 3'>"
                            "<Coordinate point='0 0 0 1 0 0 1 1 0 2 0 0 3 0 0 3 1 0'/></TriangleFanSet></Shape>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  ASSERT_EQ(s->triangleCount(), 17u);
  EXPECT_EQ(d.warningCount(), 0);
  for (std::size_t t = 0; t < s->triangleCount(); ++t) {
    const float* p = &s->positions[9 * t];
    const float z = (p[3] - p[0]) * (p[7] - p[1]) - (p[4] - p[1]) * (p[6] - p[0]);
    EXPECT_GT(z, 0.0f) << "triangle " << t << " is wound clockwise seen from +z";
    EXPECT_GT(s->normals[9 * t + 2], 0.99f) << "triangle " << t;
  }
  Diagnostics bad;
  EXPECT_FALSE(load(f.write("strip.x3d", x3d("<Shape><TriangleStripSet stripCount='5'><Coordinate point='0 0 0 1 0 0 1 1 0'/>"
                                             "</TriangleStripSet></Shape>\n")),
                    bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_EQ(bad.firstError()->line, 4);
  EXPECT_NE(bad.firstError()->message.find("stripCount 5 needs more points than its Coordinate has left"),
            std::string::npos)
      << bad.firstError()->message;
}

TEST(LoadX3d, WhatIsNotReadYetIsSkippedWithACountPerTypeAndARouteNamingNoNodeWithAWarning) {
  Folder f;
  Diagnostics d;
  auto s = load(f.write("skip.x3d", x3d("<Shape><Box/></Shape>\n"
                                        "<HAnimHumanoid name='Guide'/>\n"
                                        "<HAnimHumanoid name='Visitor'/>\n"
                                        "<TimeSensor DEF='Clock'/><ROUTE fromNode='Clock' fromField='time' toNode='X' toField='y'/>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 12u);
  ASSERT_EQ(d.warningCount(), 2) << formatDiagnostic(d.warnings().back());
  EXPECT_EQ(d.warnings()[0].message,
            "skipped 2 <HAnimHumanoid> nodes (first at line 5): the X3D front end does not read them yet");
  EXPECT_EQ(d.warnings()[1].line, 7);
  EXPECT_EQ(d.warnings()[1].message,
            "left out ROUTE Clock.time TO X.y: no node is DEF'd \"X\" before it (a ROUTE names DEF'd nodes) (once, first "
            "at line 7)");
}

TEST(LoadX3d, PrototypesWithInterfaceIsConnectFieldValueAndNodeFields) {
  // A Press: a Box whose colour and size come from the instance (IS), and an extra node
  // field holding a Sphere's Shape. Two instances: 2 Boxes (24) + one given Sphere.
  Folder f;
  Diagnostics d;
  const std::string sphere_only = "#VRML V2.0 utf8\nShape { geometry Sphere { } }\n";
  Diagnostics ds;
  auto reference = load(f.write("sphere.wrl", sphere_only), ds);
  ASSERT_TRUE(reference);
  auto s = load(f.write("proto.x3d",
                        x3d("<ProtoDeclare name='Press'>\n"
                            " <ProtoInterface>\n"
                            "  <field name='colour' type='SFColor' accessType='inputOutput' value='0.6 0.6 0.6'/>\n"
                            "  <field name='frame' type='SFVec3f' accessType='initializeOnly' value='1 1 1'/>\n"
                            "  <field name='extra' type='MFNode' accessType='inputOutput'/>\n"
                            " </ProtoInterface>\n"
                            " <ProtoBody><Group>\n"
                            "  <Shape DEF='Body'><Appearance><Material><IS><connect nodeField='diffuseColor' protoField='colour'/></IS>"
                            "</Material></Appearance>\n"
                            "   <Box><IS><connect nodeField='size' protoField='frame'/></IS></Box></Shape>\n"
                            "  <Group><IS><connect nodeField='children' protoField='extra'/></IS></Group>\n"
                            " </Group></ProtoBody>\n"
                            "</ProtoDeclare>\n"
                            "<Shape DEF='Body'><Box/></Shape>\n"  // the body's DEF names are its own
                            "<Transform translation='10 0 0'><ProtoInstance name='Press' DEF='P1'>\n"
                            " <fieldValue name='colour' value='1 0 0'/><fieldValue name='frame' value='2 2 2'/>\n"
                            " <fieldValue name='extra'><Shape><Sphere/></Shape></fieldValue>\n"
                            "</ProtoInstance></Transform>\n"
                            "<ProtoInstance USE='P1'/>\n")),
                d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(d.warningCount(), 0) << formatDiagnostic(d.warnings()[0]);
  // Body (12) + two uses of P1, each a 2 m Box (12) and the Sphere.
  EXPECT_EQ(s->triangleCount(), 12u + 2 * (12u + reference->triangleCount()));
  const Bounds3f b = s->bounds();
  EXPECT_FLOAT_EQ(b.max.x, 11.0f);  // the 2 m Box moved by 10
  bool red = false;
  for (const Material& m : s->materials) red |= m.diffuse.x == 1.0f && m.diffuse.y == 0.0f;
  EXPECT_TRUE(red) << "the instance's colour through IS";
}

TEST(LoadX3d, TheSameSceneInXmlAndAsVrml97GivesTheSameScene) {
  Folder f;
  Diagnostics d1, d2;
  auto a = load(f.write("s.x3d", x3d("<Transform rotation='0 1 0 0.5' translation='1 2 3'><Shape>"
                                     "<Appearance><Material diffuseColor='0.5 0.25 1'/></Appearance>"
                                     "<Cylinder radius='0.5' height='2'/></Shape></Transform>\n")),
                d1);
  auto b = load(f.write("s.wrl", "#VRML V2.0 utf8\nTransform { rotation 0 1 0 0.5 translation 1 2 3 children Shape {\n"
                                 "appearance Appearance { material Material { diffuseColor 0.5 0.25 1 } }\n"
                                 "geometry Cylinder { radius 0.5 height 2 } } }\n"),
                d2);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->normals, b->normals);
  EXPECT_EQ(a->one_sided, b->one_sided);
  ASSERT_EQ(a->materials.size(), b->materials.size());
  EXPECT_EQ(a->materials[0].diffuse.y, b->materials[0].diffuse.y);
}

// One scene in X3D's classic encoding and, written by hand, in its XML encoding: a
// prototype with IS and an MFNode field, DEF/USE, Switch, composed geometry, a Script with
// its own fields, a ROUTE, a comment, commas, an escaped quote. Crate 12 + its USE 12 +
// the instance P1 twice (a 2 m Box 12 and a Sphere each) + the Switch's one triangle.
const char* const kClassicScene = R"(#X3D V3.3 utf8
PROFILE Immersive
COMPONENT CADGeometry:2
META "generator" "by hand, for tourgen's tests"
# a comment
PROTO Press [
  inputOutput SFColor colour 0.6 0.6 0.6
  initializeOnly SFVec3f frame 1 1 1
  inputOutput MFNode extra [ ]
] {
  Group { children [
    Shape { appearance Appearance { material Material { diffuseColor IS colour } }
            geometry Box { size IS frame } }
    Group { children IS extra }
  ] }
}
DEF Crate Shape { geometry Box { size 1, 1, 1 } }
Transform { translation 5 0 0 children [ USE Crate ] }
Transform { translation 10 0 0
  children DEF P1 Press { colour 1 0 0 frame 2 2 2 extra [ Shape { geometry Sphere { } } ] } }
USE P1
Switch { whichChoice 1 children [ Shape { geometry Cone { } }
  Shape { geometry IndexedTriangleSet { index [ 0 1 2 ] coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } } } ] }
DEF Clock TimeSensor { loop TRUE }
DEF S Script { inputOnly SFTime tick initializeOnly SFNode target USE Crate url "ecmascript: function tick(v) { }" }
ROUTE Clock.time TO S.tick
Viewpoint { position 0 2 20 description "The \"front\" view" }
)";

const char* const kXmlScene = R"(<ProtoDeclare name='Press'><ProtoInterface>
  <field name='colour' type='SFColor' accessType='inputOutput' value='0.6 0.6 0.6'/>
  <field name='frame' type='SFVec3f' accessType='initializeOnly' value='1 1 1'/>
  <field name='extra' type='MFNode' accessType='inputOutput'/>
 </ProtoInterface><ProtoBody><Group>
  <Shape><Appearance><Material><IS><connect nodeField='diffuseColor' protoField='colour'/></IS></Material></Appearance>
   <Box><IS><connect nodeField='size' protoField='frame'/></IS></Box></Shape>
  <Group><IS><connect nodeField='children' protoField='extra'/></IS></Group>
 </Group></ProtoBody></ProtoDeclare>
<Shape DEF='Crate'><Box size='1 1 1'/></Shape>
<Transform translation='5 0 0'><Shape USE='Crate'/></Transform>
<Transform translation='10 0 0'><ProtoInstance name='Press' DEF='P1'>
 <fieldValue name='colour' value='1 0 0'/><fieldValue name='frame' value='2 2 2'/>
 <fieldValue name='extra'><Shape><Sphere/></Shape></fieldValue></ProtoInstance></Transform>
<ProtoInstance USE='P1'/>
<Switch whichChoice='1'><Shape><Cone/></Shape>
 <Shape><IndexedTriangleSet index='0 1 2'><Coordinate point='0 0 0, 1 0 0, 0 1 0'/></IndexedTriangleSet></Shape></Switch>
<TimeSensor DEF='Clock' loop='true'/>
<Viewpoint position='0 2 20' description='The "front" view'/>
)";

TEST(LoadX3d, TheSameSceneInClassicAndXmlEncodingGivesTheSameScene) {
  Folder f;
  Diagnostics ds, dc, dx;
  auto sphere = load(f.write("sphere.wrl", "#VRML V2.0 utf8\nShape { geometry Sphere { } }\n"), ds);
  ASSERT_TRUE(sphere);
  auto c = load(f.write("scene.x3dv", kClassicScene), dc);
  ASSERT_TRUE(c) << formatDiagnostic(*dc.firstError());
  auto x = load(f.write("scene.x3d", x3d(kXmlScene)), dx);
  ASSERT_TRUE(x) << formatDiagnostic(*dx.firstError());
  EXPECT_EQ(dc.warningCount(), 0) << formatDiagnostic(dc.warnings()[0]);
  EXPECT_EQ(c->format, "X3D");
  EXPECT_EQ(c->triangleCount(), 12u + 12u + 2 * (12u + sphere->triangleCount()) + 1u);
  EXPECT_EQ(c->positions, x->positions);
  EXPECT_EQ(c->normals, x->normals);
  EXPECT_EQ(c->one_sided, x->one_sided);
  ASSERT_EQ(c->materials.size(), x->materials.size());
  for (std::size_t i = 0; i < c->materials.size(); ++i) EXPECT_EQ(c->materials[i].diffuse.x, x->materials[i].diffuse.x) << i;
  ASSERT_EQ(c->viewpoints.size(), 1u);
  EXPECT_EQ(c->viewpoints[0].description, "The \"front\" view");
  EXPECT_EQ(x->viewpoints[0].description, c->viewpoints[0].description);
}

TEST(LoadX3d, UnitsConvertTheFilesLengthsAndAnglesButNotThoseOfAnInlinedFile) {
  // Millimetres and degrees: a 2000 x 4000 x 6000 mm Box turned 90 degrees about z and moved
  // 1000 mm along x spans x -1..3, y -1..1, z -3..3 m. The inlined file has no <unit>: its
  // 1 m Box 5 m up spans y 4.5..5.5 m. 24 triangles. In the classic encoding, the same.
  Folder f;
  f.write("metres.x3dv", "#X3D V3.3 utf8\nTransform { translation 0 5 0 children Shape { geometry Box { size 1 1 1 } } }\n");
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<X3D version=\"3.3\"><head>\n"
      "<unit category='length' name='mm' conversionFactor='0.001'/>\n"
      "<unit category='angle' name='degrees' conversionFactor='0.017453292519943295'/>\n"
      "<unit category='mass' name='g' conversionFactor='0.001'/></head>\n<Scene>\n"
      "<Transform rotation='0 0 1 90' translation='1000 0 0'><Shape><Box size='2000 4000 6000'/></Shape></Transform>\n"
      "<Inline url='\"metres.x3dv\"'/>\n</Scene></X3D>\n";
  const std::string classic =
      "#X3D V3.3 utf8\nPROFILE Interchange\nUNIT length mm 0.001\nUNIT angle degrees 0.017453292519943295\n"
      "Transform { rotation 0 0 1 90 translation 1000 0 0 children Shape { geometry Box { size 2000 4000 6000 } } }\n"
      "Inline { url \"metres.x3dv\" }\n";
  for (const auto& [name, text] : {std::pair{"units.x3d", xml}, std::pair{"units.x3dv", classic}}) {
    Diagnostics d;
    auto s = load(f.write(name, text), d);
    ASSERT_TRUE(s) << name << ": " << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), 24u) << name;
    const Bounds3f b = s->bounds();
    EXPECT_NEAR(b.min.x, -1.0f, 1e-5f) << name;
    EXPECT_NEAR(b.max.x, 3.0f, 1e-5f) << name;
    EXPECT_NEAR(b.min.y, -1.0f, 1e-5f) << name;
    EXPECT_NEAR(b.max.y, 5.5f, 1e-5f) << name;
    EXPECT_NEAR(b.min.z, -3.0f, 1e-5f) << name;
    EXPECT_NEAR(b.max.z, 3.0f, 1e-5f) << name;
  }
}

TEST(LoadX3d, TheCorpusUnitsFileGivesTwoCylindersInMetres) {
  // units.x3d (km, degrees): a 0.002 x 0.001 km cylinder turned 90 degrees, x -1..1; its
  // Inline units_helper.x3dv (classic, metres): a 2 m x 1 m cylinder at x = 3, x 2..4.
  // 76 triangles each.
  if (!test::haveSharedModels()) GTEST_SKIP() << "../shared is not beside the checkout";
  Diagnostics d;
  auto s = load(test::sharedModelsDir() + "/castle-engine-demo-models/x3d/units.x3d", d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 152u);
  const Bounds3f b = s->bounds();
  EXPECT_NEAR(b.min.x, -1.0f, 1e-4f);
  EXPECT_NEAR(b.max.x, 4.0f, 1e-4f);
  EXPECT_NEAR(b.min.z, -1.0f, 1e-4f);
  EXPECT_NEAR(b.max.z, 1.0f, 1e-4f);
}

TEST(LoadX3d, AnInlineTakesTheFirstOfItsUrlsThatLoadsInAnyEncoding) {
  // main.x3d inlines a missing file then part.x3dv (a Box, 12); part.x3dv inlines a missing
  // .wrl then leaf.x3d (a Box moved by 4, 12) and leaf.wrl (a Box moved by 8, 12): 36.
  Folder f;
  f.write("leaf.x3d", x3d("<Transform translation='4 0 0'><Shape><Box/></Shape></Transform>\n"));
  f.write("leaf.wrl", "#VRML V2.0 utf8\nTransform { translation 8 0 0 children Shape { geometry Box { } } }\n");
  f.write("part.x3dv", "#X3D V3.3 utf8\nShape { geometry Box { } }\nInline { url [ \"gone.wrl\" \"leaf.x3d\" ] }\n"
                       "Inline { url \"leaf.wrl\" }\n");
  Diagnostics d;
  auto s = load(f.write("main.x3d", x3d("<Inline url='\"nope.x3d\" \"part.x3dv\"'/>\n")), d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 36u);
  EXPECT_FLOAT_EQ(s->bounds().max.x, 9.0f);
}

TEST(LoadX3d, GroupingAndGeometryNodesAndSidednessAsInVrml97) {
  // Collision (its proxy is not drawn), Billboard and Anchor, each around a Box: 36; an
  // ElevationGrid of 3 x 3 heights: 2 x 2 quads, 8; an Extrusion of a closed square along a
  // two-point spine: 4 side quads and two square caps, 12; a two-sided IndexedFaceSet quad
  // (solid false, clockwise): 2. 58 triangles, and the same Scene as the VRML97 text.
  Folder f;
  Diagnostics dx, dw;
  auto x = load(f.write("nodes.x3d",
                        x3d("<Collision><Shape><Box/></Shape><Shape containerField='proxy'><Sphere/></Shape></Collision>\n"
                            "<Billboard axisOfRotation='0 1 0'><Shape><Box/></Shape></Billboard>\n"
                            "<Anchor url='\"other.x3d\"' description='Door'><Shape><Box/></Shape></Anchor>\n"
                            "<Shape><ElevationGrid xDimension='3' zDimension='3' xSpacing='1' zSpacing='1' "
                            "height='0 0 0 0 1 0 0 0 0'/></Shape>\n"
                            "<Shape><Extrusion crossSection='1 1 1 -1 -1 -1 -1 1 1 1' spine='0 0 0 0 2 0'/></Shape>\n"
                            "<Shape><IndexedFaceSet solid='false' ccw='false' coordIndex='0 3 2 1 -1'>"
                            "<Coordinate point='0 0 5 1 0 5 1 1 5 0 1 5'/></IndexedFaceSet></Shape>\n")),
                dx);
  auto w = load(f.write("nodes.wrl",
                        "#VRML V2.0 utf8\n"
                        "Collision { children [ Shape { geometry Box { } } ] proxy Shape { geometry Sphere { } } }\n"
                        "Billboard { axisOfRotation 0 1 0 children [ Shape { geometry Box { } } ] }\n"
                        "Anchor { url [ \"other.x3d\" ] description \"Door\" children [ Shape { geometry Box { } } ] }\n"
                        "Shape { geometry ElevationGrid { xDimension 3 zDimension 3 xSpacing 1 zSpacing 1 "
                        "height [ 0 0 0 0 1 0 0 0 0 ] } }\n"
                        "Shape { geometry Extrusion { crossSection [ 1 1 1 -1 -1 -1 -1 1 1 1 ] spine [ 0 0 0 0 2 0 ] } }\n"
                        "Shape { geometry IndexedFaceSet { solid FALSE ccw FALSE coordIndex [ 0 3 2 1 -1 ] "
                        "coord Coordinate { point [ 0 0 5 1 0 5 1 1 5 0 1 5 ] } } }\n"),
                dw);
  ASSERT_TRUE(x) << formatDiagnostic(*dx.firstError());
  ASSERT_TRUE(w) << formatDiagnostic(*dw.firstError());
  EXPECT_EQ(dx.warningCount(), 0) << formatDiagnostic(dx.warnings()[0]);
  EXPECT_EQ(x->triangleCount(), 58u);
  EXPECT_EQ(x->positions, w->positions);
  EXPECT_EQ(x->normals, w->normals);
  EXPECT_EQ(x->one_sided, w->one_sided);
  ASSERT_EQ(x->one_sided.size(), 58u);
  EXPECT_TRUE(x->one_sided.front()) << "a Box is solid";
  EXPECT_FALSE(x->one_sided.back()) << "solid='false' is drawn from both sides";
}

TEST(LoadX3d, GzippedX3dLoads) {
  Folder f;
  const std::string text = x3d("<Shape><Box/></Shape>\n");
  for (const char* name : {"m.x3dz", "m.x3d.gz"}) {
    const std::string path = (f.dir / name).string();
    gzFile gz = gzopen(path.c_str(), "wb");
    ASSERT_NE(gz, nullptr);
    gzwrite(gz, text.data(), static_cast<unsigned>(text.size()));
    gzclose(gz);
    Diagnostics d;
    auto s = load(path, d);
    ASSERT_TRUE(s) << name << ": " << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), 12u) << name;
  }
}

TEST(LoadX3d, AUseOfADefInsideASkippedNodeIsLeftOutWithAWarningAndTheRestLoads) {
  // tests/data/constructs/use-of-def-in-skipped.*: a node no reader knows holds DEF Inner (a
  // Box shape) and DEF Look (an appearance); after it, a USE of each. Both USEs go with
  // their DEFs; the one Box shape of its own stays: 12 triangles, in all three encodings.
  for (const char* name : {"use-of-def-in-skipped.x3d", "use-of-def-in-skipped.x3dv", "use-of-def-in-skipped.wrl"}) {
    const std::string path = test::sourcePath(std::string("tests/data/constructs/") + name);
    Diagnostics d;
    auto s = load(path, d);
    ASSERT_TRUE(s) << name << ": " << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), 12u) << name;
    EXPECT_FLOAT_EQ(s->bounds().max.x, 1.0f) << name << ": the Transform's USE went";
    bool said_node = false, said_use = false;
    for (const Diagnostic& w : d.items()) {
      said_node |= w.message.find("BrepShape") != std::string::npos;
      said_use |= (w.message.find("left out the USEs") != std::string::npos && w.message.find("2 times") != std::string::npos) ||
                  w.message.find("left out 2 USEs of nodes DEF'd on or inside a node skipped here, first at line 9") !=
                      std::string::npos;  // the .wrl's pre-pass
    }
    EXPECT_TRUE(said_node) << name;
    EXPECT_TRUE(said_use) << name;
    Diagnostics strict;
    LoadOptions o;
    o.strict = true;
    EXPECT_FALSE(loadScene(path, o, strict)) << name;
  }
  // A USE of a name DEF'd nowhere is still an error.
  Folder f;
  Diagnostics d;
  EXPECT_FALSE(load(f.write("undefined.x3d", x3d("<Unknown3D><Shape DEF='A'><Box/></Shape></Unknown3D>\n"
                                                 "<Shape USE='B'/>\n")),
                    d));
}

TEST(LoadX3d, BadFilesAreOneErrorAtTheLineNamingTheElement) {
  struct Case {
    const char* file;
    int line;
    const char* words;
  } cases[] = {
      {"x3d_not_well_formed.x3d", 4, "not well-formed XML"},
      {"x3d_wrong_root.x3d", 2, "the root element is <Scene>, not <X3D>"},
      {"x3d_use_before_def.x3d", 5, "<Shape USE=\"Crate\"> names no node DEF'd before it"},
      {"x3d_use_undefined.x3d", 5, "<Shape USE=\"Pallet\">"},
      {"x3d_inline_cycle.x3d", 5, "includes itself"},
      {"x3d_sfvec3f_two_values.x3d", 5, "translation"},
      {"x3d_wrong_containerfield.x3d", 5, "<Box> cannot be the appearance of <Shape>"},
      {"x3d_billion_laughs.x3d", 3, "the DOCTYPE declares entities"},
      {"x3d_bad_number.x3d", 5, "radius"},
      {"x3d_truncated.x3dz", 0, "the compressed data is cut short"},
      {"x3d_coordindex_out_of_range.x3d", 5, "coordIndex[2] = 7 is out of range"},
      {"x3d_protoinstance_undeclared.x3d", 4, "<ProtoInstance name=\"Press\"> has no ProtoDeclare or ExternProtoDeclare before it"},
      {"x3d_bad_unit.x3d", 4, "<unit category=\"length\"> conversionFactor=\"-1000\" is not a positive number"},
      {"x3dv_wrong_header.x3dv", 1, "not an X3D classic file"},
      {"x3dv_unclosed_string.x3dv", 4, "a string opened here is not closed"},
      {"x3dv_unclosed_brace.x3dv", 3, "Transform opened here is not closed"},
      {"x3dv_unit_after_node.x3dv", 4, "UNIT statements belong in the header"},
      {"x3dv_field_without_value.x3dv", 3, "field translation has no value here"},
      {"x3dv_use_undefined.x3dv", 4, "USE Pallet names no node DEF'd before it"},
      {"x3dv_bad_unit.x3dv", 2, "the conversion factor 'km' is not a positive number"},
      {"x3dv_use_before_def.x3dv", 3, "USE Crate names no node DEF'd before it"},
      {"x3dv_unknown_containerfield.x3dv", 3, "<Box> cannot be the appearance of <Shape>"},
      {"x3d_use_inside_own_def.x3d", 5, "<Transform USE=\"Key\"> is inside the node DEF=\"Key\" itself"},
      {"x3dv_use_inside_own_def.x3dv", 3, "<Transform USE=\"Key\"> is inside the node DEF=\"Key\" itself"},
  };
  for (const Case& c : cases) {
    Diagnostics d;
    const std::string path = test::sourcePath(std::string("tests/data/bad/") + c.file);
    EXPECT_FALSE(load(path, d)) << c.file;
    ASSERT_EQ(d.errorCount(), 1) << c.file;
    EXPECT_EQ(d.firstError()->file, path);
    EXPECT_EQ(d.firstError()->line, c.line) << c.file << ": " << d.firstError()->message;
    EXPECT_NE(d.firstError()->message.find(c.words), std::string::npos) << c.file << ": " << d.firstError()->message;
  }
}

}  // namespace
}  // namespace tourgen
