// VRML97 through Coin3D: exact values of hand-made fixtures in tests/data/good.
#include <gtest/gtest.h>
#include <zlib.h>

#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/lists/SbStringList.h>
#include <Inventor/nodes/SoSeparator.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unistd.h>
#include <vector>

#include "../../src/scene/loaders.h"  // g_vrml_parsed_hook (test-only)
#include "test_paths.h"
#include "tourgen/base/limits.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

using test::sourcePath;

std::optional<Scene> load(const std::string& relative, Diagnostics& diag, LoadOptions o = {}) {
  return loadScene(sourcePath(relative), o, diag);
}

void expectVec(const Vec3f& v, float x, float y, float z, float tol = 1e-5f) {
  EXPECT_NEAR(v.x, x, tol);
  EXPECT_NEAR(v.y, y, tol);
  EXPECT_NEAR(v.z, z, tol);
}

/// The direction a VRML orientation (axis, angle) turns the default view (-Z) into.
Vec3f forwardOf(const Viewpoint& vp) {
  // Rodrigues' rotation of v = (0, 0, -1) about the unit axis k by angle a.
  const float kx = vp.axis.x, ky = vp.axis.y, kz = vp.axis.z, a = vp.angle_rad;
  const float c = std::cos(a), s = std::sin(a);
  const float v[3] = {0, 0, -1};
  const float kxv[3] = {ky * v[2] - kz * v[1], kz * v[0] - kx * v[2], kx * v[1] - ky * v[0]};
  const float kdv = kx * v[0] + ky * v[1] + kz * v[2];
  const float k[3] = {kx, ky, kz};
  float r[3];
  for (int i = 0; i < 3; ++i) r[i] = v[i] * c + kxv[i] * s + k[i] * kdv * (1 - c);
  return {r[0], r[1], r[2]};
}

TEST(LoadVrml, OneBoxHasExactGeometryMaterialLightsAndViewpoint) {
  Diagnostics diag;
  auto s = load("tests/data/good/one_box.wrl", diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(diag.warningCount(), 0);
  EXPECT_EQ(s->format, "VRML97");
  ASSERT_EQ(s->triangleCount(), 12u);
  const Bounds3f b = s->bounds();
  expectVec(b.min, 9, 0, -5);
  expectVec(b.max, 11, 1, -1);
  ASSERT_EQ(s->objects.size(), 1u);
  EXPECT_EQ(s->objects[0].name, "Crate");
  ASSERT_EQ(s->materials.size(), 1u);
  const Material& m = s->materials[0];
  expectVec(m.diffuse, 0.9f, 0.5f, 0.1f);
  expectVec(m.specular, 0.3f, 0.3f, 0.3f);
  EXPECT_NEAR(m.shininess, 0.5f, 1e-6);
  EXPECT_NEAR(m.transparency, 0.25f, 1e-6);
  EXPECT_TRUE(s->has_background);
  expectVec(s->background_color, 0.2f, 0.3f, 0.4f);
  ASSERT_EQ(s->lights.size(), 2u);
  EXPECT_EQ(s->lights[0].type, Light::Type::Directional);
  expectVec(s->lights[0].direction, 0, -1, 0);
  EXPECT_NEAR(s->lights[0].intensity, 0.8f, 1e-6);
  EXPECT_EQ(s->lights[1].type, Light::Type::Point);
  expectVec(s->lights[1].position, 1, 2, 3);
  ASSERT_EQ(s->viewpoints.size(), 1u);
  EXPECT_EQ(s->viewpoints[0].description, "front");
  expectVec(s->viewpoints[0].position, 10, 2, 5);
  EXPECT_NEAR(s->viewpoints[0].field_of_view_rad, 0.6f, 1e-6);

  // Every stored normal is the unit outward normal of its (counter-clockwise) face.
  const Vec3f centre{10, 0.5f, -3};
  for (std::size_t t = 0; t < s->triangleCount(); ++t) {
    const float* p = &s->positions[9 * t];
    const float* n = &s->normals[9 * t];
    const float e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]};
    const float e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
    const float fn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    const float out[3] = {p[0] - centre.x, p[1] - centre.y, p[2] - centre.z};
    EXPECT_GT(fn[0] * n[0] + fn[1] * n[1] + fn[2] * n[2], 0) << "triangle " << t;
    EXPECT_GT(out[0] * n[0] + out[1] * n[1] + out[2] * n[2], 0) << "triangle " << t;
    EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0f, 1e-5);
  }
}

TEST(LoadVrml, ViewpointOrientationComposesTheParentRotation) {
  Diagnostics diag;
  auto s = load("tests/data/good/rotated_viewpoint.wrl", diag);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->viewpoints.size(), 1u);
  // +90 deg about +Y takes (5, 0, 0) to (0, 0, -5) and the view direction -Z to -X.
  expectVec(s->viewpoints[0].position, 0, 0, -5, 1e-5f);
  expectVec(forwardOf(s->viewpoints[0]), -1, 0, 0, 1e-5f);
}

TEST(LoadVrml, InlinesResolveRelativeToTheIncludingFile) {
  Diagnostics diag;
  auto s = load("tests/data/good/inline_parent.wrl", diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  // Two placements of parts/machine.wrl (a 1 m box) which inlines parts/cabinet.wrl.
  EXPECT_EQ(s->triangleCount(), 4u * 12u);
  const Bounds3f b = s->bounds();
  expectVec(b.min, -5.5f, -1, -0.5f);
  expectVec(b.max, 5.5f, 1, 2.25f);
  ASSERT_EQ(s->objects.size(), 2u);
  EXPECT_EQ(s->objects[0].name, "MachineA");
  EXPECT_EQ(s->objects[1].name, "MachineB");  // found through its second URL
  // The missing Inline is one warning that names it and its line.
  ASSERT_EQ(diag.warningCount(), 1);
  const Diagnostic w = diag.warnings()[0];
  EXPECT_EQ(w.line, 5);
  EXPECT_NE(w.message.find("parts/missing_part.wrl"), std::string::npos) << w.message;
}

TEST(LoadVrml, AnInlineThatIncludesItselfIsAnError) {
  Diagnostics diag;
  auto s = load("tests/data/bad/self_inline.wrl", diag);
  ASSERT_FALSE(s);
  ASSERT_EQ(diag.errorCount(), 1);
  EXPECT_EQ(diag.firstError()->line, 3);
  EXPECT_NE(diag.firstError()->message.find("includes itself"), std::string::npos);
}

TEST(LoadVrml, ExternProtoFromALocalFile) {
  Diagnostics diag;
  auto s = load("tests/data/good/externproto_user.wrl", diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(diag.warningCount(), 0);
  ASSERT_EQ(s->objects.size(), 2u);
  EXPECT_EQ(s->objects[0].name, "Press_1");
  EXPECT_EQ(s->objects[1].name, "Press_2");
  EXPECT_EQ(s->triangleCount() % 2, 0u);  // two instances of one PROTO
  // Press_2's frame is 1 x 3 x 1 at x = 4: its box spans x in [3.5, 4.5].
  const Bounds3f b = s->bounds();
  EXPECT_NEAR(b.max.x, 4.5f, 1e-5);
  EXPECT_NEAR(b.min.y, 0.0f, 1e-5);
  bool red = false;
  for (const Material& m : s->materials)
    red |= std::fabs(m.diffuse.x - 0.8f) < 1e-6 && std::fabs(m.diffuse.y - 0.1f) < 1e-6;
  EXPECT_TRUE(red) << "the IS-mapped colour of Press_1 is missing";
}

// Files the reader has parsed, for the hook below (each root referenced once more).
std::vector<std::pair<std::string, SoNode*>> g_parsed;
std::string g_throw_after;  // the hook throws after parsing a path ending so

void recordAndMaybeThrow(const std::string& path, SoNode* root) {
  if (root) root->ref();
  g_parsed.push_back({path, root});
  if (!g_throw_after.empty() && path.size() >= g_throw_after.size() &&
      path.compare(path.size() - g_throw_after.size(), g_throw_after.size(), g_throw_after) == 0)
    throw std::runtime_error("thrown by the test after reading " + path);
}

bool hasSearchFolder(const std::string& dir) {
  const SbStringList& dirs = SoInput::getDirectories();
  for (int i = 0; i < dirs.getLength(); ++i)
    if (dir == dirs[i]->getString()) return true;
  return false;
}

TEST(LoadVrml, AnExceptionWhileReadingReleasesTheRootsTheSearchFolderAndTheExternProtoHook) {
  // std::bad_alloc is the exception a read can meet; the test-only hook stands in for it,
  // thrown after the top-level file is parsed: by then its EXTERNPROTO file has been read
  // (its root kept), Coin's EXTERNPROTO hook points at the reader's state and the file's
  // folder is first in Coin's search list.
  const std::string user = sourcePath("tests/data/good/externproto_user.wrl");
  const std::string folder = sourcePath("tests/data/good");
  SoDB::init();  // as the loader does (again: no-op), before asking Coin for its folders
  const int folders = SoInput::getDirectories().getLength();
  g_parsed.clear();
  g_throw_after = "externproto_user.wrl";
  g_vrml_parsed_hook = recordAndMaybeThrow;
  LoadOptions here;
  here.in_process = true;  // the hook and Coin's state are this process's
  {
    Diagnostics diag;
    EXPECT_THROW(loadScene(user, here, diag), std::runtime_error);
  }
  g_vrml_parsed_hook = nullptr;
  ASSERT_EQ(g_parsed.size(), 2u);
  EXPECT_NE(g_parsed[0].first.find("press_proto.wrl"), std::string::npos) << g_parsed[0].first;
  EXPECT_EQ(g_parsed[1].first, user);
  for (const auto& [path, root] : g_parsed) {
    ASSERT_NE(root, nullptr) << path;
    EXPECT_EQ(root->getRefCount(), 1) << path << ": the reader still holds it";
    root->unref();
  }
  // (Coin's ~SoInput also drops the folders added while it lived, so this held before the
  // guard too; the reader does not count on it.)
  EXPECT_EQ(SoInput::getDirectories().getLength(), folders);
  EXPECT_FALSE(hasSearchFolder(folder));

  // Coin's own EXTERNPROTO fetch is back: a read outside loadScene does not reach the
  // reader's dead state (before the guard it did: a heap-use-after-free under ASan, a
  // std::bad_alloc from the freed paths without), nor reads the PROTO through the hook.
  g_parsed.clear();
  g_throw_after.clear();
  g_vrml_parsed_hook = recordAndMaybeThrow;
  const std::string text = "#VRML V2.0 utf8\nEXTERNPROTO Press [ field SFColor colour field SFVec3f frame ] \"" + folder +
                           "/protos/press_proto.wrl#Press\"\nPress { }\n";
  SoInput in;
  in.setBuffer(text.data(), text.size());
  SoSeparator* root = SoDB::readAll(&in);
  EXPECT_NE(root, nullptr);
  if (root) {
    root->ref();
    root->unref();
  }
  EXPECT_TRUE(g_parsed.empty()) << "the reader's EXTERNPROTO hook was still installed";
  for (const auto& [path, r] : g_parsed)
    if (r) r->unref();
  g_vrml_parsed_hook = nullptr;

  // And the next load in this process reads its EXTERNPROTO as usual.
  Diagnostics diag;
  auto s = loadScene(user, here, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(s->objects.size(), 2u);
  EXPECT_EQ(diag.warningCount(), 0);
}

TEST(LoadVrml, AMessageQuotingTheFileWithALineNumberBeyondAnIntGivesTheRealLine) {
  // Coin quotes the File node's name in its error: "line 99999999999" in it is no line.
  Diagnostics diag;
  EXPECT_FALSE(load("tests/data/bad/file_named_like_a_line.iv", diag));
  ASSERT_EQ(diag.errorCount(), 1);
  EXPECT_EQ(diag.firstError()->line, 4);
  EXPECT_NE(diag.firstError()->message.find("\"line 99999999999.iv\" not found"), std::string::npos)
      << diag.firstError()->message;
}

TEST(LoadVrml, AMessageQuotingAVeryLongNameIsNoCrash) {
  // A 300,000-character File name in Coin's message (a recursive regex overflowed the stack on it).
  const auto dir = std::filesystem::temp_directory_path() / ("tourgen_test_long_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "long_name.iv").string();
  std::ofstream(path) << "#Inventor V2.1 ascii\nSeparator {\n File { name \"line " << std::string(300000, 'a')
                      << ".iv\" }\n Cube { }\n}\n";
  Diagnostics diag;
  EXPECT_FALSE(loadScene(path, {}, diag));
  ASSERT_EQ(diag.errorCount(), 1);
  EXPECT_EQ(diag.firstError()->line, 3);
  EXPECT_NE(diag.firstError()->message.find("not found"), std::string::npos) << diag.firstError()->message.substr(0, 200);
  EXPECT_LT(diag.firstError()->message.size(), 400u) << "the name is cut";
  std::filesystem::remove_all(dir);
}

TEST(LoadVrml, GzipCompressedFileGivesTheSameScene) {
  const auto dir = std::filesystem::temp_directory_path() / "tourgen_test_gzip";
  std::filesystem::create_directories(dir);
  const std::string wrz = (dir / "one_box.wrz").string();
  std::ifstream in(sourcePath("tests/data/good/one_box.wrl"), std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  gzFile gz = gzopen(wrz.c_str(), "wb9");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(gz);
  {  // it really is compressed
    std::ifstream f(wrz, std::ios::binary);
    unsigned char magic[2] = {0, 0};
    f.read(reinterpret_cast<char*>(magic), 2);
    EXPECT_EQ(magic[0], 0x1f);
    EXPECT_EQ(magic[1], 0x8b);
  }
  Diagnostics d1, d2;
  auto plain = load("tests/data/good/one_box.wrl", d1);
  auto packed = loadScene(wrz, {}, d2);
  ASSERT_TRUE(plain && packed);
  EXPECT_EQ(plain->positions, packed->positions);
  EXPECT_EQ(plain->normals, packed->normals);
  std::filesystem::remove_all(dir);
}

TEST(LoadVrml, UseInstancesAreSeparateObjectsOfOneName) {
  Diagnostics diag;
  auto s = load("tests/data/good/use_instances.wrl", diag);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->triangleCount(), 36u);
  ASSERT_EQ(s->objects.size(), 3u);
  for (const SceneObject& o : s->objects) EXPECT_EQ(o.name, "Rack");
  for (std::size_t t = 0; t < 36; ++t) EXPECT_EQ(s->object_ids[t], t / 12);
  EXPECT_NEAR(s->bounds().max.x, 6.5f, 1e-5);
}

TEST(LoadVrml, UpAxisZAndUnitsAreApplied) {
  Diagnostics diag;
  LoadOptions o;
  o.up = UpAxis::Z;
  o.metres_per_unit = 0.5;
  auto s = load("tests/data/good/one_box.wrl", diag, o);
  ASSERT_TRUE(s);
  // (x, y, z) of a Z-up file becomes (x, z, -y), then times 0.5.
  const Bounds3f b = s->bounds();
  expectVec(b.min, 4.5f, -2.5f, -0.5f);
  expectVec(b.max, 5.5f, -0.5f, 0.0f);
  expectVec(s->viewpoints[0].position, 5, 2.5f, -1);
  expectVec(s->lights[0].direction, 0, 0, 1);  // was -Y (down in a Z-up file: sideways)
  // The default view direction -Z becomes -Y: the viewpoint now looks down.
  expectVec(forwardOf(s->viewpoints[0]), 0, -1, 0, 1e-5f);
}

TEST(LoadVrml, LinesAndPointsAreCountedAndReported) {
  const auto dir = std::filesystem::temp_directory_path() / "tourgen_test_lines";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "mixed.wrl").string();
  std::ofstream(path) << "#VRML V2.0 utf8\n"
                         "Shape { geometry Box { } }\n"
                         "Shape { geometry IndexedLineSet { coord Coordinate { point [0 0 0, 1 0 0, 1 1 0] }"
                         " coordIndex [0 1 2 -1] } }\n"
                         "Shape { geometry PointSet { coord Coordinate { point [0 0 0, 1 0 0, 2 0 0] } } }\n";
  Diagnostics diag;
  auto s = loadScene(path, {}, diag);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->triangleCount(), 12u);
  ASSERT_EQ(diag.warningCount(), 2);
  EXPECT_NE(diag.warnings()[0].message.find("skipped 2 line segments"), std::string::npos)
      << diag.warnings()[0].message;
  EXPECT_NE(diag.warnings()[1].message.find("skipped 3 points"), std::string::npos)
      << diag.warnings()[1].message;
  std::filesystem::remove_all(dir);
}

TEST(LoadVrml, AUseOfANameDefinedAgainInsideItselfIsNoCycle) {
  // The USE names the inner, finished DEF A (a Box), not the outer Group still being read
  // (Castle's graz.wrl does this): 2 Boxes, 24 triangles.
  const test::ScratchDir dir("redef");
  Diagnostics diag;
  auto s = loadScene(dir.write("redef.wrl", "#VRML V2.0 utf8\nDEF A Group { children [ DEF A Shape { geometry Box { } }\n"
                                            "  Transform { translation 3 0 0 children USE A } ] }\n"),
                     {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(s->triangleCount(), 24u);
  Diagnostics dx;
  auto x = loadScene(dir.write("redef.x3d", "<X3D><Scene><Group DEF='A'><Shape DEF='A'><Box/></Shape>\n"
                                            "<Transform translation='3 0 0'><Shape USE='A'/></Transform></Group></Scene></X3D>\n"),
                     {}, dx);
  ASSERT_TRUE(x) << formatDiagnostic(*dx.firstError());
  EXPECT_EQ(x->triangleCount(), 24u);
}

TEST(LoadVrml, ParseErrorsCarryTheLine) {
  struct Case {
    const char* file;
    int line;
    const char* words;
  } cases[] = {
      {"tests/data/bad/undefined_use.wrl", 5, "Pallet"},
      {"tests/data/bad/use_inside_own_def.wrl", 6, "USE Rack is inside the node DEF Rack names"},
      {"tests/data/bad/lineset_without_coordinate.wrl", 3, "IndexedLineSet in \"Cross\": has a coordIndex but no Coordinate"},
      {"tests/data/bad/lineset_index_out_of_range.wrl", 3, "coordIndex[0] = 0 is out of range (its Coordinate has 0 entries)"},
      {"tests/data/bad/bad_field_value.wrl", 3, "size"},
      {"tests/data/bad/wrong_header.wrl", 1, "#VRML V2.0 utf8"},
      {"tests/data/bad/nan_coordinates.wrl", 4, "point"},
  };
  for (const Case& c : cases) {
    Diagnostics diag;
    EXPECT_FALSE(load(c.file, diag)) << c.file;
    ASSERT_EQ(diag.errorCount(), 1) << c.file;
    EXPECT_EQ(diag.firstError()->line, c.line) << c.file;
    EXPECT_NE(diag.firstError()->message.find(c.words), std::string::npos)
        << c.file << ": " << diag.firstError()->message;
  }
}

TEST(LoadVrml, HugeCoordinatesAreRejectedNamingTheObject) {
  Diagnostics diag;
  EXPECT_FALSE(load("tests/data/bad/huge_coordinates.wrl", diag));
  ASSERT_EQ(diag.errorCount(), 1);
  EXPECT_NE(diag.firstError()->message.find("FarAway"), std::string::npos);
}

TEST(LoadVrml, ClosedPrimitivesAndGeneratedSolidFacesAreOneSidedAndFaceTheirFront) {
  Diagnostics diag;
  auto s = load("tests/data/good/sidedness.wrl", diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  ASSERT_EQ(s->one_sided.size(), s->triangleCount());
  const std::map<std::string, bool> expected = {{"Closed", true},        {"Mirrored", true},     {"WholeCylinder", true},
                                                {"OpenCylinder", false}, {"SolidFace", true},    {"ClockwiseFace", true},
                                                {"TwoSidedFace", false}, {"OwnNormals", false}};
  const std::map<std::string, float> centre_x = {{"Closed", 0}, {"Mirrored", 3}, {"WholeCylinder", 6}};
  std::map<std::string, int> seen;
  for (std::size_t t = 0; t < s->triangleCount(); ++t) {
    const std::string& name = s->objects[s->object_ids[t]].name;
    ASSERT_TRUE(expected.count(name)) << name;
    ++seen[name];
    EXPECT_EQ(s->one_sided[t] != 0, expected.at(name)) << name;
    const float* p = &s->positions[9 * t];
    const float* n = &s->normals[9 * t];
    const float e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]}, e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
    const float g[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    if (!s->one_sided[t] || g[0] * g[0] + g[1] * g[1] + g[2] * g[2] < 1e-12f) continue;
    // Counter-clockwise seen from the side the normals face...
    EXPECT_GT(g[0] * (n[0] + n[3] + n[6]) + g[1] * (n[1] + n[4] + n[7]) + g[2] * (n[2] + n[5] + n[8]), 0) << name;
    // ... which is the outside of a closed primitive, mirrored or not.
    if (centre_x.count(name)) {
      const float c[3] = {(p[0] + p[3] + p[6]) / 3 - centre_x.at(name), (p[1] + p[4] + p[7]) / 3, (p[2] + p[5] + p[8]) / 3};
      EXPECT_GT(g[0] * c[0] + g[1] * c[1] + g[2] * c[2], 0) << name;
    }
    // A flat face's front is the side its ccw field names.
    if (name == "SolidFace") {
      EXPECT_GT(g[2], 0);
    }
    if (name == "ClockwiseFace") {
      EXPECT_LT(g[2], 0);
    }
  }
  EXPECT_EQ(seen.size(), expected.size());
}

// ---- Issue 31: work estimated before it is done, indices read exactly ----------------

/// A VRML97 file of `levels` nested PROTOs, each instancing the one before `fan` times
/// (L0 is one Sphere); the file places the last `fan` times: fan^levels spheres.
std::string nestedProtos(int levels, int fan) {
  std::string t = "#VRML V2.0 utf8\nPROTO L0 [] { Shape { geometry Sphere { } } }\n";
  for (int k = 1; k < levels; ++k) {
    t += "PROTO L" + std::to_string(k) + " [] { Group { children [";
    for (int i = 0; i < fan; ++i) t += " L" + std::to_string(k - 1) + " { }";
    t += " ] } }\n";
  }
  for (int i = 0; i < fan; ++i) t += "L" + std::to_string(levels - 1) + " { } ";
  return t + "\n";
}

/// The first error's message, or "(no error)".
std::string firstErrorOf(const Diagnostics& d) { return d.firstError() ? formatDiagnostic(*d.firstError()) : "(no error)"; }

/// The warning whose message holds `part`; nullptr if none.
const Diagnostic* warningWith(const Diagnostics& d, const std::string& part) {
  for (const Diagnostic& w : d.items())
    if (w.severity == Severity::Warning && w.message.find(part) != std::string::npos) return &w;
  return nullptr;
}

/// A memory budget of 512 MB and a load timeout of 30 s for one test (the defaults after).
struct Limits {
  Limits() {
    setMemoryBudgetBytes(std::uint64_t(512) << 20);
    setLoadTimeoutSeconds(30);
  }
  ~Limits() {
    setMemoryBudgetBytes(0);
    setLoadTimeoutSeconds(0);
  }
};

TEST(LoadVrml, ANestedProtoBombIsRefusedFromItsTextBeforeParsing) {
  // 9 levels of 10: 10^9 spheres from 640 bytes (Coin took 65 s and 11.9 GB, then crashed).
  const test::ScratchDir scratch("proto_bomb");
  const std::string path = scratch.write("bomb.wrl", nestedProtos(9, 10));
  const Limits limits;  // a reader that did parse it stops at 512 MB (the old one crashed there)
  Diagnostics d;
  EXPECT_FALSE(loadScene(path, {}, d));
  ASSERT_EQ(d.errorCount(), 1) << firstErrorOf(d);
  EXPECT_EQ(d.firstError()->line, 10) << firstErrorOf(d);  // PROTO L8, whose one instance makes 3.2e8 nodes
  EXPECT_NE(d.firstError()->message.find("about 3.22e+09 nodes (one instance of PROTO L8, line 10, makes 3.22e+08)"),
            std::string::npos)
      << firstErrorOf(d);
  EXPECT_NE(d.firstError()->message.find("refused as an instancing bomb before parsing"), std::string::npos);
  // A model that instances PROTOs as a factory does loads: 3 levels of 10 (1,000 spheres).
  Diagnostics ok;
  auto s = loadScene(scratch.write("fine.wrl", nestedProtos(3, 10)), {}, ok);
  ASSERT_TRUE(s) << firstErrorOf(ok);
  EXPECT_GT(s->triangleCount(), 1000u);
}

TEST(LoadVrml, ANestedProtoBombInAnExternProtoFileIsCountedToo) {
  // The PROTOs in another file, instanced 10 times here through an EXTERNPROTO.
  const test::ScratchDir scratch("externproto_bomb");
  const std::string lib = nestedProtos(9, 10);
  scratch.write("lib.wrl", lib.substr(0, lib.find("\nL8 {")) + "\n");  // the PROTOs alone: none instanced there
  std::string model = "#VRML V2.0 utf8\nEXTERNPROTO Big [ ] \"lib.wrl#L8\"\n";
  for (int i = 0; i < 10; ++i) model += "Big { }\n";
  const Limits limits;
  Diagnostics d;
  EXPECT_FALSE(loadScene(scratch.write("model.wrl", model), {}, d));
  ASSERT_EQ(d.errorCount(), 1) << firstErrorOf(d);
  EXPECT_NE(d.firstError()->message.find("about 3.22e+09 nodes (one instance of EXTERNPROTO Big makes 3.22e+08)"),
            std::string::npos)
      << firstErrorOf(d);
  EXPECT_NE(d.firstError()->message.find("refused as an instancing bomb before parsing"), std::string::npos);
}

TEST(LoadVrml, TheX3dProtoInstanceBombIsRefusedAtItsProtoDeclare) {
  // The same bomb in X3D's XML encoding (took 4.3 GB in 15 s).
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Immersive\" version=\"3.3\">\n<Scene>\n"
                  "<ProtoDeclare name=\"L0\"><ProtoBody><Shape><Sphere/></Shape></ProtoBody></ProtoDeclare>\n";
  for (int k = 1; k < 9; ++k) {
    x += "<ProtoDeclare name=\"L" + std::to_string(k) + "\"><ProtoBody><Group>";
    for (int i = 0; i < 10; ++i) x += "<ProtoInstance name=\"L" + std::to_string(k - 1) + "\"/>";
    x += "</Group></ProtoBody></ProtoDeclare>\n";
  }
  for (int i = 0; i < 10; ++i) x += "<ProtoInstance name=\"L8\"/>";
  x += "\n</Scene>\n</X3D>\n";
  const test::ScratchDir scratch("x3d_proto_bomb");
  const Limits limits;
  Diagnostics d;
  EXPECT_FALSE(loadScene(scratch.write("bomb.x3d", x), {}, d));
  ASSERT_EQ(d.errorCount(), 1) << firstErrorOf(d);
  EXPECT_NE(d.firstError()->message.find("refused as an instancing bomb before parsing"), std::string::npos)
      << firstErrorOf(d);
  EXPECT_EQ(d.firstError()->line, 12) << firstErrorOf(d);  // <ProtoDeclare name="L8">, in the X3D file
  EXPECT_NE(d.firstError()->message.find("one instance of PROTO L8, line 12,"), std::string::npos) << firstErrorOf(d);
}

/// Files f0 .. f<n-1>: each inlines the next `uses` times; the last is one Box.
void writeInlineChain(const test::ScratchDir& scratch, int n, int uses) {
  for (int k = 0; k < n; ++k) {
    std::string t = "#VRML V2.0 utf8\n";
    if (k == n - 1) t += "Shape { geometry Box { } }\n";
    else
      for (int i = 0; i < uses; ++i)
        t += "Transform { translation " + std::to_string(2 * i) + " 0 0 children Inline { url \"f" +
             std::to_string(k + 1) + ".wrl\" } }\n";
    scratch.write("f" + std::to_string(k) + ".wrl", t);
  }
}

TEST(LoadVrml, AFileInlinedManyTimesIsReadOnceAndInstanced) {
  const test::ScratchDir scratch("inline_dag");
  LoadOptions here;
  here.in_process = true;
  g_vrml_parsed_hook = recordAndMaybeThrow;
  {  // 3 files, each inlining the next 4 times: 16 boxes, and each file parsed once (was 1 + 4 + 16)
    writeInlineChain(scratch, 3, 4);
    g_parsed.clear();
    Diagnostics d;
    auto s = loadScene((scratch.dir / "f0.wrl").string(), here, d);
    ASSERT_TRUE(s) << firstErrorOf(d);
    EXPECT_EQ(s->triangleCount(), 16u * 12u);
    // Boxes of 2 m at x = 0, 2, .., 12 (0, 2, 4, 6 in f0 plus the same in f1): from -1 to 13.
    EXPECT_NEAR(s->bounds().max.x - s->bounds().min.x, 14.0f, 1e-5f) << "the 16 boxes are not where 4 x 4 placements put them";
    EXPECT_EQ(g_parsed.size(), 3u);
  }
  {  // 14 files: 4^13 = 67 million boxes. Each file read once, then refused by the estimate.
    writeInlineChain(scratch, 14, 4);
    g_parsed.clear();
    // A 15th parse throws (the old reader went on to 89 million).
    g_vrml_parsed_hook = [](const std::string& path, SoNode* root) {
      recordAndMaybeThrow(path, root);
      if (g_parsed.size() > 14) throw std::runtime_error("a file was parsed again: " + path);
    };
    Diagnostics d;
    bool refused = false;
    try {
      refused = !loadScene((scratch.dir / "f0.wrl").string(), here, d);
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
    EXPECT_EQ(g_parsed.size(), 14u);
    EXPECT_TRUE(refused);
    EXPECT_NE(firstErrorOf(d).find("refused as an instancing bomb"), std::string::npos) << firstErrorOf(d);
  }
  g_vrml_parsed_hook = nullptr;
  for (auto& [path, root] : g_parsed)
    if (root) root->unref();
  g_parsed.clear();
}

TEST(LoadVrml, AnInventorFileIsReadAsAnInlineIsOnceAndThroughTheSameChecks) {
  const test::ScratchDir scratch("inventor_file");
  scratch.write("part.iv", "#Inventor V2.1 ascii\nCube { }\n");
  const std::string model = scratch.write("model.iv", "#Inventor V2.1 ascii\nSeparator {\n File { name \"part.iv\" }\n"
                                                      " Translation { translation 3 0 0 }\n File { name \"part.iv\" }\n}\n");
  LoadOptions here;
  here.in_process = true;
  g_parsed.clear();
  g_vrml_parsed_hook = recordAndMaybeThrow;
  Diagnostics d;
  auto s = loadScene(model, here, d);
  g_vrml_parsed_hook = nullptr;
  ASSERT_TRUE(s) << firstErrorOf(d);
  EXPECT_EQ(s->triangleCount(), 24u);  // the cube twice
  EXPECT_NEAR(s->bounds().max.x, 4.0f, 1e-5f);
  ASSERT_EQ(g_parsed.size(), 2u) << "part.iv was not read by tourgen's reader, or read twice";
  EXPECT_NE(g_parsed[0].first.find("part.iv"), std::string::npos);  // done first: inside the model's read
  EXPECT_NE(g_parsed[1].first.find("model.iv"), std::string::npos);
  for (auto& [path, root] : g_parsed)
    if (root) root->unref();
  g_parsed.clear();
  {  // its file's indices are checked as the model's are, at its own line
    const std::string bad = scratch.write("bad.iv", "#Inventor V2.1 ascii\nCoordinate3 { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
                                                    "IndexedFaceSet { coordIndex [ 0 1 4294967298 -1 ] }\n");
    (void)bad;
    Diagnostics e;
    EXPECT_FALSE(loadScene(scratch.write("uses_bad.iv", "#Inventor V2.1 ascii\nSeparator {\n File { name \"bad.iv\" }\n}\n"), {}, e));
    ASSERT_EQ(e.errorCount(), 1) << firstErrorOf(e);
    EXPECT_NE(e.firstError()->file.find("bad.iv"), std::string::npos) << firstErrorOf(e);
    EXPECT_EQ(e.firstError()->line, 3) << firstErrorOf(e);
    EXPECT_NE(e.firstError()->message.find("\"4294967298\" is not an index"), std::string::npos) << firstErrorOf(e);
  }
  {  // a File that names itself is a cycle, refused at its line
    Diagnostics e;
    EXPECT_FALSE(loadScene(scratch.write("self.iv", "#Inventor V2.1 ascii\nSeparator {\n Cube { }\n File { name \"self.iv\" }\n}\n"),
                           {}, e));
    ASSERT_EQ(e.errorCount(), 1) << firstErrorOf(e);
    EXPECT_EQ(e.firstError()->line, 4) << firstErrorOf(e);
    EXPECT_NE(e.firstError()->message.find("includes itself"), std::string::npos) << firstErrorOf(e);
  }
}

TEST(LoadVrml, ATextOfMoreThanTenThousandCharactersIsRefusedAtItsLine) {
  const test::ScratchDir scratch("long_text");
  const std::string path = scratch.write("text.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nShape {\n geometry Text { string [ \"hello\" \"" +
                                                         std::string(10000, 'A') + "\" ] }\n}\n");
  Diagnostics d;
  EXPECT_FALSE(loadScene(path, {}, d));
  ASSERT_EQ(d.errorCount(), 1) << firstErrorOf(d);
  EXPECT_EQ(d.firstError()->line, 4);
  EXPECT_NE(d.firstError()->message.find("Text holds 10005 characters in its 2 strings, more than 10000"), std::string::npos)
      << firstErrorOf(d);
  Diagnostics ok;  // a label loads
  EXPECT_TRUE(loadScene(scratch.write("label.wrl", "#VRML V2.0 utf8\nShape { geometry Text { string \"Press 1\" } }\n"), {}, ok))
      << firstErrorOf(ok);
}

/// A face set on the points (0 0 0) (1 0 0) (0 1 0) with `coord_index` on line 3.
/// `box`: a Box on the next line too (a model of no triangles at all is refused).
std::string faceSet(const std::string& coord_index, const std::string& more = "", bool box = false) {
  return "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
         "  coordIndex [ " + coord_index + " ]" + more + " } }\n" + (box ? "Shape { geometry Box { } }\n" : "");
}

TEST(LoadVrml, FacesOfFewerThanThreeIndicesAreDroppedWithAWarning) {
  const test::ScratchDir scratch("short_faces");
  {  // [ 0 1 -1 ]: Coin read a third vertex from outside the array (y = 9.1e-44)
    Diagnostics d;
    auto s = loadScene(scratch.write("two.wrl", faceSet("0 1 -1", "", true)), {}, d);
    ASSERT_TRUE(s) << firstErrorOf(d);
    EXPECT_EQ(s->triangleCount(), 12u);  // the Box's
    const Diagnostic* w = warningWith(d, "dropped 1 face of fewer than 3 indices in 1 IndexedFaceSet");
    ASSERT_TRUE(w) << (d.items().empty() ? "(none)" : formatDiagnostic(d.items()[0]));
    EXPECT_EQ(w->line, 3);
  }
  {  // [ -1 -1 -1 ]: crashed the reader's child
    Diagnostics d;
    auto s = loadScene(scratch.write("empty.wrl", faceSet("-1 -1 -1", "", true)), {}, d);
    ASSERT_TRUE(s) << firstErrorOf(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    EXPECT_TRUE(warningWith(d, "dropped 3 faces of fewer than 3 indices")) << d.items().size();
  }
  {  // The faces kept keep their own per-face colours: red, (dropped: green), blue.
    Diagnostics d;
    auto s = loadScene(scratch.write("colours.wrl",
                                     faceSet("0 1 2 -1 0 1 -1 2 1 0", "\n  color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] } "
                                                                      "colorPerVertex FALSE solid FALSE")),
                       {}, d);
    ASSERT_TRUE(s) << firstErrorOf(d);
    ASSERT_EQ(s->triangleCount(), 2u);
    std::vector<Vec3f> colours;
    for (std::size_t t = 0; t < 2; ++t) colours.push_back(s->materials.at(s->material_ids[t]).diffuse);
    EXPECT_NEAR(colours[0].x, 1, 1e-6);
    EXPECT_NEAR(colours[0].z, 0, 1e-6);
    EXPECT_NEAR(colours[1].x, 0, 1e-6);
    EXPECT_NEAR(colours[1].y, 0, 1e-6) << "the second face took the dropped face's green";
    EXPECT_NEAR(colours[1].z, 1, 1e-6);
    for (float c : s->positions) EXPECT_TRUE(c == 0 || c == 1) << c;  // every vertex is one of the file's
  }
  {  // An IndexedLineSet of [ -1 -1 -1 ]: Coin made a segment of it from outside the array.
    Diagnostics d;
    auto s = loadScene(scratch.write("lines.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nShape { geometry IndexedLineSet {"
                                                  " coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n coordIndex [ -1 -1 -1 ] } }\n"),
                       {}, d);
    ASSERT_TRUE(s) << firstErrorOf(d);
    EXPECT_TRUE(warningWith(d, "dropped 3 polylines of fewer than 2 indices in 1 IndexedLineSet"));
    EXPECT_FALSE(warningWith(d, "line segment")) << "a segment was made of no indices";
  }
}

TEST(LoadVrml, IndicesBeyondThirtyTwoBitsAreRefusedWithTheFilesOwnNumberAndLine) {
  // Coin kept the low 32 bits: 4294967295 and 99999999999999999999 became -1, 4294967298
  // became 2, and 99999999999 was reported as 1215752191.
  const test::ScratchDir scratch("wide_indices");
  for (const char* value : {"4294967295", "99999999999999999999", "4294967298", "99999999999", "-2147483649", "1.5"}) {
    Diagnostics d;
    EXPECT_FALSE(loadScene(scratch.write("wide.wrl", faceSet(std::string("0 1 ") + value + " -1")), {}, d)) << value;
    ASSERT_EQ(d.errorCount(), 1) << value;
    EXPECT_EQ(d.firstError()->line, 3) << value;
    EXPECT_NE(d.firstError()->message.find(std::string("IndexedFaceSet coordIndex[2] = \"") + value + "\" is not an index"),
              std::string::npos)
        << firstErrorOf(d);
  }
  {  // Within 32 bits but past the Coordinate: the number and its line (an unnamed shape had line 0).
    Diagnostics d;
    EXPECT_FALSE(loadScene(scratch.write("past.wrl", faceSet("0 1 2 -1 0 2\n 7 -1")), {}, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_EQ(d.firstError()->line, 4) << firstErrorOf(d);
    EXPECT_NE(d.firstError()->message.find("coordIndex[6] = 7 is out of range (its Coordinate has 3 entries)"),
              std::string::npos)
        << firstErrorOf(d);
  }
  Diagnostics ok;  // hexadecimal SFInt32 values are VRML97's too
  EXPECT_TRUE(loadScene(scratch.write("hex.wrl", faceSet("0x0 0x1 0x2 -1")), {}, ok)) << firstErrorOf(ok);
}

}  // namespace
}  // namespace tourgen
