// The lenient pre-pass (issue 17): what Coin cannot parse but a VRML browser skips is
// left out with one warning per kind (its count and first line), and --strict refuses it
// at that line. The fixtures in tests/data/lenient say in their comments what remains;
// the triangle counts here are worked out by hand (a Box or Cube is 12 triangles).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

struct Expected {
  int line;
  std::string message;
};

struct Fixture {
  const char* file;
  std::size_t triangles;
  int skipped_geometry;
  std::vector<Expected> warnings;  // in order
};

const Fixture kFixtures[] = {
    {"unknown_node.wrl", 12, 0, {{5, "skipped 1 Frobnicator node, first at line 5 (a node type the VRML reader does not know)"}}},
    {"unknown_fields.wrl", 24, 0,
     {{4, "ignored field direction on Viewpoint once, first at line 4 (Viewpoint has no such field)"},
      {7, "ignored field mirror on Material 2 times, first at line 7 (Material has no such field)"},
      {7, "ignored field reflSpecular on Material once, first at line 7 (Material has no such field)"},
      {8, "ignored field alphaChannel on ImageTexture once, first at line 8 (ImageTexture has no such field)"}}},
    {"vendor_nodes.wrl", 12, 1,
     {{4, "skipped 1 KambiNavigationInfo node, first at line 4 (a node type the VRML reader does not know)"},
      {5, "skipped 1 InlineLoadControl node, first at line 5 (a node type the VRML reader does not know)"},
      {9, "skipped 1 ColorSetInterpolator node, first at line 9 (a node type the VRML reader does not know)"},
      {10, "left out 1 USE of nodes DEF'd on or inside a node skipped here, first at line 10"},
      {12, "skipped 1 NurbsPatchSurface geometry node, first at line 12: a node type the VRML reader does not "
           "know, so the model lacks its triangles"}}},
    {"vrml1_nodes.wrl", 12, 0,
     {{5, "skipped 1 NavigationInfo node, first at line 5 (a node type the VRML reader does not know)"},
      {6, "skipped 1 Background node, first at line 6 (a node type the VRML reader does not know)"},
      {7, "skipped 1 Fog node, first at line 7 (a node type the VRML reader does not know)"},
      {8, "texture \"no_such_image.png\" not found; the model is drawn without it"}}},
    {"prototypes.wrl", 24, 0,
     {{7, "ignored field reflSpecular on Material once, first at line 7 (Material has no such field)"},
      {11, "EXTERNPROTO Robot at line 11: none of its URLs names a file here; skipped 1 instance of it"},
      {12, "ignored field tonnage on Press once, first at line 12 (Press has no such field)"}}},
    {"x3d_fields.x3d", 24, 1,
     {{7, "ignored field traslation on Transform once, first at line 7 (not an X3D field of Transform)"},
      {8, "ignored field castShadows on Shape 2 times, first at line 8 (not an X3D field of Shape)"},
      {11, "skipped 1 <NurbsPatchSurface> geometry node, first at line 11: the X3D front end does not read this node "
           "type, so the model lacks its triangles"}}},
};

std::string fixturePath(const char* file) { return test::sourcePath(std::string("tests/data/lenient/") + file); }

/// The fixtures' options: tests/data as the asset root (unknown_fields.wrl's texture is
/// ../good/checker.png, outside its own folder).
LoadOptions fixtureOptions() {
  LoadOptions o;
  o.asset_root = test::sourcePath("tests/data");
  return o;
}

TEST(Lenient, EachConstructIsLeftOutWithOneWarningPerKindAndWhatRemainsLoads) {
  for (const Fixture& f : kFixtures) {
    SCOPED_TRACE(f.file);
    Diagnostics d;
    auto s = loadScene(fixturePath(f.file), fixtureOptions(), d);
    ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), f.triangles);
    EXPECT_EQ(s->skipped_geometry_nodes, f.skipped_geometry);
    std::vector<Diagnostic> got = d.warnings();
    // The texture warning comes from Coin's parse, before the pre-pass's (which follow it).
    std::stable_sort(got.begin(), got.end(), [](const Diagnostic& a, const Diagnostic& b) { return a.line < b.line; });
    ASSERT_EQ(got.size(), f.warnings.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].line, f.warnings[i].line) << got[i].message;
      EXPECT_EQ(got[i].message, f.warnings[i].message);
    }
  }
}

TEST(Lenient, StrictRefusesEachFixtureAtItsFirstWarningsLine) {
  for (const Fixture& f : kFixtures) {
    SCOPED_TRACE(f.file);
    Diagnostics lenient;
    ASSERT_TRUE(loadScene(fixturePath(f.file), fixtureOptions(), lenient));
    const Diagnostic first = lenient.warnings().front();
    LoadOptions strict = fixtureOptions();
    strict.strict = true;
    Diagnostics d;
    EXPECT_FALSE(loadScene(fixturePath(f.file), strict, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.warningCount(), 0);
    EXPECT_EQ(d.firstError()->line, first.line);
    EXPECT_EQ(d.firstError()->message.rfind(first.message, 0), 0u) << d.firstError()->message;
    EXPECT_NE(d.firstError()->message.find("--strict"), std::string::npos);
  }
  // A model without warnings loads under --strict too.
  LoadOptions strict;
  strict.strict = true;
  Diagnostics d;
  EXPECT_TRUE(loadScene(test::sourcePath("tests/data/good/one_box.wrl"), strict, d));
}

TEST(Lenient, TrulyBrokenFilesStayErrors) {
  // Syntax errors, undefined USE, an Inline cycle, indices out of range, no geometry at all.
  for (const char* bad : {"truncated.wrl", "undefined_use.wrl", "self_inline.wrl", "faceset_negative_index.wrl",
                          "zero_triangles.wrl", "missing_externproto.wrl"}) {
    SCOPED_TRACE(bad);
    Diagnostics d;
    EXPECT_FALSE(loadScene(test::sourcePath(std::string("tests/data/bad/") + bad), {}, d));
    EXPECT_EQ(d.errorCount(), 1);
  }
}

TEST(Lenient, UnknownNodesAndFieldsInsertedIntoTheDemoFactoryNeverChangeItsTriangles) {
  // 12 variants (fixed seed): 40 insertions each, at random places that take them: an
  // unknown field (a number run, a list, an enum word, a string, a node value) right after
  // the '{' of a node, or an unknown node (with fields and a subtree of known nodes) right
  // after a "children [". Every variant loads with the factory's triangles.
  std::ifstream in(test::sourcePath("models/factory.wrl"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Diagnostics d0;
  const auto original = loadScene(test::sourcePath("models/factory.wrl"), {}, d0);
  ASSERT_TRUE(original);
  // Where a field can go: after "Shape {", "Transform {", "Material {", ... (node bodies).
  std::vector<std::size_t> bodies, lists;
  for (const char* node : {"Transform {", "Shape {", "Material {", "Appearance {", "Group {", "IndexedFaceSet {", "Box {"})
    for (std::size_t at = text.find(node); at != std::string::npos; at = text.find(node, at + 1))
      bodies.push_back(at + std::string(node).size());
  for (std::size_t at = text.find("children ["); at != std::string::npos; at = text.find("children [", at + 1))
    lists.push_back(at + 10);
  ASSERT_GT(bodies.size(), 100u);
  ASSERT_GT(lists.size(), 10u);
  const char* fields[] = {" zzGlow 0.5 1 -2e3 ", " vendorColours [ 1 0 0, 0 1 0 ] ", " alphaMode BLEND ",
                          " exporterNote \"made by { a tool } [ ]\" ", " lodHint TRUE ",
                          " shadowCaster Shape { geometry Box { } } ", " extraNodes [ Group { } Sphere { } ] "};
  const char* nodes[] = {" KambiOctreeProperties { maxDepth 10 } ",
                         " DEF Vendor_1 VendorLight { intensity 2 children [ Shape { geometry Box { size 9 9 9 } } ] } ",
                         " MachineState { state \"running\" temperatures [ 20 21 ] } "};
  std::mt19937 rng(20261217);
  for (int variant = 0; variant < 12; ++variant) {
    SCOPED_TRACE("variant " + std::to_string(variant));
    std::vector<std::pair<std::size_t, std::string>> inserts;
    for (int k = 0; k < 40; ++k) {
      if (rng() % 3 == 0) inserts.push_back({lists[rng() % lists.size()], nodes[rng() % std::size(nodes)]});
      else inserts.push_back({bodies[rng() % bodies.size()], fields[rng() % std::size(fields)]});
    }
    std::sort(inserts.begin(), inserts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string changed = text;
    for (const auto& [at, what] : inserts) changed.insert(at, what);
    const test::ScratchDir dir("lenient_factory");
    Diagnostics d;
    auto s = loadScene(dir.write("factory.wrl", changed), {}, d);
    ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), original->triangleCount());
    EXPECT_EQ(s->positions, original->positions);
    EXPECT_GT(d.warningCount(), 0);
  }
}

}  // namespace
}  // namespace tourgen
