// VRML97 constructs other readers load (tests/data/constructs, one construct a file): a
// Script's own interface with IS inside a PROTO, a Script field that USEs the Script
// itself, X3D DEF names VRML97 cannot read, and models of no triangles. Triangle counts
// are worked out by hand: a Box is 12 triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "../../src/scene/x3d_translate.h"  // the translation's text (test-only)
#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

std::string construct(const std::string& name) { return test::sourcePath("tests/data/constructs/" + name); }

std::optional<Scene> load(const std::string& path, Diagnostics& d, bool strict = false) {
  LoadOptions o;
  o.strict = strict;
  return loadScene(path, o, d);
}

/// The warnings of `d` whose message holds `words`.
int warningsSaying(const Diagnostics& d, const std::string& words) {
  const auto w = d.warnings();
  return static_cast<int>(std::count_if(w.begin(), w.end(), [&](const Diagnostic& x) {
    return x.message.find(words) != std::string::npos;
  }));
}

/// Coin says this of every VRML97 Script with a url (it runs no scripts); tourgen reads
/// Scripts and does not run them, in every format, and says nothing of it.
const char* const kNoScriptEngine = "No script language evaluation engine available";

std::string errorOf(const Diagnostics& d) { return d.firstError() ? formatDiagnostic(*d.firstError()) : ""; }

TEST(ConstructsVrml, ScriptInterfaceConnectedByIsInsideAProtoIsNoIgnoredField) {
  // eventIn, eventOut and field ... IS ... on the Script of a PROTO body: the Script's own
  // declarations, stepped over by the lenient pass. The Box: 12.
  Diagnostics d;
  const auto s = load(construct("script-is-in-proto.wrl"), d);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_EQ(warningsSaying(d, "ignored field"), 0);
  EXPECT_EQ(warningsSaying(d, "has no such field"), 0);
  EXPECT_EQ(d.warningCount(), 0) << formatDiagnostic(d.items().front());
  EXPECT_EQ(warningsSaying(d, kNoScriptEngine), 0);
  Diagnostics strict;
  EXPECT_TRUE(load(construct("script-is-in-proto.wrl"), strict, true)) << errorOf(strict);
  // Without a url the same Script has nothing to warn of: --strict takes it.
  const test::ScratchDir dir("script_is");
  const std::string quiet = dir.write(
      "p.wrl", "#VRML V2.0 utf8\n"
               "PROTO P [ eventIn SFFloat set_fraction eventOut SFBool done field SFNode target NULL ] {\n"
               "  Group { children [ Shape { geometry Box { } }\n"
               "    Script { eventIn SFFloat set_fraction IS set_fraction eventOut SFBool done IS done\n"
               "             field SFNode target IS target exposedField SFFloat f 1 directOutput TRUE } ] }\n"
               "}\n"
               "P { } P { }\n");
  Diagnostics q;
  const auto t = load(quiet, q, true);
  ASSERT_TRUE(t) << errorOf(q);
  EXPECT_EQ(t->triangleCount(), 24u);
  EXPECT_EQ(q.warningCount(), 0);
}

TEST(ConstructsVrml, AnUnknownFieldOnAScriptOrBesideItIsStillWarned) {
  // The boundary: `bogus 3` is no field of Script, `frob 2` none of Box (12 triangles).
  const test::ScratchDir dir("script_bogus");
  const std::string path = dir.write(
      "p.wrl", "#VRML V2.0 utf8\n"
               "PROTO P [ eventIn SFFloat set_fraction ] {\n"
               "  Group { children [ Shape { geometry Box { frob 2 } }\n"
               "    Script { eventIn SFFloat set_fraction IS set_fraction\n"
               "             bogus 3 } ] }\n"
               "}\n"
               "P { }\n");
  Diagnostics d;
  const auto s = load(path, d);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  ASSERT_EQ(d.warningCount(), 2);
  EXPECT_EQ(d.warnings()[0].line, 3);
  EXPECT_EQ(d.warnings()[0].message, "ignored field frob on Box once, first at line 3 (Box has no such field)");
  EXPECT_EQ(d.warnings()[1].line, 5);
  EXPECT_EQ(d.warnings()[1].message, "ignored field bogus on Script once, first at line 5 (Script has no such field)");
  Diagnostics strict;
  EXPECT_FALSE(load(path, strict, true));
  EXPECT_EQ(strict.firstError()->line, 3);
  EXPECT_NE(strict.firstError()->message.find("--strict"), std::string::npos);
}

TEST(ConstructsVrml, AScriptFieldThatUsesTheScriptItselfIsAReferenceNotACycle) {
  // VRML97 (an SFNode naming the Script, another naming the Group around it), classic and
  // XML X3D (which skip Scripts): the Box, 12 triangles, and no error.
  for (const char* file : {"script-uses-itself.wrl", "script-uses-itself.x3dv", "script-uses-itself.x3d"}) {
    SCOPED_TRACE(file);
    Diagnostics d;
    const auto s = load(construct(file), d);
    ASSERT_TRUE(s) << errorOf(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    EXPECT_EQ(d.warningCount(), 0) << file;
    Diagnostics strict;
    EXPECT_TRUE(load(construct(file), strict, true)) << file << ": " << errorOf(strict);
  }
  for (const char* file : {"script-uses-itself.x3dv", "script-uses-itself.x3d"}) {
    Diagnostics d;
    EXPECT_TRUE(load(construct(file), d, true)) << file << ": " << errorOf(d);
  }
  // An MFNode field's list of such references (Castle refuses this one; Coin reads it), and
  // no url, so nothing to warn of: --strict takes it. Two Boxes: 24.
  const test::ScratchDir dir("script_self");
  const std::string list = dir.write(
      "l.wrl", "#VRML V2.0 utf8\n"
               "DEF Root Transform { children [ Shape { geometry Box { } }\n"
               "  DEF Loader Script { field MFNode both [ USE Loader, USE Root ] field SFNode me USE Loader } ] }\n"
               "Transform { translation 5 0 0 children USE Root }\n");
  Diagnostics d;
  const auto s = load(list, d, true);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 24u);
}

TEST(ConstructsVrml, AUseInsideItsOwnDefThroughAGroupIsStillACycle) {
  // The boundary: a child (also one inside a node a Script field holds, and in classic X3D)
  // is no reference; each file is one error at the USE's line.
  const test::ScratchDir dir("script_cycle");
  struct Case {
    const char* name;
    const char* text;
    int line;
  };
  const Case cases[] = {
      {"group.wrl", "#VRML V2.0 utf8\nDEF G Group { children [ Shape { geometry Box { } }\n  Group { children USE G } ] }\n", 3},
      {"in_script.wrl",
       "#VRML V2.0 utf8\nDEF G Group { children [ Shape { geometry Box { } }\n"
       "  Script { field SFNode n Group { children [ USE G ] } } ] }\n",
       3},
      {"event.wrl",  // an eventOut has no value: the USE after it is a child of the Group
       "#VRML V2.0 utf8\nDEF G Group { children [ Script { eventOut SFNode n }\n  USE G ] }\n", 3},
      {"group.x3dv", "#X3D V3.3 utf8\nPROFILE Interchange\nDEF G Group { children [ Shape { geometry Box { } }\n"
                     "  Group { children USE G } ] }\n", 4},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Diagnostics d;
    EXPECT_FALSE(load(dir.write(c.name, c.text), d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, c.line) << errorOf(d);
    EXPECT_NE(d.firstError()->message.find("cannot contain itself"), std::string::npos) << errorOf(d);
  }
}

TEST(ConstructsVrml, X3dDefNamesVrml97CannotReadAreRenamedInTheTranslationAndKeptAsObjectNames) {
  // "Crate.001" and "1st", each DEF'd and USE'd, beside a "Crate_001" of the file's own:
  // 6 Boxes, 72 triangles, in XML and classic; the objects keep the X3D names.
  for (const char* file : {"def-name-not-vrml97.x3d", "def-name-not-vrml97.x3dv"}) {
    SCOPED_TRACE(file);
    Diagnostics d;
    const auto s = load(construct(file), d, true);  // no warning: --strict takes it
    ASSERT_TRUE(s) << errorOf(d);
    EXPECT_EQ(s->triangleCount(), 72u);
    std::multiset<std::string> names;
    for (const SceneObject& o : s->objects) names.insert(o.name);
    EXPECT_EQ(names, (std::multiset<std::string>{"1st", "1st", "Crate.001", "Crate.001", "Crate_001", "Crate_001"}));
    const Bounds3f b = s->bounds();
    EXPECT_FLOAT_EQ(b.max.x, 7.0f);  // the third Box at x = 6
    EXPECT_FLOAT_EQ(b.max.y, 4.0f);  // the USEs one row up
  }
}

TEST(ConstructsVrml, TheTranslationWritesEachNameVrml97LacksOneWayAndKeepsTheOthers) {
  // The VRML97 text: "Crate.001" is "Crate_001_2" at its DEF and USE ("Crate_001" is a
  // name of the file's own), "1st" is "_1st", and names VRML97 reads ("a-b", "a:b",
  // "Crate_001") stay as they are.
  const std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Interchange\" version=\"3.3\"><Scene>\n"
      "<Transform DEF=\"Crate.001\"><Shape DEF=\"a-b\"><Box/></Shape></Transform>\n"
      "<Transform DEF=\"Crate_001\"><Shape DEF=\"a:b\"><Box/></Shape></Transform>\n"
      "<Transform DEF=\"1st\"><Transform USE=\"Crate.001\"/><Shape USE=\"a-b\"/></Transform>\n"
      "<Transform USE=\"1st\"/>\n</Scene></X3D>\n";
  X3dTranslation out;
  Diagnostics d;
  ASSERT_TRUE(translateX3dXml(xml, "names.x3d", nullptr, 100, out, d)) << errorOf(d);
  for (const char* written : {"DEF Crate_001_2 Transform", "DEF Crate_001 Transform", "DEF _1st Transform",
                              "DEF a-b Shape", "DEF a:b Shape", "USE Crate_001_2", "USE a-b", "USE _1st"})
    EXPECT_NE(out.vrml.find(written), std::string::npos) << written << "\n" << out.vrml;
  EXPECT_EQ(out.vrml.find("Crate.001"), std::string::npos) << out.vrml;
  EXPECT_EQ(out.names.renamed(), (std::map<std::string, std::string>{{"Crate_001_2", "Crate.001"}, {"_1st", "1st"}}));
}

TEST(ConstructsVrml, X3dDefNamesAreRenamedInsidePrototypesAndOnTheirInstancesToo) {
  // A name with a blank in a ProtoBody (DEF'd and USE'd there: 2 Boxes an instance, each
  // an object named so), names with a '-' first, a quote and braces, and an empty one on
  // ProtoInstances (Coin would refuse each): 3 instances and 2 USEs of them, 5 x 24
  // triangles; and 5 Boxes more (60) named "a-b", "é.1", "a:b", "é" (Coin would make it
  // "__": renamed too) and "" (no name really: written "_", and the object keeps that).
  const test::ScratchDir dir("x3d_names");
  const std::string path = dir.write(
      "p.x3d",
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Immersive\" version=\"3.3\"><Scene>\n"
      "<ProtoDeclare name=\"Pair\"><ProtoBody><Group>\n"
      "  <Shape DEF=\"a b\"><Box/></Shape><Transform translation=\"2 0 0\"><Shape USE=\"a b\"/></Transform>\n"
      "</Group></ProtoBody></ProtoDeclare>\n"
      "<ProtoInstance name=\"Pair\" DEF=\"-a\"/>\n"
      "<Transform translation=\"0 5 0\"><ProtoInstance name=\"Pair\" DEF=\"q'{x}\"/></Transform>\n"
      "<Transform translation=\"0 10 0\"><ProtoInstance name=\"Pair\" DEF=\"\"/></Transform>\n"
      "<Transform translation=\"0 15 0\"><ProtoInstance USE=\"-a\"/></Transform>\n"
      "<Transform translation=\"0 20 0\"><ProtoInstance USE=\"q'{x}\"/></Transform>\n"
      "<Transform DEF=\"a-b\" translation=\"0 25 0\"><Shape><Box/></Shape></Transform>\n"
      "<Transform translation=\"0 30 0\"><Shape DEF=\"é.1\"><Box/></Shape></Transform>\n"
      "<Transform DEF=\"a:b\" translation=\"0 35 0\"><Shape><Box/></Shape></Transform>\n"
      "<Transform translation=\"0 40 0\"><Shape DEF=\"é\"><Box/></Shape></Transform>\n"
      "<Transform translation=\"0 45 0\"><Shape DEF=\"\"><Box/></Shape></Transform>\n"
      "</Scene></X3D>\n");
  Diagnostics d;
  const auto s = load(path, d, true);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 5u * 24u + 5u * 12u);
  std::multiset<std::string> names;
  for (const SceneObject& o : s->objects) names.insert(o.name);
  std::multiset<std::string> expected{"a-b", "é.1", "a:b", "é", "_"};
  for (int k = 0; k < 10; ++k) expected.insert("a b");
  EXPECT_EQ(names, expected);
}

TEST(ConstructsVrml, AChildInAFieldItsParentHasInNoX3dVersionIsLeftOutWithAWarning) {
  // Castle's Appearance receiveShadows (a SpotLight, DEF'd beside the Shape and USE'd there
  // in classic X3D; given there in XML): left out, once, the rest kept: the Box, 12; the
  // classic file keeps its light. --strict refuses at the line of the field.
  struct Case {
    const char* file;
    int line;
    std::size_t lights;
  };
  for (const Case& c : {Case{"containerfield-unknown.x3dv", 8, 1}, Case{"containerfield-unknown.x3d", 7, 0}}) {
    SCOPED_TRACE(c.file);
    Diagnostics d;
    const auto s = load(construct(c.file), d);
    ASSERT_TRUE(s) << errorOf(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    EXPECT_EQ(s->lights.size(), c.lights);
    ASSERT_EQ(d.warningCount(), 1);
    EXPECT_EQ(d.warnings()[0].line, c.line);
    EXPECT_EQ(d.warnings()[0].message,
              "left out <SpotLight> with containerField=\"receiveShadows\": <Appearance> has no field \"receiveShadows\" "
              "(an extension or a misspelling) (once, first at line " + std::to_string(c.line) + ")");
    Diagnostics strict;
    EXPECT_FALSE(load(construct(c.file), strict, true));
    ASSERT_TRUE(strict.firstError());
    EXPECT_EQ(strict.firstError()->line, c.line);
  }
  // A misspelt containerField on a Shape's Box: that Box left out, the other Shape's kept.
  Diagnostics d;
  const std::string typo = test::sourcePath("tests/data/x3d_unknown_containerfield.x3d");
  const auto s = load(typo, d);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  ASSERT_EQ(d.warningCount(), 1);
  EXPECT_EQ(d.warnings()[0].line, 5);
  EXPECT_EQ(warningsSaying(d, "containerField=\"shapeOfThings\": <Shape> has no field \"shapeOfThings\""), 1);
  Diagnostics strict;
  EXPECT_FALSE(load(typo, strict, true));
  // The boundary: a node field of the wrong kind (a Box as a Shape's appearance) and a
  // field that holds no nodes are still refused, with one error.
  const test::ScratchDir dir("containerfield");
  const std::string head = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Interchange\" version=\"3.3\"><Scene>\n";
  for (const auto& [text, words] : std::vector<std::pair<std::string, std::string>>{
           {"<Shape><Box containerField='appearance'/></Shape>", "<Box> cannot be the appearance of <Shape>"},
           {"<Transform><Shape containerField='translation'><Box/></Shape></Transform>",
            "containerField=\"translation\" is not a node field of Transform"}}) {
    Diagnostics e;
    EXPECT_FALSE(load(dir.write("w.x3d", head + text + "\n</Scene></X3D>\n"), e)) << text;
    ASSERT_EQ(e.errorCount(), 1) << text;
    EXPECT_EQ(e.firstError()->line, 3);
    EXPECT_NE(e.firstError()->message.find(words), std::string::npos) << errorOf(e);
  }
}

/// The line of the one warning of `d` whose message holds `words` (0 when none, -1 when several).
int lineOfWarning(const Diagnostics& d, const std::string& words) {
  int line = 0;
  for (const Diagnostic& w : d.warnings())
    if (w.message.find(words) != std::string::npos) line = line == 0 ? w.line : -1;
  return line;
}

TEST(ConstructsVrml, ANodeThatIsNoChildNodeInAGroupsChildrenIsLeftOutWithAWarning) {
  // X3D XML: a Material and a Box (their default fields, which a Transform lacks) and an
  // Appearance given containerField="children", beside a Shape with a Box: the Shape's 12
  // triangles only, three warnings at their lines; --strict refuses at the first.
  Diagnostics d;
  const auto s = load(construct("non-child-in-children.x3d"), d);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_EQ(d.warningCount(), 3);
  EXPECT_EQ(lineOfWarning(d, "left out <Material>: its default field \"material\" is no field of <Transform>"), 5);
  EXPECT_EQ(lineOfWarning(d, "left out <Box>: its default field \"geometry\" is no field of <Transform>"), 7);
  EXPECT_EQ(lineOfWarning(d, "left out <Appearance> in the children of <Transform>: it is not a child node"), 8);
  Diagnostics strict;
  EXPECT_FALSE(load(construct("non-child-in-children.x3d"), strict, true));
  ASSERT_TRUE(strict.firstError());
  EXPECT_EQ(strict.firstError()->line, 5);
  // VRML97: Coin would keep both, and draw the Box (24 triangles); left out as in X3D.
  Diagnostics v;
  const auto w = load(construct("non-child-in-children.wrl"), v);
  ASSERT_TRUE(w) << errorOf(v);
  EXPECT_EQ(w->triangleCount(), 12u);
  EXPECT_EQ(v.warningCount(), 2);
  EXPECT_EQ(lineOfWarning(v, "left out 1 Material node in a grouping node's children, first at line 5"), 5);
  EXPECT_EQ(lineOfWarning(v, "left out 1 Box node in a grouping node's children, first at line 7"), 7);
  Diagnostics vs;
  EXPECT_FALSE(load(construct("non-child-in-children.wrl"), vs, true));
  // The boundary: the same nodes in their own fields, a child node in a Switch's choice and
  // an Inventor node (Coin's extension) in children, and a DEF'd Material USE'd in its
  // Shape's Appearance after a left-out copy: two Boxes and a Cube, 36; the USE of the
  // left-out DEF is left out too, said.
  const test::ScratchDir dir("non_child");
  Diagnostics b;
  const auto t = load(dir.write("b.wrl", "#VRML V2.0 utf8\n"
                                         "Transform { children [ Shape { appearance Appearance { material Material { } } "
                                         "geometry Box { } } ] }\n"
                                         "Switch { whichChoice 0 choice [ Shape { geometry Box { } } ] }\n"
                                         "Group { children [ Cube { } DEF M Material { } ] }\n"
                                         "Shape { appearance Appearance { material USE M } }\n"),
                      b);
  ASSERT_TRUE(t) << errorOf(b);
  EXPECT_EQ(t->triangleCount(), 36u);
  EXPECT_EQ(lineOfWarning(b, "left out 1 Material node in a grouping node's children"), 4);
  EXPECT_EQ(lineOfWarning(b, "left out 1 USE"), 5);
  EXPECT_EQ(b.warningCount(), 2);
}

TEST(ConstructsVrml, AnExternprotoWhoseUrnNamesABuiltInNodeIsThatNode) {
  // A Transform (past a URL that is no file) and a Box by URN, with their fields: a
  // 2 x 4 x 6 Box at x = 5 and a default one, 24 triangles, no warning.
  Diagnostics d;
  const auto s = load(construct("extern-proto-built-in-urn.wrl"), d, true);
  ASSERT_TRUE(s) << errorOf(d);
  EXPECT_EQ(s->triangleCount(), 24u);
  const Bounds3f b = s->bounds();
  EXPECT_FLOAT_EQ(b.min.x, -1.0f);
  EXPECT_FLOAT_EQ(b.max.x, 6.0f);
  EXPECT_FLOAT_EQ(b.min.y, -2.0f);
  EXPECT_FLOAT_EQ(b.max.z, 3.0f);
  EXPECT_EQ(d.warningCount(), 0);
  // The boundary: a URN of a node type no reader knows is no file here (its instance left
  // out, said), and a declared field the built-in node has not is ignored, said: the Box, 12.
  const test::ScratchDir dir("urn");
  Diagnostics e;
  const auto t = load(dir.write("u.wrl", "#VRML V2.0 utf8\n"
                                         "EXTERNPROTO Frob [ field SFFloat f ] \"urn:web3d:vrml97:node:Frobnicator\"\n"
                                         "EXTERNPROTO Crate [ field SFVec3f size field SFFloat heft ] \"urn:web3d:vrml97:node:Box\"\n"
                                         "Frob { f 1 }\n"
                                         "Shape { geometry Crate { heft 3 } }\n"),
                      e);
  ASSERT_TRUE(t) << errorOf(e);
  EXPECT_EQ(t->triangleCount(), 12u);
  EXPECT_EQ(lineOfWarning(e, "EXTERNPROTO Frob at line 2: none of its URLs names a file here; skipped 1 instance"), 2);
  EXPECT_EQ(lineOfWarning(e, "ignored field heft on Box"), 3);
  EXPECT_EQ(lineOfWarning(e, "ignored field heft on Crate"), 5);
  EXPECT_EQ(e.warningCount(), 3);
}

TEST(ConstructsVrml, AValidFileOfNoTrianglesIsRefusedUnlessTheLoadAllowsAnEmptyScene) {
  // A PROTO never instantiated (VRML97), a Background (X3D XML), lines and points (classic
  // X3D). By default: one error, as before. allow_empty (inspect): an empty scene and a
  // warning; --strict makes that warning the error again.
  const std::string refuse = "the model has no triangles (nothing with a surface to walk around or render)";
  for (const char* file : {"empty-scene-proto-only.wrl", "empty-scene-background.x3d", "empty-scene-lines-points.x3dv"}) {
    SCOPED_TRACE(file);
    Diagnostics d;
    EXPECT_FALSE(load(construct(file), d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->message.rfind("the model has no triangles (", 0), 0u) << errorOf(d);
    LoadOptions o;
    o.allow_empty = true;
    Diagnostics e;
    const auto s = loadScene(construct(file), o, e);
    ASSERT_TRUE(s) << errorOf(e);
    EXPECT_EQ(s->triangleCount(), 0u);
    EXPECT_TRUE(s->bounds().empty());
    ASSERT_GE(e.warningCount(), 1);
    EXPECT_EQ(e.warnings().back().message, refuse + "; plan, render and run refuse it");
    o.strict = true;
    Diagnostics strict;
    EXPECT_FALSE(loadScene(construct(file), o, strict));
    EXPECT_EQ(strict.errorCount(), 1);
  }
  Diagnostics bg;
  LoadOptions o;
  o.allow_empty = true;
  const auto s = loadScene(construct("empty-scene-background.x3d"), o, bg);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->has_background);
  EXPECT_EQ(s->viewpoints.size(), 1u);
  EXPECT_EQ(bg.warningCount(), 1);
  // A file that is broken stays an error with allow_empty.
  const test::ScratchDir dir("empty_broken");
  Diagnostics b;
  EXPECT_FALSE(loadScene(dir.write("b.wrl", "#VRML V2.0 utf8\nPROTO Crate [ ] { Shape { geometry Box { }\n"), o, b));
  EXPECT_EQ(b.errorCount(), 1);
}

}  // namespace
}  // namespace tourgen
