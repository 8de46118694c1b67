// Formats through assimp: OBJ+MTL, STL (Z-up), glTF node transforms and cameras.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/stat.h>
#include <iterator>
#include <filesystem>
#include <fstream>

#include <cmath>

#include "test_paths.h"
#include "tourgen/base/limits.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

using test::sourcePath;

void expectVec(const Vec3f& v, float x, float y, float z, float tol = 1e-5f) {
  EXPECT_NEAR(v.x, x, tol);
  EXPECT_NEAR(v.y, y, tol);
  EXPECT_NEAR(v.z, z, tol);
}

TEST(LoadAssimp, ObjWithMtlIsTriangulatedWithItsMaterialAndOutwardNormals) {
  Diagnostics diag;
  auto s = loadScene(sourcePath("tests/data/good/box.obj"), {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(s->format, "Wavefront OBJ");
  EXPECT_EQ(s->triangleCount(), 12u);  // six quads
  expectVec(s->bounds().min, 0, 0, 0);
  expectVec(s->bounds().max, 1, 1, 1);
  ASSERT_EQ(s->materials.size(), 1u);
  expectVec(s->materials[0].diffuse, 0.25f, 0.5f, 0.75f);
  ASSERT_EQ(s->objects.size(), 1u);
  EXPECT_NE(s->objects[0].name.find("Cube"), std::string::npos) << s->objects[0].name;
  for (std::size_t t = 0; t < s->triangleCount(); ++t) {
    const float* p = &s->positions[9 * t];
    const float* n = &s->normals[9 * t];
    const float c[3] = {(p[0] + p[3] + p[6]) / 3 - 0.5f, (p[1] + p[4] + p[7]) / 3 - 0.5f,
                        (p[2] + p[5] + p[8]) / 3 - 0.5f};
    EXPECT_GT(c[0] * n[0] + c[1] * n[1] + c[2] * n[2], 0) << "triangle " << t;
  }
}

TEST(LoadAssimp, ATexturedMeshWithoutTextureCoordinatesIsAWarningNamingItAndDrawnUntextured) {
  // "Poster" has vt coordinates, "Crate" (the same material) has none.
  Diagnostics diag;
  const std::string path = sourcePath("tests/data/good/textured_without_uv.obj");
  auto s = loadScene(path, {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  ASSERT_EQ(s->triangleCount(), 4u);
  ASSERT_EQ(s->objects.size(), 2u);
  ASSERT_TRUE(s->has_uvs);
  std::vector<Diagnostic> about_uv;
  for (const Diagnostic& d : diag.warnings())
    if (d.message.find("texture coordinates") != std::string::npos) about_uv.push_back(d);
  ASSERT_EQ(about_uv.size(), 1u) << "one warning, for Crate only";
  EXPECT_EQ(about_uv[0].file, path);
  EXPECT_NE(about_uv[0].message.find("object \"Crate\""), std::string::npos) << about_uv[0].message;
  EXPECT_NE(about_uv[0].message.find("checker.png"), std::string::npos) << about_uv[0].message;
  EXPECT_NE(about_uv[0].message.find("2 triangles are drawn untextured"), std::string::npos) << about_uv[0].message;
  // Poster keeps the texture, Crate has the same material without it (not the texture
  // sampled at uv (0, 0)).
  for (std::size_t t = 0; t < s->triangleCount(); ++t) {
    const std::string& object = s->objects[s->object_ids[t]].name;
    const Material& m = s->materials[s->material_ids[t]];
    EXPECT_EQ(m.diffuse.x, 1.0f);
    if (object == "Poster")
      EXPECT_NE(m.texture_file.find("checker.png"), std::string::npos) << "triangle " << t;
    else
      EXPECT_EQ(m.texture_file, "") << "triangle " << t << " of " << object;
  }
  EXPECT_EQ(s->materials.size(), 2u);
}

TEST(LoadAssimp, AWarningQuotingALineNumberBeyondAnIntIsNoCrash) {
  // assimp's warning quotes the material name "line 99999999999"; that is no line.
  Diagnostics diag;
  auto s = loadScene(sourcePath("tests/data/good/material_named_like_a_line.obj"), {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(s->triangleCount(), 1u);
  bool quoted = false;
  for (const Diagnostic& d : diag.warnings()) {
    quoted |= d.message.find("line 99999999999") != std::string::npos;
    EXPECT_EQ(d.line, 0) << d.message;
  }
  EXPECT_TRUE(quoted) << "assimp's warning about the material is reported";
}

TEST(LoadAssimp, StlIsZUpUnlessToldOtherwise) {
  Diagnostics diag;
  auto zup = loadScene(sourcePath("tests/data/good/tall_zup.stl"), {}, diag);
  ASSERT_TRUE(zup);
  EXPECT_NEAR(zup->bounds().max.y, 3.0f, 1e-6);  // the file's z = 3 is up
  LoadOptions y;
  y.up = UpAxis::Y;
  auto yup = loadScene(sourcePath("tests/data/good/tall_zup.stl"), y, diag);
  ASSERT_TRUE(yup);
  EXPECT_NEAR(yup->bounds().max.y, 0.0f, 1e-6);
  EXPECT_NEAR(yup->bounds().max.z, 3.0f, 1e-6);
}

TEST(LoadAssimp, GltfNodeTransformsInstancesAndCamera) {
  Diagnostics diag;
  auto s = loadScene(sourcePath("tests/data/good/two_triangles.gltf"), {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  ASSERT_EQ(s->triangleCount(), 2u);  // one mesh placed by two nodes
  ASSERT_EQ(s->objects.size(), 2u);
  EXPECT_EQ(s->objects[0].name, "TriA");
  EXPECT_EQ(s->objects[1].name, "TriB");
  // TriA: (0,0,0) (1,0,0) (0,2,0) moved to z = -10; TriB: scaled by 2, moved to x = 5.
  const float* a = &s->positions[0];
  const float* b = &s->positions[9];
  EXPECT_FLOAT_EQ(a[8], -10.0f);
  EXPECT_FLOAT_EQ(a[7], 2.0f);
  EXPECT_FLOAT_EQ(b[3], 7.0f);
  EXPECT_FLOAT_EQ(b[7], 4.0f);
  ASSERT_EQ(s->materials.size(), 1u);  // assimp's unused default material is not counted
  expectVec(s->materials[0].diffuse, 0.1f, 0.2f, 0.3f);
  ASSERT_EQ(s->viewpoints.size(), 1u);
  expectVec(s->viewpoints[0].position, 0, 1, 5);
  EXPECT_NEAR(s->viewpoints[0].angle_rad, 0.0f, 1e-6);  // looks down -Z
  EXPECT_NEAR(s->viewpoints[0].field_of_view_rad, 0.8f, 1e-5);  // yfov, aspect 1
}

TEST(LoadAssimp, AGltfReadingFilesOutsideItsFolderIsRefusedUnlessTheAssetRootHoldsThem) {
  // A buffer URI "../../../../../../etc/passwd" was read as vertex data (then with a warning).
  // Now the file is not opened: the model has no geometry without it, so one error names it.
  const test::ScratchDir scratch("gltf_outside");
  const std::filesystem::path& dir = scratch.dir;
  std::filesystem::create_directories(dir / "model");
  std::ifstream in(sourcePath("tests/data/good/two_triangles.gltf"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string data_uri = "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAEAAAAAA";
  const std::size_t at = text.find(data_uri);
  ASSERT_NE(at, std::string::npos);
  {  // the same 36 bytes, one folder up
    const unsigned char bytes[36] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80, 0x3f, 0, 0,
                                     0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x40, 0, 0};
    std::ofstream(dir / "triangle.bin", std::ios::binary).write(reinterpret_cast<const char*>(bytes), sizeof bytes);
  }
  std::string outside = text, inside = text;
  outside.replace(at, data_uri.size(), "../triangle.bin");
  std::filesystem::copy_file(dir / "triangle.bin", dir / "model" / "triangle.bin");
  inside.replace(at, data_uri.size(), "./sub/../triangle.bin");
  std::ofstream(dir / "model" / "outside.gltf") << outside;
  std::ofstream(dir / "model" / "inside.gltf") << inside;
  Diagnostics d1, d2, d3;
  EXPECT_FALSE(loadScene((dir / "model" / "outside.gltf").string(), {}, d1));
  ASSERT_EQ(d1.errorCount(), 1);
  EXPECT_EQ(d1.firstError()->message.rfind("buffer 0 \"../triangle.bin\" lies outside the model's folder ", 0), 0u)
      << d1.firstError()->message;
  EXPECT_NE(d1.firstError()->message.find("--asset-root"), std::string::npos) << d1.firstError()->message;
  LoadOptions with_root;  // the folder above as the asset root: the buffer is inside it
  with_root.asset_root = dir.string();
  auto s = loadScene((dir / "model" / "outside.gltf").string(), with_root, d3);
  ASSERT_TRUE(s) << formatDiagnostic(*d3.firstError());
  EXPECT_EQ(s->triangleCount(), 2u);
  EXPECT_EQ(d3.warningCount(), 0);
  auto t = loadScene((dir / "model" / "inside.gltf").string(), {}, d2);
  ASSERT_TRUE(t) << formatDiagnostic(*d2.firstError());
  EXPECT_EQ(d2.warningCount(), 0) << "./sub/../ stays inside: " << formatDiagnostic(d2.warnings()[0]);
}

TEST(LoadAssimp, X3dGoesThroughOurFrontEndInBothEncodingsAndTheBinaryOneIsRefused) {
  // Not through assimp: its X3D importer drops USE instances and aborts on Inline.
  Diagnostics diag;
  auto s = loadScene(test::sourcePath("tests/data/good/hello.x3d"), {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  EXPECT_EQ(s->format, "X3D");
  EXPECT_EQ(s->triangleCount(), 12u);
  const test::ScratchDir scratch("x3dv");
  const std::filesystem::path& dir = scratch.dir;
  std::ofstream(dir / "m.x3dv") << "#X3D V3.2 utf8\nPROFILE Interchange\nShape { geometry Box { } }\n";
  Diagnostics d2;
  auto c = loadScene((dir / "m.x3dv").string(), {}, d2);
  ASSERT_TRUE(c) << formatDiagnostic(*d2.firstError());
  EXPECT_EQ(c->format, "X3D");
  EXPECT_EQ(c->triangleCount(), 12u);
  std::ofstream(dir / "m.x3db") << "X3D binary";
  Diagnostics d3;
  EXPECT_FALSE(loadScene((dir / "m.x3db").string(), {}, d3));
  ASSERT_EQ(d3.errorCount(), 1);
  EXPECT_NE(d3.firstError()->message.find("binary encoding (.x3db) is not read"), std::string::npos);
}

TEST(LoadAssimp, AMaterialLibraryThatIsAFifoIsNotOpened) {
  // assimp's OBJ importer fopen()ed its mtllib and waited on the FIFO until the load timeout.
  const test::ScratchDir scratch("obj_fifo");
  ASSERT_EQ(::mkfifo((scratch.dir / "pipe.mtl").c_str(), 0600), 0);
  const std::string obj = scratch.write("tri.obj", "mtllib pipe.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  setLoadTimeoutSeconds(10);
  Diagnostics d;
  auto s = loadScene(obj, {}, d);
  setLoadTimeoutSeconds(0);
  ASSERT_TRUE(s) << (d.firstError() ? formatDiagnostic(*d.firstError()) : "");
  EXPECT_EQ(s->triangleCount(), 1u);
  bool said = false;
  for (const Diagnostic& w : d.items())
    said |= w.message.find("the file \"pipe.mtl\" names a FIFO, not a regular file: not read") != std::string::npos;
  EXPECT_TRUE(said) << (d.items().empty() ? "(no diagnostics)" : formatDiagnostic(d.items()[0]));
}

}  // namespace
}  // namespace tourgen
