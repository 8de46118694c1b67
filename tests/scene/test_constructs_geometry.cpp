// What the X3D front end draws of X3D's Geometry2D, X3D 4.0's materials and visible field,
// Text's FontStyle, and the colour and pixel-texture sets Coin once could not read after
// translation: each construct a minimal file in tests/data/constructs, in X3D's XML and
// classic encodings, which must give the same scene. Triangle counts are worked out by
// hand: a Box is 12 triangles; a circle is kCircleSegments (30) straight segments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

std::string construct(const std::string& name) { return test::sourcePath("tests/data/constructs/" + name); }

std::optional<Scene> load(const std::string& name, Diagnostics& d, bool strict = false) {
  LoadOptions o;
  o.strict = strict;
  return loadScene(construct(name), o, d);
}

/// An X3D 4.0 XML file of `scene` (its nodes), with `head` (unit statements) in its head.
std::string x3d(const std::string& scene, const std::string& head = "") {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Full\" version=\"4.0\">\n<head>" + head +
         "</head>\n<Scene>\n" + scene + "</Scene>\n</X3D>\n";
}

/// True when some warning of `d` holds `text`.
bool warned(const Diagnostics& d, const std::string& text) {
  for (const Diagnostic& w : d.warnings())
    if (w.message.find(text) != std::string::npos) return true;
  return false;
}

/// Triangles the Scene marks one-sided (Scene::one_sided; empty: none).
std::size_t oneSided(const Scene& s) {
  return static_cast<std::size_t>(std::count(s.one_sided.begin(), s.one_sided.end(), uint8_t{1}));
}

/// Triangles whose material has diffuse colour (r, g, b).
std::size_t withDiffuse(const Scene& s, float r, float g, float b) {
  std::size_t n = 0;
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    const Material& m = s.materials[s.material_ids[t]];
    n += m.diffuse.x == r && m.diffuse.y == g && m.diffuse.z == b;
  }
  return n;
}

/// `file` in both encodings (.x3d and .x3dv): loaded, with `triangles` triangles and the
/// same bounds in both; the XML one returned.
Scene bothEncodings(const std::string& file, std::size_t triangles, Diagnostics& d) {
  Diagnostics dv;
  auto x = load(file + ".x3d", d);
  auto v = load(file + ".x3dv", dv);
  if (!x || !v) {
    ADD_FAILURE() << file << ": " << (!x ? formatDiagnostic(*d.firstError()) : formatDiagnostic(*dv.firstError()));
    return Scene();
  }
  EXPECT_EQ(x->triangleCount(), triangles) << file << ".x3d";
  EXPECT_EQ(v->triangleCount(), triangles) << file << ".x3dv";
  const Bounds3f a = x->bounds(), b = v->bounds();
  EXPECT_FLOAT_EQ(a.min.x, b.min.x) << file;
  EXPECT_FLOAT_EQ(a.max.x, b.max.x) << file;
  EXPECT_FLOAT_EQ(a.min.y, b.min.y) << file;
  EXPECT_FLOAT_EQ(a.max.y, b.max.y) << file;
  EXPECT_EQ(d.warningCount(), dv.warningCount()) << file;
  return std::move(*x);
}

/// Both encodings of `file` refused under --strict (the file needed a warning).
void refusedWhenStrict(const std::string& file) {
  for (const char* ext : {".x3d", ".x3dv"}) {
    Diagnostics d;
    EXPECT_FALSE(load(file + ext, d, true)) << file << ext << " loads under --strict";
    EXPECT_EQ(d.errorCount(), 1) << file << ext;
  }
}

TEST(ConstructsGeometry, AnAppearancesBackMaterialIsLeftOutWithAWarningAndItsFrontDrawn) {
  // X3D 4.0's Appearance.backMaterial has no VRML97 field to go into: the Box (12) is drawn
  // in its front Material's red, the back's blue nowhere, and the warning names the field.
  Diagnostics d;
  const Scene s = bothEncodings("appearance-back-material", 12, d);
  EXPECT_EQ(withDiffuse(s, 1, 0, 0), 12u);
  EXPECT_EQ(withDiffuse(s, 0, 0, 1), 0u);
  ASSERT_EQ(d.warningCount(), 1);
  EXPECT_NE(d.items().front().message.find("field \"backMaterial\" of <Appearance>"), std::string::npos)
      << d.items().front().message;
  EXPECT_EQ(d.items().front().line, 8);  // the backMaterial's line in the XML file
  refusedWhenStrict("appearance-back-material");
}

TEST(ConstructsGeometry, Rectangle2dIsTwoTrianglesTwoSidedUnlessSolid) {
  // Default: size 2 2 about the origin, solid FALSE (X3D's Geometry2D default): 2
  // triangles in z = 0, not one-sided (the loader writes each face once; the renderer
  // draws both sides). The second, 1 x 4 at x = 5, solid TRUE: 2 one-sided triangles.
  Diagnostics d;
  const Scene s = bothEncodings("geometry2d-rectangle", 4, d);
  EXPECT_EQ(d.warningCount(), 0);
  EXPECT_EQ(oneSided(s), 2u);
  const Bounds3f b = s.bounds();
  EXPECT_FLOAT_EQ(b.min.x, -1.0f);
  EXPECT_FLOAT_EQ(b.max.x, 5.5f);
  EXPECT_FLOAT_EQ(b.min.y, -2.0f);
  EXPECT_FLOAT_EQ(b.max.y, 2.0f);
  EXPECT_FLOAT_EQ(b.min.z, 0.0f);
  EXPECT_FLOAT_EQ(b.max.z, 0.0f);
  for (std::size_t i = 0; i < s.normals.size(); i += 3)  // flat, facing +z (the front of Geometry2D)
    EXPECT_FLOAT_EQ(std::abs(s.normals[i + 2]), 1.0f);
  Diagnostics strict;
  EXPECT_TRUE(load("geometry2d-rectangle.x3d", strict, true)) << "no warning, so --strict loads it";
}

TEST(ConstructsGeometry, TriangleSet2dIsOneTriangleEveryThreeVertices) {
  Diagnostics d;
  const Scene s = bothEncodings("geometry2d-triangleset", 2, d);
  EXPECT_EQ(d.warningCount(), 0);
  EXPECT_EQ(oneSided(s), 0u);
  EXPECT_FLOAT_EQ(s.bounds().max.x, 4.0f);
  EXPECT_FLOAT_EQ(s.bounds().max.y, 2.0f);
}

TEST(ConstructsGeometry, Disk2dIsAFanOfThirtyAndARingTwiceThat) {
  // The disk: 30 segments, each a triangle with the centre = 30. The ring (1 to 2, at
  // x = 10): 30 segments, each a quad of two triangles = 60. The first point of each circle
  // lies on +x (angle 0), point 15 on -x: the disk spans x from -1 to 1, the ring to 12.
  Diagnostics d;
  const Scene s = bothEncodings("geometry2d-disk", 90, d);
  EXPECT_EQ(d.warningCount(), 0);
  EXPECT_FLOAT_EQ(s.bounds().min.x, -1.0f);
  EXPECT_FLOAT_EQ(s.bounds().max.x, 12.0f);
  // No triangle of the ring reaches inside its inner radius (at x = 10, radius 1).
  float nearest = 1e9f;
  for (std::size_t i = 0; i < s.positions.size(); i += 3)
    if (s.positions[i] > 5) nearest = std::min(nearest, std::hypot(s.positions[i] - 10.0f, s.positions[i + 1]));
  EXPECT_NEAR(nearest, 1.0f, 1e-5f);
}

TEST(ConstructsGeometry, ArcClose2dPieAndChord) {
  // The default angles, 0 to pi/2: a quarter of the circle's 30 segments, 7.5, rounded up
  // to 8 segments. PIE: each with the centre = 8 triangles; CHORD: the 9 arc points as one
  // polygon = 7 triangles. Radius 2: the pie spans x and y from 0 to 2, the chord (at x = 5)
  // ends at x = 7.
  Diagnostics d;
  const Scene s = bothEncodings("geometry2d-arcclose", 15, d);
  EXPECT_EQ(d.warningCount(), 0);
  const Bounds3f b = s.bounds();
  EXPECT_NEAR(b.min.x, 0.0f, 1e-6f);
  EXPECT_NEAR(b.min.y, 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(b.max.y, 2.0f);
  EXPECT_FLOAT_EQ(b.max.x, 7.0f);
}

TEST(ConstructsGeometry, Geometry2dValuesWithNoSurfaceAreLeftOutWithAWarning) {
  // Each left out, and said; a USE of the left-out Rectangle2D too. The Box (12) is drawn.
  test::ScratchDir f("geometry");
  const std::string path =
      f.write("no-surface.x3d", x3d("<Shape><Disk2D innerRadius='2' outerRadius='1'/></Shape>\n"
                                    "<Shape><Disk2D innerRadius='1' outerRadius='1'/></Shape>\n"
                                    "<Shape><ArcClose2D closureType='SLICE'/></Shape>\n"
                                    "<Shape><Rectangle2D DEF='Flat' size='0 1'/></Shape>\n"
                                    "<Shape><Rectangle2D USE='Flat'/></Shape>\n"
                                    "<Shape><Box/></Shape>\n"));
  Diagnostics d;
  auto s = loadScene(path, {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_TRUE(warned(d, "<Disk2D> radii are not 0 <= innerRadius < outerRadius"));
  EXPECT_TRUE(warned(d, "<Disk2D> innerRadius equal to its outerRadius is a circle"));
  EXPECT_TRUE(warned(d, "closureType \"SLICE\" is neither PIE nor CHORD"));
  EXPECT_TRUE(warned(d, "<Rectangle2D> size is not above 0"));
  EXPECT_TRUE(warned(d, "left out the USEs"));
  LoadOptions strict;
  strict.strict = true;
  Diagnostics ds;
  EXPECT_FALSE(loadScene(path, strict, ds));
}

TEST(ConstructsGeometry, Geometry2dFieldThatIsNotItsNumbersIsRefusedAtItsLine) {
  test::ScratchDir f("geometry");
  for (const char* size : {"2 x", "1", "1 2 3"}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(f.write("bad.x3d", x3d(std::string("<Shape>\n<Rectangle2D size='") + size + "'/></Shape>\n")), {}, d))
        << size;
    ASSERT_EQ(d.errorCount(), 1) << size;
    EXPECT_EQ(d.firstError()->line, 6) << size;  // the <Rectangle2D> line, after the <Shape> one
    EXPECT_NE(d.firstError()->message.find("<Rectangle2D> size=\"" + std::string(size) + "\" is not 2 numbers"),
              std::string::npos)
        << d.firstError()->message;
  }
}

TEST(ConstructsGeometry, ArcClose2dRunsCounterClockwiseInTheFilesAngleUnit) {
  // Equal angles: the whole disk (30). In degrees (UNIT angle), 0 to 180: half the circle,
  // 15 segments, above y = 0. From pi/2 back to 0: counter-clockwise the long way, three
  // quarters, 22.5 rounded up to 23 segments.
  test::ScratchDir f("geometry");
  struct Case {
    const char* scene;
    const char* head;
    std::size_t triangles;
  };
  const Case cases[] = {
      {"<Shape><ArcClose2D startAngle='1' endAngle='1'/></Shape>\n", "", 30},
      {"<Shape><ArcClose2D startAngle='0' endAngle='180'/></Shape>\n",
       "<unit category='angle' name='degree' conversionFactor='0.017453292519943295'/>", 15},
      {"<Shape><ArcClose2D startAngle='1.5707963267948966' endAngle='0'/></Shape>\n", "", 23},
  };
  for (const Case& c : cases) {
    Diagnostics d;
    auto s = loadScene(f.write("arc.x3d", x3d(c.scene, c.head)), {}, d);
    ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), c.triangles) << c.scene;
    EXPECT_EQ(d.warningCount(), 0) << c.scene;
    if (c.triangles == 15) {
      EXPECT_NEAR(s->bounds().min.y, 0.0f, 1e-6f);
    }
  }
}

TEST(ConstructsGeometry, TriangleSet2dVerticesAfterTheLastWholeTriangleAreSaid) {
  test::ScratchDir f("geometry");
  Diagnostics d;
  auto s = loadScene(f.write("tri.x3d", x3d("<Shape><TriangleSet2D vertices='0 0 1 0 0 1 5 5'/></Shape>\n")), {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 1u);
  EXPECT_FLOAT_EQ(s->bounds().max.x, 1.0f);
  EXPECT_TRUE(warned(d, "not a whole number of triangles"));
}

TEST(ConstructsGeometry, TheAppearancesOwnTextureIsDrawnRatherThanTheMaterials) {
  test::ScratchDir f("geometry");
  std::filesystem::copy_file(construct("texture-2x2.png"), f.dir / "texture-2x2.png");
  Diagnostics d;
  auto s = loadScene(f.write("own.x3d", x3d("<Shape><Appearance><ImageTexture url='\"texture-2x2.png\"'/>\n"
                                            "<Material><ImageTexture containerField='diffuseTexture' "
                                            "url='\"elsewhere.png\"'/></Material></Appearance><Box/></Shape>\n")),
                     {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  ASSERT_EQ(s->materials.size(), 1u);
  EXPECT_NE(s->materials[0].texture_file.find("texture-2x2.png"), std::string::npos);
  EXPECT_TRUE(warned(d, "<Material> diffuseTexture is not drawn: the Appearance's own texture is drawn instead"));
  EXPECT_FALSE(warned(d, "elsewhere.png")) << "the texture not drawn is not looked for";
}

TEST(ConstructsGeometry, Geometry2dLinesAndPointsAreSkippedWithAWarning) {
  // Polyline2D, Polypoint2D, Arc2D, Circle2D: no surface, each said; the Box is drawn (12).
  Diagnostics d;
  const Scene s = bothEncodings("geometry2d-lines", 12, d);
  for (const char* type : {"<Polyline2D>", "<Polypoint2D>", "<Arc2D>", "<Circle2D>"})
    EXPECT_TRUE(warned(d, std::string("skipped ") + type)) << type;
  EXPECT_EQ(s.skipped_geometry_nodes, 0) << "lines are not surfaces the reader failed to read";
  refusedWhenStrict("geometry2d-lines");
}

TEST(ConstructsGeometry, LineSetIndexedLineSetAndPointSetAreSkippedAsVrml97Says) {
  // The VRML97 reader's warning, with the segments counted by hand: LineSet 3 + 2 points
  // (2 + 1), LineSet of 5 (4), IndexedLineSet 0 1 2, 3 4 (2 + 1) = 10; PointSet 4 points.
  // Not geometry the reader failed to read; the Box is drawn (12).
  Diagnostics d;
  const Scene s = bothEncodings("lines-and-points", 12, d);
  EXPECT_EQ(d.warningCount(), 2);
  EXPECT_TRUE(warned(d, "skipped 10 line segments (IndexedLineSet): lines have no surface"));
  EXPECT_TRUE(warned(d, "skipped 4 points (PointSet): points have no surface"));
  EXPECT_FALSE(warned(d, "lacks"));
  EXPECT_EQ(s.skipped_geometry_nodes, 0);
  EXPECT_FLOAT_EQ(s.bounds().max.x, 1.0f) << "lines and points are not in the bounds";
  refusedWhenStrict("lines-and-points");
}

TEST(ConstructsGeometry, LineSetVertexCountItsPointsCannotMeetIsRefusedAtItsLine) {
  // Each polyline needs 2 points or more, and no more than the Coordinate has left: 2 + 2
  // of 4 points is the boundary that loads.
  test::ScratchDir f("geometry");
  auto file = [&](const std::string& counts) {
    return f.write("lineset.x3d", x3d("<Shape><Box/></Shape>\n<Shape>\n<LineSet vertexCount='" + counts +
                                      "'><Coordinate point='0 0 0 1 0 0 1 1 0 0 1 0'/></LineSet></Shape>\n"));
  };
  Diagnostics ok;
  ASSERT_TRUE(loadScene(file("2 2"), {}, ok)) << formatDiagnostic(*ok.firstError());
  EXPECT_TRUE(warned(ok, "skipped 2 line segments (IndexedLineSet)"));
  for (const char* counts : {"1 2", "2 3", "5", "2 x"}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(file(counts), {}, d)) << counts;
    ASSERT_EQ(d.errorCount(), 1) << counts;
    EXPECT_EQ(d.firstError()->line, 7) << counts;  // the <LineSet> line
    EXPECT_NE(d.firstError()->message.find("<LineSet> vertexCount"), std::string::npos) << d.firstError()->message;
  }
}

TEST(ConstructsGeometry, MaterialDiffuseTextureIsTheAppearancesTextureAndNormalMapsAreSaid) {
  // Two Boxes (24): the Material's diffuseTexture drawn on both (the second USEs the
  // Material, with its texture), red times the texture; its normalTexture not drawn, said.
  Diagnostics d;
  const Scene s = bothEncodings("material-textures", 24, d);
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.diffuse.x, 1.0f);
  EXPECT_EQ(m.diffuse.y, 0.0f);
  EXPECT_NE(m.texture_file.find("texture-2x2.png"), std::string::npos) << m.texture_file;
  EXPECT_TRUE(s.has_uvs);
  EXPECT_TRUE(warned(d, "<Material> normalTexture is not drawn"));
  EXPECT_FALSE(warned(d, "diffuseTexture"));
  refusedWhenStrict("material-textures");
}

TEST(ConstructsGeometry, PhysicalMaterialMetallicAndRoughnessBecomeSpecularAndShininess) {
  // Formula (x3d_appearance.cpp, materialFields): diffuse = baseColor; specular =
  // (0.04 (1 - metallic) + baseColor metallic) (1 - roughness); shininess =
  // clamp((2 / r^4 - 2) / 128, 0, 1) for roughness r.
  //   orange metal, r 0.5: specular (1, 0.5, 0) x 0.5; shininess (2 / 0.0625 - 2) / 128 = 30 / 128
  //   default (metallic 1, roughness 1, white): diffuse 1 1 1, no specular, shininess 0
  //   blue dielectric, r 0: specular 0.04 grey; shininess 1
  Diagnostics d;
  const Scene s = bothEncodings("material-physical", 36, d);
  ASSERT_EQ(s.materials.size(), 3u);
  bool metal = false, plain = false, dielectric = false;
  for (const Material& m : s.materials) {
    if (m.diffuse.x == 1.0f && m.diffuse.y == 0.5f && m.diffuse.z == 0.0f) {
      metal = true;
      EXPECT_NEAR(m.specular.x, 0.5f, 1e-6f);
      EXPECT_NEAR(m.specular.y, 0.25f, 1e-6f);
      EXPECT_NEAR(m.specular.z, 0.0f, 1e-6f);
      EXPECT_NEAR(m.shininess, 30.0f / 128, 1e-6f);
      EXPECT_NE(m.texture_file.find("texture-2x2.png"), std::string::npos) << "its baseTexture";
    } else if (m.diffuse.x == 1.0f && m.diffuse.y == 1.0f && m.diffuse.z == 1.0f) {
      plain = true;
      EXPECT_EQ(m.specular.x, 0.0f);
      EXPECT_EQ(m.shininess, 0.0f);
      EXPECT_TRUE(m.texture_file.empty());
    } else if (m.diffuse.x == 0.0f && m.diffuse.y == 0.0f && m.diffuse.z == 1.0f) {
      dielectric = true;
      EXPECT_NEAR(m.specular.x, 0.04f, 1e-6f);
      EXPECT_NEAR(m.specular.z, 0.04f, 1e-6f);
      EXPECT_EQ(m.shininess, 1.0f);
    }
  }
  EXPECT_TRUE(metal && plain && dielectric);
  EXPECT_TRUE(warned(d, "<PhysicalMaterial> metallicRoughnessTexture is not drawn"));
  refusedWhenStrict("material-physical");
}

TEST(ConstructsGeometry, UnlitMaterialGlowsAndWithATextureIsDrawnLit) {
  // Green glow: black diffuse and specular, emissive 0 1 0. Default: emissive 1 1 1 (X3D's
  // default for UnlitMaterial). With an emissiveTexture: the texture, on a lit diffuse blue.
  Diagnostics d;
  const Scene s = bothEncodings("material-unlit", 36, d);
  ASSERT_EQ(s.materials.size(), 3u);
  int glows = 0;
  bool textured = false;
  for (const Material& m : s.materials) {
    if (m.diffuse.x == 0.0f && m.diffuse.y == 0.0f && m.diffuse.z == 0.0f) {
      EXPECT_EQ(m.specular.x + m.specular.y + m.specular.z, 0.0f);
      EXPECT_TRUE((m.emissive.x == 0 && m.emissive.y == 1 && m.emissive.z == 0) ||
                  (m.emissive.x == 1 && m.emissive.y == 1 && m.emissive.z == 1));
      ++glows;
    } else {
      textured = m.diffuse.z == 1.0f && m.emissive.z == 0.0f && m.texture_file.find("texture-2x2.png") != std::string::npos;
    }
  }
  EXPECT_EQ(glows, 2);
  EXPECT_TRUE(textured);
  EXPECT_TRUE(warned(d, "<UnlitMaterial> with a texture is drawn lit"));
  refusedWhenStrict("material-unlit");
}

TEST(ConstructsGeometry, VisibleFalseIsNotDrawnAndItsDefsStillServe) {
  // Hidden: the 10 m Box, the Transform (its DEF'd Crate Box), the Ghost Sphere and its USE.
  // Drawn: the Crate where it is USE'd at x = 5 (12) and the visible Box (12) = 24, within
  // x -1 .. 6 (the 10 m Box and the Transform at x = 20 are no obstacle).
  Diagnostics d;
  const Scene s = bothEncodings("shape-visible-false", 24, d);
  const Bounds3f b = s.bounds();
  EXPECT_FLOAT_EQ(b.min.x, -1.0f);
  EXPECT_FLOAT_EQ(b.max.x, 6.0f);
  EXPECT_FLOAT_EQ(b.max.y, 1.0f);
  EXPECT_TRUE(warned(d, "visible FALSE"));
  refusedWhenStrict("shape-visible-false");
}

TEST(ConstructsGeometry, TextWithFontStyleJustifyFirstIsDrawnAlikeInBothEncodings) {
  // FIRST is BEGIN in the major direction: the text starts at x = 0. The count is the
  // font's, measured by neither encoding alone: both must give the same, and some.
  Diagnostics d, dv;
  auto x = load("text-fontstyle.x3d", d);
  auto v = load("text-fontstyle.x3dv", dv);
  ASSERT_TRUE(x && v);
  EXPECT_GT(x->triangleCount(), 0u);
  EXPECT_EQ(x->triangleCount(), v->triangleCount());
  EXPECT_NEAR(x->bounds().min.x, 0.0f, 1e-6f);
  EXPECT_EQ(d.warningCount(), 0);
  EXPECT_EQ(dv.warningCount(), 0);
}

TEST(ConstructsGeometry, AFontStyleFieldXmlDoesNotHaveIsAWarningNotARefusal) {
  // X3DOM's FontStyle.quality is no X3D field: left out with a warning; --strict refuses.
  test::ScratchDir f("geometry");
  std::string text = test::slurp(construct("text-fontstyle.x3d"));
  const std::size_t at = text.find("size=\"2\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "quality=\"3\" ");
  const std::string path = f.write("text-quality.x3d", text);
  Diagnostics d;
  auto s = loadScene(path, {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_GT(s->triangleCount(), 0u);
  EXPECT_TRUE(warned(d, "ignored field quality on FontStyle"));
  LoadOptions strict;
  strict.strict = true;
  Diagnostics ds;
  EXPECT_FALSE(loadScene(path, strict, ds));
}

TEST(ConstructsGeometry, QuadColoursAndAPixelTextureAreRead) {
  // Coin once stopped with "Premature end of file" here: the PixelTexture's SFImage was
  // written in brackets. The QuadSet (2 triangles, a colour per vertex) and the indexed one
  // (2 quads, 4 triangles) = 6. The indexed one's colorPerVertex FALSE is ignored (X3D), so
  // its second quad is blue, its 4 blue vertices' colour; per face it would be red, the
  // second colour. Said, so --strict refuses.
  Diagnostics d;
  const Scene s = bothEncodings("pixeltexture-quad-colors", 6, d);
  EXPECT_EQ(withDiffuse(s, 0, 0, 1), 2u);
  EXPECT_FLOAT_EQ(s.bounds().max.x, 5.0f);
  EXPECT_TRUE(warned(d, "<IndexedQuadSet> colorPerVertex FALSE is ignored"));
  refusedWhenStrict("pixeltexture-quad-colors");
}

TEST(ConstructsGeometry, PixelTextureIsReadNotDrawnAndSaidOnceWithItsFirstLine) {
  // Two Boxes (24), the second USEs the first's 2 x 2 PixelTexture: one node, said once at
  // the line writing it; the Scene's materials name no texture (they name image files).
  for (const auto& [file, line] : {std::pair<const char*, int>{"pixeltexture-2x2.wrl", 5}, {"pixeltexture-2x2.x3d", 7},
                                   {"pixeltexture-2x2.x3dv", 6}}) {
    Diagnostics d;
    auto s = load(file, d);
    ASSERT_TRUE(s) << file << ": " << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), 24u) << file;
    EXPECT_FLOAT_EQ(s->bounds().max.x, 4.0f) << file;
    for (const Material& m : s->materials) EXPECT_TRUE(m.texture_file.empty()) << file;
    ASSERT_EQ(d.warningCount(), 1) << file;
    EXPECT_EQ(d.warnings()[0].line, line) << file;
    EXPECT_TRUE(warned(d, "PixelTexture is not drawn")) << file;
    EXPECT_TRUE(warned(d, ": 1 PixelTexture node, first at line " + std::to_string(line) + ";")) << file;
    Diagnostics ds;
    EXPECT_FALSE(load(file, ds, true)) << file << " loads under --strict";
  }
  // An empty PixelTexture (the default image 0 0 0) is no texture: nothing to say.
  test::ScratchDir f("geometry");
  Diagnostics d;
  ASSERT_TRUE(loadScene(f.write("empty.wrl", "#VRML V2.0 utf8\nShape { appearance Appearance { texture PixelTexture { } }"
                                             " geometry Box { } }\n"),
                        {}, d));
  EXPECT_EQ(d.warningCount(), 0);
}

TEST(ConstructsGeometry, ImageSizeTheRestOfTheFileCannotHoldIsRefusedBeforeItIsAllocated) {
  // Each pixel is a number and a separator: after "image W H 1" the rest, " } } }\n" (7
  // characters), has room for 4. 4 passes this check (Coin then finds no pixels: its own
  // error); 5 is refused here, at the image's line, before Coin allocates it.
  test::ScratchDir f("geometry");
  auto file = [&](const std::string& size) {
    return f.write("image.wrl", "#VRML V2.0 utf8\nShape { geometry Box { }\nappearance Appearance { texture PixelTexture"
                                " { image " + size + " 1 } } }\n");
  };
  Diagnostics fits;
  EXPECT_FALSE(loadScene(file("2 2"), {}, fits));
  ASSERT_EQ(fits.errorCount(), 1);
  EXPECT_EQ(fits.firstError()->message.find("refused before the image is allocated"), std::string::npos);
  for (const char* size : {"5 1", "30000 30000", "2147483647 2147483647"}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(file(size), {}, d)) << size;
    ASSERT_EQ(d.errorCount(), 1) << size;
    EXPECT_EQ(d.firstError()->line, 3) << size;
    EXPECT_NE(d.firstError()->message.find("image " + std::string(size) + " 1 says"), std::string::npos)
        << d.firstError()->message;
    EXPECT_NE(d.firstError()->message.find("refused before the image is allocated"), std::string::npos) << size;
  }
  // The same in X3D (both encodings) and in a PROTO's SFImage field, at their lines.
  for (const auto& [name, text, line] :
       {std::tuple<const char*, std::string, int>{"image.x3d", x3d("<Shape><Appearance>\n<PixelTexture image='30000 30000 4 0'/>"
                                                                   "</Appearance><Box/></Shape>\n"), 6},
        {"image.x3dv", "#X3D V3.3 utf8\nPROFILE Interchange\nShape { appearance Appearance {\n"
                       "texture PixelTexture { image 30000 30000 4 0 } } geometry Box { } }\n", 4},
        {"proto.wrl", "#VRML V2.0 utf8\nPROTO P [\nfield SFImage picture 30000 30000 3 0 ] { Box { } }\n"
                      "Shape { geometry P { } }\n", 3}}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(f.write(name, text), {}, d)) << name;
    ASSERT_EQ(d.errorCount(), 1) << name;
    EXPECT_EQ(d.firstError()->line, line) << name << ": " << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("refused before the image is allocated"), std::string::npos)
        << formatDiagnostic(*d.firstError());
  }
}

TEST(ConstructsGeometry, AnEmptyImageOfAnyComponentCountLoadsAsTheEmptyImageWithNothingSaid) {
  // Width or height 0 is no pixels whatever the component count (Castle writes 0 0 1; Coin
  // reads only 0 0 0): a PixelTexture's, a PROTO field's default and an instance's value.
  // Three Boxes (36), two at x = 3; no warning, so --strict loads them too.
  for (const char* file : {"empty-image-components.wrl", "empty-image-components.x3d", "empty-image-components.x3dv"}) {
    for (const bool strict : {false, true}) {
      Diagnostics d;
      auto s = load(file, d, strict);
      ASSERT_TRUE(s) << file << ": " << formatDiagnostic(*d.firstError());
      EXPECT_EQ(s->triangleCount(), 36u) << file;
      EXPECT_FLOAT_EQ(s->bounds().max.x, 4.0f) << file;
      EXPECT_EQ(d.warningCount(), 0) << file;
    }
  }
  test::ScratchDir f("geometry");
  auto pixelTexture = [&](const std::string& image) {
    return f.write("image.wrl", "#VRML V2.0 utf8\nShape { geometry Box { }\nappearance Appearance { texture PixelTexture"
                                " { image " + image + " } } }\n");
  };
  for (const char* image : {"0 0 1", "0 0 4", "3 0 2", "0 7 1", "0 2 0", "0x0 0 0x3"}) {
    Diagnostics d;
    auto s = loadScene(pixelTexture(image), {}, d);
    ASSERT_TRUE(s) << image << ": " << formatDiagnostic(*d.firstError());
    EXPECT_EQ(s->triangleCount(), 12u) << image;
    EXPECT_EQ(d.warningCount(), 0) << image;
  }
  // Only the instance's value is empty with components (the default is 0 0 0).
  Diagnostics di;
  ASSERT_TRUE(loadScene(f.write("instance.wrl", "#VRML V2.0 utf8\nPROTO T [ field SFImage p 0 0 0 ] { PixelTexture {"
                                                " image IS p } }\nShape { appearance Appearance { texture T { p 0 0 1 } }"
                                                " geometry Box { } }\n"),
                        {}, di))
      << formatDiagnostic(*di.firstError());
  EXPECT_EQ(di.warningCount(), 0);
  // A PROTO field named image of another type keeps its value: 0 0 1 and 0 0 5 are a
  // translation here (the Box moved up to z = 6), not images.
  Diagnostics dv;
  auto moved = loadScene(f.write("vector.wrl", "#VRML V2.0 utf8\nPROTO M [ field SFVec3f image 0 0 1 ] { Transform {"
                                               " translation IS image children Shape { geometry Box { } } } }\n"
                                               "M { image 0 0 5 }\nM { }\n"),
                         {}, dv);
  ASSERT_TRUE(moved) << formatDiagnostic(*dv.firstError());
  EXPECT_EQ(moved->triangleCount(), 24u);
  EXPECT_FLOAT_EQ(moved->bounds().min.z, 0.0f);
  EXPECT_FLOAT_EQ(moved->bounds().max.z, 6.0f);
}

TEST(ConstructsGeometry, AnImageComponentCountBeyondFourOrZeroWithPixelsIsRefusedAtItsLine) {
  // 1 grey, 2 grey and alpha, 3 RGB, 4 RGBA; 0 only without pixels. Castle reads 0 0 5 (no
  // pixels) and refuses 1 1 5; Coin refuses both: refused here, even without pixels.
  test::ScratchDir f("geometry");
  for (const auto& [image, what] :
       {std::pair<const char*, const char*>{"0 0 5", "0 to 4 components"}, {"1 1 5 0", "0 to 4 components"},
        {"2 1 0 0 0", "with pixels has 1 to 4 components"}}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(f.write("image.wrl", "#VRML V2.0 utf8\nShape { geometry Box { }\nappearance Appearance {"
                                                " texture PixelTexture { image " + std::string(image) + " } } }\n"),
                           {}, d))
        << image;
    ASSERT_EQ(d.errorCount(), 1) << image;
    EXPECT_EQ(d.firstError()->line, 3) << image;
    EXPECT_NE(d.firstError()->message.find(what), std::string::npos) << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("fix the third number"), std::string::npos) << image;
  }
  // The same in X3D's XML encoding and in a PROTO field's default, at their lines.
  for (const auto& [name, text, line] :
       {std::tuple<const char*, std::string, int>{"image.x3d", x3d("<Shape><Appearance>\n<PixelTexture image='0 0 7'/>"
                                                                   "</Appearance><Box/></Shape>\n"), 6},
        {"proto.wrl", "#VRML V2.0 utf8\nPROTO P [\nfield SFImage picture 0 1 9 ] { Box { } }\n"
                      "Shape { geometry P { } }\n", 3}}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(f.write(name, text), {}, d)) << name;
    ASSERT_EQ(d.errorCount(), 1) << name;
    EXPECT_EQ(d.firstError()->line, line) << name << ": " << formatDiagnostic(*d.firstError());
    EXPECT_NE(d.firstError()->message.find("0 to 4 components"), std::string::npos) << formatDiagnostic(*d.firstError());
  }
  // Width and height missing: Coin's own error, still a refusal.
  Diagnostics dm;
  EXPECT_FALSE(loadScene(f.write("short.wrl", "#VRML V2.0 utf8\nShape { appearance Appearance { texture PixelTexture {"
                                              " image 0 0 } } geometry Box { } }\n"),
                         {}, dm));
  EXPECT_EQ(dm.errorCount(), 1);
}

TEST(ConstructsGeometry, ColorPerVertexFalseWithTooFewColoursKeepsThemPerFace) {
  // Two quads, two colours (red, blue), colorPerVertex FALSE: per vertex would need 6; the
  // file is read as written, a colour per quad, and said. A strip with too few colours alike:
  // its 2 triangles are its faces, red and blue.
  test::ScratchDir f("geometry");
  Diagnostics d;
  auto s = loadScene(
      f.write("per-face.x3d",
              x3d("<Shape><IndexedQuadSet index='0 1 2 3 2 1 4 5' colorPerVertex='false'>\n"
                  "<Coordinate point='0 0 0 1 0 0 1 1 0 0 1 0 2 0 0 2 1 0'/><Color color='1 0 0 0 0 1'/>\n"
                  "</IndexedQuadSet></Shape>\n"
                  "<Shape><TriangleStripSet stripCount='4' colorPerVertex='false'>\n"
                  "<Coordinate point='0 2 0 1 2 0 0 3 0 1 3 0'/><Color color='1 0 0 0 0 1'/>\n"
                  "</TriangleStripSet></Shape>\n")),
      {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 6u);
  EXPECT_EQ(withDiffuse(*s, 0, 0, 1), 3u);  // the second quad's 2, the strip's second triangle
  EXPECT_TRUE(warned(d, "<IndexedQuadSet> colorPerVertex FALSE, which X3D ignores"));
  EXPECT_TRUE(warned(d, "<TriangleStripSet> colorPerVertex FALSE, which X3D ignores"));
}

}  // namespace
}  // namespace tourgen
