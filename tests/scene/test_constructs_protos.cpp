// The X3D front end's prototypes and Script interfaces, one construct a file
// (tests/data/constructs): a Script's or shader's own fields with IS, X3D's field types in
// a prototype's interface, IS and fieldValue of fields that are not there, PROTOs declared
// inside a node (known to the end of the file or body; their defaults' USEs), and
// instances of external prototypes placed by their body's first node.
// Triangle counts are worked out by hand: a Box is 12 triangles; a Sphere's count is
// measured once from a Sphere-only control file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

namespace fs = std::filesystem;

std::string construct(const std::string& name) { return test::sourcePath("tests/data/constructs/" + name); }

std::optional<Scene> load(const std::string& path, Diagnostics& d) { return loadScene(path, {}, d); }

/// The warnings of `d`, one a line, for a failure's message.
std::string said(const Diagnostics& d) {
  std::string o;
  for (const Diagnostic& w : d.items()) o += formatDiagnostic(w) + "\n";
  return o;
}

/// True when a warning at `line` says `words`.
bool warns(const Diagnostics& d, int line, const std::string& words) {
  for (const Diagnostic& w : d.warnings())
    if (w.line == line && w.message.find(words) != std::string::npos) return true;
  return false;
}

/// True when --strict refuses `path` (its first warning as the error).
bool strictRefuses(const std::string& path) {
  LoadOptions strict;
  strict.strict = true;
  Diagnostics d;
  return !loadScene(path, strict, d) && d.errorCount() == 1;
}

bool hasDiffuse(const Scene& s, float r, float g, float b) {
  for (const Material& m : s.materials)
    if (m.diffuse.x == r && m.diffuse.y == g && m.diffuse.z == b) return true;
  return false;
}

TEST(ConstructsProtos, AScriptsOwnFieldsWithIsInsideAPrototypeLoadInBothEncodings) {
  // Each of the two instances: a Box (12) beside the Script, which draws nothing.
  for (const char* file : {"script-is-in-proto.x3dv", "script-is-in-proto.x3d"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 24u) << file;
    EXPECT_FLOAT_EQ(s->bounds().max.x, 5.0f) << file;  // the second instance moved by 4
    EXPECT_EQ(d.warningCount(), 0) << file << ": " << said(d);
    LoadOptions strict;
    strict.strict = true;
    Diagnostics ds;
    EXPECT_TRUE(loadScene(construct(file), strict, ds)) << file << ": nothing needed a warning";
  }
}

TEST(ConstructsProtos, AShadersOwnFieldsWithIsInsideAPrototypeLoadAndTheShaderIsSkippedAsBefore) {
  Diagnostics d;
  auto s = load(construct("shader-is-in-proto.x3dv"), d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_TRUE(warns(d, 9, "skipped 1 <ComposedShader> node")) << said(d);
  EXPECT_TRUE(strictRefuses(construct("shader-is-in-proto.x3dv")));
}

TEST(ConstructsProtos, ClassicFieldDeclarationsBecomeFieldElementsWithTheirIs) {
  // The XML the classic reader writes for a Script is the XML encoding's: read through a
  // Script whose IS names a prototype field the interface does not have, no error either
  // way (the Script is left out), and a value-less field before a value-bearing one.
  test::ScratchDir dir("protos");
  Diagnostics d;
  auto s = load(dir.write("s.x3dv", "#X3D V3.3 utf8\nPROTO P [ inputOnly SFTime go ] {\n"
                                    " Group { children [ Shape { geometry Box { } }\n"
                                    "  Script { outputOnly SFBool done inputOnly SFTime go IS go\n"
                                    "           initializeOnly MFNode kids [ Shape { geometry Box { } } ] } ] } }\n"
                                    "P { }\n"),
                d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);  // the Script's MFNode field is the Script's, not drawn
  EXPECT_EQ(d.warningCount(), 0) << said(d);
  // An IS without the prototype field it names: refused at its line.
  Diagnostics bad;
  EXPECT_FALSE(load(dir.write("b.x3dv", "#X3D V3.3 utf8\nPROTO P [ ] {\n Script { inputOnly SFTime go IS }\n}\n"), bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_EQ(bad.firstError()->line, 3) << formatDiagnostic(*bad.firstError());
  EXPECT_NE(bad.firstError()->message.find("a prototype field is missing after 'IS'"), std::string::npos)
      << bad.firstError()->message;
}

TEST(ConstructsProtos, X3dFieldTypesAreCarriedAsCoinReadsThemOrLeftOutWithTheirIsAndFieldValues) {
  // A triangle whose RGBA colours (alpha dropped) come from the instance through IS, and
  // an inner prototype's Box (12) whose 3x3 matrix field is left out: 13 triangles.
  for (const char* file : {"proto-x3d-field-types.x3d", "proto-x3d-field-types.x3dv"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 13u) << file;
    EXPECT_TRUE(hasDiffuse(*s, 0, 0, 1)) << file << ": the instance's MFColorRGBA, through IS, as RGB";
    EXPECT_FALSE(hasDiffuse(*s, 1, 0, 0)) << file << ": not the declaration's default";
    const bool xml = std::string(file).back() == 'd';
    const int inner = xml ? 7 : 5, m3d = xml ? 18 : 15, is = xml ? 36 : 34, value = 42;
    EXPECT_TRUE(warns(d, inner, "a prototype field of type SFMatrix3f (X3D's; neither VRML97 nor Coin has it) is left out"))
        << file << ": " << said(d);
    EXPECT_TRUE(warns(d, inner, "2 times")) << file << ": Inner's and Panel's";
    EXPECT_TRUE(warns(d, m3d, "type SFMatrix3d")) << file << ": " << said(d);
    EXPECT_TRUE(warns(d, is, "an <IS> connects a prototype field that was left out")) << file << ": " << said(d);
    if (xml) {
      EXPECT_TRUE(warns(d, value, "a <fieldValue> of a prototype field that was left out")) << said(d);
    }
    // Six warnings: the four 3x3 matrix types, the IS and the fieldValue left out; none for
    // the types Coin reads.
    EXPECT_EQ(d.warningCount(), 6) << file << ": " << said(d);
    EXPECT_TRUE(strictRefuses(construct(file))) << file;
  }
}

TEST(ConstructsProtos, X3dFieldTypesThatCoinReadsNeedNoWarning) {
  // MFBool, SFVec4f/d, MFVec4f/d, SFMatrix4f/d, MFMatrix4f/d and RGBA: carried, silently.
  test::ScratchDir dir("protos");
  std::string fields;
  for (const char* f : {"MFBool' name='a' value='true false", "SFVec4f' name='b' value='1 2 3 4",
                        "MFVec4d' name='c' value='1 2 3 4", "SFMatrix4d' name='d' value='1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1",
                        "MFMatrix4f' name='e' value='", "SFColorRGBA' name='f' value='1 1 1 1", "SFVec4d' name='g"})
    fields += "<field accessType='initializeOnly' type='" + std::string(f) + "'/>\n";
  Diagnostics d;
  auto s = load(dir.write("t.x3d", "<X3D version='3.3'><Scene>\n<ProtoDeclare name='P'><ProtoInterface>\n" + fields +
                                       "</ProtoInterface><ProtoBody><Shape><Box/></Shape></ProtoBody></ProtoDeclare>\n"
                                       "<ProtoInstance name='P'><fieldValue name='a' value='false'/>"
                                       "<fieldValue name='f' value='0 0 0 1'/></ProtoInstance>\n</Scene></X3D>\n"),
                d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_EQ(d.warningCount(), 0) << said(d);
  // A type X3D has not either stays an error.
  Diagnostics bad;
  EXPECT_FALSE(load(dir.write("b.x3d", "<X3D version='3.3'><Scene>\n<ProtoDeclare name='P'><ProtoInterface>\n"
                                       "<field accessType='initializeOnly' type='SFVec5f' name='x'/>\n"
                                       "</ProtoInterface><ProtoBody><Shape><Box/></Shape></ProtoBody></ProtoDeclare>\n"
                                       "</Scene></X3D>\n"),
                    bad));
  ASSERT_EQ(bad.errorCount(), 1);
  EXPECT_EQ(bad.firstError()->line, 3);
  EXPECT_NE(bad.firstError()->message.find("a type VRML97 has"), std::string::npos) << bad.firstError()->message;
}

TEST(ConstructsProtos, AnIsToAnX3dFieldTheVrml97NodeLacksIsLeftOutWithANotice) {
  // CADLayer.visible (a Group has none) and DirectionalLight.global: the Box (12) stays.
  for (const char* file : {"proto-is-x3d-only-field.x3d", "proto-is-x3d-only-field.x3dv"}) {
    const bool xml = std::string(file).back() == 'd';
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 12u) << file;
    EXPECT_TRUE(warns(d, xml ? 12 : 9, "an <IS> connects CADLayer.visible, which VRML97's Group has not: the connection is left out"))
        << file << ": " << said(d);
    EXPECT_TRUE(warns(d, xml ? 14 : 13, "an <IS> connects DirectionalLight.global")) << file << ": " << said(d);
    EXPECT_EQ(d.warningCount(), 2) << file << ": " << said(d);
    EXPECT_TRUE(strictRefuses(construct(file))) << file;
  }
}

TEST(ConstructsProtos, AnIsToAFieldTheNodeLacksIsLeftOutWithANotice) {
  // Sphere has no size, DirectionalLight no range: the Sphere is drawn as a plain one.
  test::ScratchDir dir("protos");
  Diagnostics dc;
  auto control = load(dir.write("sphere.wrl", "#VRML V2.0 utf8\nShape { geometry Sphere { } }\n"), dc);
  ASSERT_TRUE(control);
  for (const char* file : {"proto-is-field-node-lacks.x3d", "proto-is-field-node-lacks.x3dv"}) {
    const bool xml = std::string(file).back() == 'd';
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), control->triangleCount()) << file;
    EXPECT_FLOAT_EQ(s->bounds().max.x, control->bounds().max.x) << file << ": radius 1, not the size given";
    EXPECT_TRUE(warns(d, xml ? 13 : 12, "an <IS> connects \"size\", which Sphere has not: the connection is left out"))
        << file << ": " << said(d);
    EXPECT_TRUE(warns(d, xml ? 12 : 11, "an <IS> connects \"range\", which DirectionalLight has not")) << file;
    EXPECT_EQ(d.warningCount(), 2) << file << ": " << said(d);
    EXPECT_TRUE(strictRefuses(construct(file))) << file;
  }
}

TEST(ConstructsProtos, AFieldValueOfAFieldThePrototypeDoesNotDeclareIsLeftOutWithANotice) {
  // The Box keeps its size (12 triangles, 2 m) and takes the declared colour given.
  for (const char* file : {"proto-fieldvalue-undeclared.x3d", "proto-fieldvalue-undeclared.x3dv"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 12u) << file;
    EXPECT_FLOAT_EQ(s->bounds().max.x, 1.0f) << file;
    EXPECT_TRUE(hasDiffuse(*s, 0, 0, 1)) << file << ": the fieldValue after the one left out";
    EXPECT_TRUE(warns(d, 12, "<fieldValue name=\"size\"> is left out: the prototype Press declares no field \"size\""))
        << file << ": " << said(d);
    EXPECT_EQ(d.warningCount(), 1) << file << ": " << said(d);
    EXPECT_TRUE(strictRefuses(construct(file))) << file;
  }
}

TEST(ConstructsProtos, AnIsOfAProtoInstanceToAFieldItsPrototypeLacksIsLeftOutWithANotice) {
  test::ScratchDir dir("protos");
  Diagnostics d;
  const std::string path =
      dir.write("i.x3d", "<X3D version='3.3'><Scene>\n"
                         "<ProtoDeclare name='In'><ProtoBody><Shape><Box/></Shape></ProtoBody></ProtoDeclare>\n"
                         "<ProtoDeclare name='Out'><ProtoInterface><field accessType='inputOutput' type='SFFloat' name='k'/>"
                         "</ProtoInterface>\n<ProtoBody>\n"
                         "<ProtoInstance name='In'><IS><connect nodeField='k' protoField='k'/></IS></ProtoInstance>\n"
                         "</ProtoBody></ProtoDeclare>\n<ProtoInstance name='Out'/>\n</Scene></X3D>\n");
  auto s = load(path, d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_TRUE(warns(d, 5, "an <IS> connects \"k\", which the prototype In does not declare")) << said(d);
  EXPECT_TRUE(strictRefuses(path));
}

TEST(ConstructsProtos, APrototypeDeclaredInsideANodeIsKnownFromThereToTheFilesEnd) {
  // Before the Collision, the file's Crate: a 2 m Box (12) at -10. From the local Crate on,
  // inside the Collision and after it, the local one: 4 m Boxes (12) at 0 and 10, a 1 m one
  // (12) at 5: 48 triangles from x -11 (the file's Crate) to 12 (the local one after).
  for (const char* file : {"proto-in-children.x3d", "proto-in-children.x3dv", "proto-in-children-list.x3dv"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 48u) << file;
    const Bounds3f b = s->bounds();
    EXPECT_FLOAT_EQ(b.min.x, -11.0f) << file << ": the file's Crate before the Collision";
    EXPECT_FLOAT_EQ(b.max.x, 12.0f) << file << ": the local Crate after the Collision, not the file's";
    EXPECT_FLOAT_EQ(b.max.y, 2.0f) << file << ": the local Crate's 4 m default";
    EXPECT_EQ(d.warningCount(), 0) << file << ": " << said(d);
    LoadOptions strict;
    strict.strict = true;
    Diagnostics ds;
    EXPECT_TRUE(loadScene(construct(file), strict, ds)) << file << ": nothing needed a warning";
  }
}

TEST(ConstructsProtos, APrototypeDeclaredInsideANodeOfAPrototypeBodyEndsWithTheBody) {
  // In a ProtoBody's Group: known to the instance after the Group in the body (a Box, 12,
  // in mm: 2 mm); Side, declared in a Group of the file, to the instance after that Group.
  test::ScratchDir dir("protos");
  Diagnostics d;
  auto s = load(dir.write("b.x3d", "<X3D version='3.3'><head><unit category='length' name='mm' conversionFactor='0.001'/>"
                                   "</head><Scene>\n"
                                   "<ProtoDeclare name='Outer'><ProtoBody><Group>\n"
                                   " <Group><ProtoDeclare name='Inner'><ProtoBody><Shape><Box/></Shape></ProtoBody>"
                                   "</ProtoDeclare></Group>\n"
                                   " <ProtoInstance name='Inner'/>\n"
                                   "</Group></ProtoBody></ProtoDeclare>\n"
                                   "<Group><ProtoDeclare name='Side'><ProtoBody><Shape><Box size='4 4 4'/></Shape></ProtoBody>"
                                   "</ProtoDeclare></Group>\n"
                                   "<ProtoInstance name='Outer'/>\n<ProtoInstance name='Side'/>\n</Scene></X3D>\n"),
                d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 24u);
  EXPECT_FLOAT_EQ(s->bounds().min.x, -0.002f) << "Side's 4 mm Box";
  EXPECT_EQ(d.warningCount(), 0) << said(d);
  // After the body the prototype declared inside it is gone: in XML an instance is refused
  // at its line; in the classic encoding the name reads as an unknown node, skipped with a
  // warning at its line (the Box after it, 12, is drawn), which --strict refuses.
  Diagnostics out;
  EXPECT_FALSE(load(dir.write("o.x3d", "<X3D version='3.3'><Scene>\n<ProtoDeclare name='Outer'><ProtoBody><Group>"
                                       "<ProtoDeclare name='Inner'><ProtoBody><Shape><Box/></Shape></ProtoBody></ProtoDeclare>"
                                       "</Group></ProtoBody></ProtoDeclare>\n<ProtoInstance name='Inner'/>\n</Scene></X3D>\n"),
                    out));
  ASSERT_EQ(out.errorCount(), 1);
  EXPECT_EQ(out.firstError()->line, 3) << formatDiagnostic(*out.firstError());
  const std::string classic = dir.write(
      "o.x3dv", "#X3D V3.3 utf8\nPROFILE Immersive\nPROTO Outer [ ] { Group { PROTO Inner [ ] { Shape { geometry Box { } } } } }\n"
                "Inner { }\nShape { geometry Box { } }\n");
  Diagnostics c;
  auto cs = load(classic, c);
  ASSERT_TRUE(cs) << said(c);
  EXPECT_EQ(cs->triangleCount(), 12u);
  EXPECT_TRUE(warns(c, 4, "<Inner>")) << said(c);
  EXPECT_TRUE(strictRefuses(classic));
}

TEST(ConstructsProtos, APrototypeDeclaredInsideANodeMayUseInItsDefaultsANodeDefdBeforeIt) {
  // Its PROTO is written before the statement, ahead of Part's DEF: the default is written
  // as the Part DEF'd last before the declaration. Boxes (12 each): Part 2 m at 0, Part 4 m
  // at 10, First (the 2 m Part) at 50, Second (the 4 m Part) at -50, USE Part (the 4 m one)
  // at 40: 60 triangles from x -52 to 51.
  for (const char* file : {"proto-default-uses-earlier-def.x3dv", "proto-default-uses-earlier-def.x3d"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 60u) << file;
    EXPECT_FLOAT_EQ(s->bounds().min.x, -52.0f) << file << ": Second's default, the second Part";
    EXPECT_FLOAT_EQ(s->bounds().max.x, 51.0f) << file << ": First's default, the first Part";
    EXPECT_FLOAT_EQ(s->bounds().max.y, 2.0f) << file;
    EXPECT_EQ(d.warningCount(), 0) << file << ": " << said(d);
    LoadOptions strict;
    strict.strict = true;
    Diagnostics ds;
    EXPECT_TRUE(loadScene(construct(file), strict, ds)) << file << ": nothing needed a warning";
  }
  test::ScratchDir dir("protos");
  // A name DEF'd in the default itself stays a USE of that node (a 1 m Box, 12, twice: 24).
  Diagnostics d;
  auto s = load(dir.write("own.x3dv", "#X3D V3.3 utf8\nPROFILE Immersive\nDEF Part Shape { geometry Box { size 8 8 8 } }\n"
                                      "Group { PROTO Pair [ inputOutput MFNode part [ DEF Part Shape { geometry Box "
                                      "{ size 1 1 1 } } USE Part ] ] { Group { children IS part } } }\n"
                                      "Transform { translation 20 0 0 children Pair { } }\n"),
                d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 36u);
  EXPECT_FLOAT_EQ(s->bounds().max.x, 20.5f) << "the default's own 1 m Part, not the file's 8 m one";
  // A USE of a name DEF'd only after the declaration is refused at its line.
  Diagnostics late;
  EXPECT_FALSE(load(dir.write("late.x3dv", "#X3D V3.3 utf8\nPROFILE Immersive\nGroup {\n"
                                           " PROTO P [ inputOutput MFNode part USE Part ] { Group { children IS part } }\n"
                                           " children DEF Part Shape { geometry Box { } } }\nP { }\n"),
                    late));
  ASSERT_EQ(late.errorCount(), 1);
  EXPECT_EQ(late.firstError()->line, 4) << formatDiagnostic(*late.firstError());
}

TEST(ConstructsProtos, APrototypeNameDeclaredAgainGivesEachInstanceItsOwnPrototype) {
  // Coin keeps the first PROTO of a name: the later ones are renamed, past the file's own
  // A_2. Boxes of 2 m at x 0, 4 m at 10, 8 m at 20 (A_2), 6 m at 30: x from -1 to 33.
  test::ScratchDir dir("protos");
  auto crate = [](const char* name, const char* size) {
    return "<ProtoDeclare name='" + std::string(name) + "'><ProtoBody><Shape><Box size='" + size +
           "'/></Shape></ProtoBody></ProtoDeclare>";
  };
  auto at = [](int x, const char* name) {
    return "<Transform translation='" + std::to_string(x) + " 0 0'><ProtoInstance name='" + name + "'/></Transform>";
  };
  Diagnostics d;
  auto s = load(dir.write("a.x3d", "<X3D version='3.3'><Scene>\n<Group>" + crate("A", "2 2 2") + at(0, "A") + "</Group>\n" +
                                       "<Group>" + crate("A", "4 4 4") + at(10, "A") + "</Group>\n" + crate("A_2", "8 8 8") +
                                       at(20, "A_2") + "\n" + crate("A", "6 6 6") + at(30, "A") + "\n</Scene></X3D>\n"),
                d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 48u);
  EXPECT_FLOAT_EQ(s->bounds().min.x, -1.0f);
  EXPECT_FLOAT_EQ(s->bounds().max.x, 33.0f) << "the last A, 6 m";
  EXPECT_FLOAT_EQ(s->bounds().max.y, 4.0f) << "the file's A_2, 8 m";
  EXPECT_EQ(d.warningCount(), 0) << said(d);
}

TEST(ConstructsProtos, AnExternalPrototypesInstanceInAShapeGoesWhereItsBodysFirstNodeDoes) {
  // The Paint instance is the appearance (blue), the Crate instance the geometry: a 4 m Box.
  // In XML without a containerField; in the classic encoding as the fields it is given in.
  for (const char* file : {"extern-proto-in-shape.x3d", "extern-proto-in-shape.x3dv"}) {
    Diagnostics d;
    auto s = load(construct(file), d);
    ASSERT_TRUE(s) << file << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 12u) << file;
    EXPECT_FLOAT_EQ(s->bounds().max.x, 2.0f) << file;
    EXPECT_TRUE(hasDiffuse(*s, 0, 0, 1)) << file;
    EXPECT_EQ(d.warningCount(), 0) << file << ": " << said(d);
  }
}

TEST(ConstructsProtos, AnExternalPrototypeWhoseFileIsMissingGoesWhereItsContainerFieldSays) {
  // Its instance is then left out with the EXTERNPROTO (a warning); the Box beside stays.
  test::ScratchDir dir("protos");
  Diagnostics d;
  const std::string path = dir.write("m.x3d", "<X3D version='3.3'><Scene>\n"
                                              "<ExternProtoDeclare name='Crate' url='\"missing.x3d\"'/>\n"
                                              "<Shape><ProtoInstance name='Crate' containerField='geometry'/></Shape>\n"
                                              "<Shape><Box/></Shape>\n</Scene></X3D>\n");
  auto s = load(path, d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_TRUE(warns(d, 2, "EXTERNPROTO Crate at line 2: none of its URLs names a file here")) << said(d);
  EXPECT_TRUE(strictRefuses(path));
}

/// A model whose Shape holds an instance of the external prototype Crate at `url`.
std::string externalCrateModel(const std::string& url) {
  return "<X3D version='3.3'><Scene>\n<ExternProtoDeclare name='Crate' url='" + url +
         "'/>\n<Shape>\n<ProtoInstance name='Crate'/>\n</Shape>\n</Scene></X3D>\n";
}

TEST(ConstructsProtos, AnExternalPrototypesBodyIsReadFromX3dvOrWrlAndItsFirstUsableUrl) {
  test::ScratchDir dir("protos");
  dir.write("lib.x3dv", "#X3D V3.3 utf8\nPROTO Other [ ] { Group { } }\n"
                        "PROTO Crate [ initializeOnly SFVec3f size 2 2 2 ] { PROTO Hidden [ ] { Group { } }\n"
                        "  DEF B Box { size IS size } }\n");
  dir.write("lib.wrl", "#VRML V2.0 utf8\nPROTO Base [ ] { Box { } }\nPROTO Crate [ ] { Base { } }\n");
  dir.write("first.wrl", "#VRML V2.0 utf8\nPROTO Crate [ ] { Box { size 4 4 4 } }\n");
  struct Case {
    const char* url;
    float max_x;
  } cases[] = {
      {"\"lib.x3dv#Crate\"", 1.0f},                            // past a PROTO in the body and a DEF
      {"\"missing.wrl#Crate\" \"http://x.org/a.wrl\" \"lib.wrl#Crate\"", 1.0f},  // the first that is here
      {"\"first.wrl\"", 2.0f},                                  // no #Name: the file's first PROTO
  };
  for (const Case& c : cases) {
    Diagnostics d;
    auto s = load(dir.write("m.x3d", externalCrateModel(c.url)), d);
    ASSERT_TRUE(s) << c.url << ": " << said(d);
    EXPECT_EQ(s->triangleCount(), 12u) << c.url;
    EXPECT_FLOAT_EQ(s->bounds().max.x, c.max_x) << c.url;
  }
}

TEST(ConstructsProtos, AnExternalPrototypeWhoseFileCannotBeReadIsRefusedSayingWhy) {
  // Missing, or outside the asset root: the instance goes into "children", which a Shape
  // has not; the message says why its container is not known.
  test::ScratchDir dir("protos");
  const fs::path inner = dir.dir / "model";
  fs::create_directory(inner);
  dir.write("lib.x3dv", "#X3D V3.3 utf8\nPROTO Crate [ ] { Box { } }\n");
  for (const char* url : {"\"missing.x3d\"", "\"../lib.x3dv\""}) {
    Diagnostics d;
    EXPECT_FALSE(load(dir.write("model/m.x3d", externalCrateModel(url)), d)) << url;
    ASSERT_EQ(d.errorCount(), 1) << url;
    EXPECT_EQ(d.firstError()->line, 4) << url;
    EXPECT_NE(d.firstError()->message.find("cannot go into <Shape>: its default field \"children\" is not a node field "
                                           "of Shape; give it a containerField (the ExternProtoDeclare Crate gives no "
                                           "default: none of its URLs names a file here)"),
              std::string::npos)
        << url << ": " << d.firstError()->message;
  }
  // With the library inside the asset root it loads.
  LoadOptions root;
  root.asset_root = dir.dir.string();
  Diagnostics d;
  auto s = loadScene((inner / "m.x3d").string(), root, d);
  ASSERT_TRUE(s) << said(d);
  EXPECT_EQ(s->triangleCount(), 12u);
}

}  // namespace
}  // namespace tourgen
