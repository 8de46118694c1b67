// The loader's acceptance corpus: every model in ../shared/models-external loads, with
// triangle counts and bounding boxes checked against independent routes:
//  * VRML97: the triangle counts and boxes published in models-external/README.md
//    (measured there by the corpus's maintainers), and Coin's SoGetBoundingBoxAction
//    on the file as Coin reads it: it bounds the exact solids (and lines, points and
//    animation), so our vertex box must lie inside it. (SoGetPrimitiveCountAction is
//    no reference: it estimates Cylinder/Cone/Sphere counts at another complexity.)
//  * assimp formats: assimp with aiProcess_PreTransformVertices (assimp flattens the
//    node hierarchy itself) instead of our own node walk.
// Skips with a message when ../shared is absent.
#include <gtest/gtest.h>

#include <Inventor/SbViewportRegion.h>
#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/actions/SoGetBoundingBoxAction.h>
#include <Inventor/nodes/SoSeparator.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test_paths.h"
#include "twins.h"
#include "tourgen/scene/load.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

struct Reference {
  std::size_t triangles = 0;
  Bounds3f bounds;
};

Reference coinReference(const std::string& path) {
  SoDB::init();
  SoInput in;
  EXPECT_TRUE(in.openFile(path.c_str())) << path;
  SoSeparator* root = SoDB::readAll(&in);
  EXPECT_NE(root, nullptr) << path;
  Reference r;
  if (!root) return r;
  root->ref();
  SoGetBoundingBoxAction bba(SbViewportRegion(640, 480));
  bba.apply(root);
  const SbBox3f box = bba.getBoundingBox();
  r.bounds.min = {box.getMin()[0], box.getMin()[1], box.getMin()[2]};
  r.bounds.max = {box.getMax()[0], box.getMax()[1], box.getMax()[2]};
  root->unref();
  return r;
}

Reference assimpReference(const std::string& path) {
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(path, aiProcess_Triangulate | aiProcess_PreTransformVertices);
  EXPECT_NE(s, nullptr) << path << ": " << imp.GetErrorString();
  Reference r;
  if (!s) return r;
  for (unsigned m = 0; m < s->mNumMeshes; ++m) {
    const aiMesh* mesh = s->mMeshes[m];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      if (mesh->mFaces[f].mNumIndices != 3) continue;
      ++r.triangles;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& v = mesh->mVertices[mesh->mFaces[f].mIndices[k]];
        r.bounds.extend({v.x, v.y, v.z});
      }
    }
  }
  return r;
}

std::string ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// Triangle counts published in models-external/README.md (Coin or assimp, after instancing).
const std::map<std::string, std::size_t> kPublishedTriangles = {
    {"kicad-packages3d/Package_TO_SOT_THT.3dshapes/TO-220-3_Vertical.wrl", 280},
    {"kicad-packages3d/Package_QFP.3dshapes/LQFP-48_7x7mm_P0.5mm.wrl", 6978},
    {"kicad-packages3d/Heatsink.3dshapes/Heatsink_Stonecold_HS-132_32x14mm_2xFixation1.5mm.wrl", 1190},
    {"kicad-packages3d/Heatsink.3dshapes/Heatsink_125x35x50mm_3xFixationM3.wrl", 1648},
    {"kicad-packages3d/Relay_THT.3dshapes/Relay_SPDT_HsinDa_Y14.wrl", 1237},
    {"kicad-packages3d/Transformer_THT.3dshapes/Transformer_Breve_TEZ-47x57.wrl", 5596},
    {"kicad-packages3d/Valve.3dshapes/Valve_Mini_Pentode_Linear.wrl", 2406},
    {"kicad-packages3d/Converter_ACDC.3dshapes/Converter_ACDC_MeanWell_IRM-02-xx_SMD.wrl", 1978},
    {"kicad-packages3d/Connector_Dsub.3dshapes/DSUB-9_Female_Vertical_P2.77x2.84mm.wrl", 9680},
    {"assimp-testmodels/WRL/Wuson.wrl", 3732},
    {"assimp-testmodels/WRL/MotionCaptureROM.WRL", 2000},
    {"castle-engine-demo-models/vrml_2/cones.wrl", 1024},
    {"castle-engine-demo-models/prototypes/proto_nested.wrl", 360},
    {"castle-engine-demo-models/prototypes/proto_nodes.wrl", 3693},
    {"castle-engine-demo-models/prototypes/proto_other.wrl", 2352},
    {"aws-robomaker-small-warehouse/assembled/no_roof_small_warehouse.wrl", 13575},
    {"nist-ariac2024-workcell/assembled/ariac_workcell.wrl", 16060},
    {"osrf-gazebo_models-willowgarage/assembled/willowgarage_office.wrl", 13839},
    {"assimp-testmodels/IFC/AC14-FZK-Haus.ifc", 35906},
    {"assimp-testmodels/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 121496},
    {"assimp-testmodels/glTF2/draco/2CylinderEngine.gltf", 110336},
    {"assimp-testmodels/Collada/teapot_instancenodes.DAE", 2048},
    // X3D without a VRML97 twin: Castle's reading through Coin ("castle→coin"), or assimp's.
    {"assimp-testmodels/X3D/HelloX3dTrademark.x3d", 1369},
    {"castle-engine-demo-models/x3d/regular_labirynth.x3d", 77760},
    {"castle-engine-demo-models/x3d/proto_of_material.x3d", 12},
    {"castle-engine-demo-models/x3d/units.x3d", 152},  // 76 + 76 (its Inline)
    {"castle-engine-demo-models/x3d/units_helper.x3dv", 76},
    {"castle-engine-demo-models/navigation/avatar_climb_stairs_geometry.x3d", 274},
    {"web3d-x3d-examples/CoordinateAxes.x3d", 414},
};

/// Boxes published in models-external/README.md, in file units (rounded there to 1–2 decimals).
const std::map<std::string, Bounds3f> kPublishedBounds = {
    {"kicad-packages3d/Package_TO_SOT_THT.3dshapes/TO-220-3_Vertical.wrl", {{-1.02f, -0.51f, -3.84f}, {3.02f, 1.24f, 7.39f}}},
    {"kicad-packages3d/Package_QFP.3dshapes/LQFP-48_7x7mm_P0.5mm.wrl", {{-1.772f, -1.772f, 0}, {1.772f, 1.772f, 0.591f}}},
    {"kicad-packages3d/Heatsink.3dshapes/Heatsink_Stonecold_HS-132_32x14mm_2xFixation1.5mm.wrl", {{-6.30f, -3.54f, -1.10f}, {6.30f, 1.97f, 10.08f}}},
    {"kicad-packages3d/Heatsink.3dshapes/Heatsink_125x35x50mm_3xFixationM3.wrl", {{-24.61f, -1.0f, 0}, {24.51f, 12.77f, 13.78f}}},
    {"kicad-packages3d/Relay_THT.3dshapes/Relay_SPDT_HsinDa_Y14.wrl", {{-0.42f, -2.50f, -1.38f}, {4.42f, 0.50f, 4.06f}}},
    {"kicad-packages3d/Transformer_THT.3dshapes/Transformer_Breve_TEZ-47x57.wrl", {{-5.32f, -3.35f, -1.97f}, {17.13f, 15.16f, 15.39f}}},
    {"kicad-packages3d/Valve.3dshapes/Valve_Mini_Pentode_Linear.wrl", {{-0.10f, -1.18f, -1.14f}, {4.09f, 1.18f, 16.42f}}},
    {"kicad-packages3d/Converter_ACDC.3dshapes/Converter_ACDC_MeanWell_IRM-02-xx_SMD.wrl", {{-5.20f, -6.63f, 0}, {5.20f, 6.63f, 6.34f}}},
    {"kicad-packages3d/Connector_Dsub.3dshapes/DSUB-9_Female_Vertical_P2.77x2.84mm.wrl", {{-8.24f, -3.02f, -1.54f}, {3.88f, 1.90f, 4.25f}}},
    {"assimp-testmodels/WRL/Wuson.wrl", {{-0.46f, -1.62f, -1.52f}, {0.46f, 1.62f, 0.0006f}}},
    {"assimp-testmodels/WRL/MotionCaptureROM.WRL", {{-31.6f, 0.90f, -26.8f}, {32.5f, 68.5f, -12.5f}}},
    {"castle-engine-demo-models/vrml_2/cones.wrl", {{-1, -1, -1}, {16.4f, 1.38f, 1}}},
    {"castle-engine-demo-models/prototypes/proto_nested.wrl", {{-1.1f, -1, -6.1f}, {11.1f, 1.1f, 1.1f}}},
    {"castle-engine-demo-models/prototypes/proto_nodes.wrl", {{4.0f, -1, -1}, {32.8f, 2.76f, 0.98f}}},
    {"castle-engine-demo-models/prototypes/proto_other.wrl", {{-0.99f, -1, -1}, {16.0f, 1, 1}}},
};

bool isModel(const std::string& e) {
  return e == ".wrl" || e == ".wrz" || e == ".dae" || e == ".stl" || e == ".glb" || e == ".gltf" ||
         e == ".ifc" || e == ".obj" || e == ".x3d" || e == ".x3dv" || e == ".fbx" || e == ".ply";
}

TEST(Corpus, EveryModelLoadsWithIndependentlyCheckedCountsAndBounds) {
  TOURGEN_REQUIRE_SHARED();
  const fs::path root = test::sharedModelsDir();
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file() && isModel(ext(entry.path()))) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 60u) << "the corpus looks incomplete";

  std::size_t published_seen = 0, checked = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::string e = ext(file);
    const std::string rel = fs::relative(file, root).generic_string();
    Diagnostics diag;
    if (e == ".x3d" || e == ".x3dv") {  // the twins are checked below (X3dTwinsMatchTheirVrml97)
      auto scene = loadScene(file.string(), {}, diag);
      if (rel == "web3d-x3d-examples/X3dHeaderPrototypeSyntaxExamples.x3d") {
        // Its EXTERNPROTO names only files that are not in the corpus (and web addresses):
        // the EXTERNPROTO and its instance are skipped with a warning at its line (issue 17).
        ASSERT_TRUE(scene) << formatDiagnostic(*diag.firstError());
        bool said = false;
        for (const Diagnostic& d : diag.warnings())
          said |= d.line == 22 && d.message.find("EXTERNPROTO ViewPositionOrientation at line 22") != std::string::npos;
        EXPECT_TRUE(said);
        continue;
      }
      ASSERT_TRUE(scene) << formatDiagnostic(*diag.firstError());
      EXPECT_EQ(scene->format, "X3D");
      auto published = kPublishedTriangles.find(rel);
      if (published != kPublishedTriangles.end()) {
        EXPECT_EQ(scene->triangleCount(), published->second) << "README.md count";
        ++published_seen;
      }
      continue;
    }
    LoadOptions options;
    if (e == ".stl") options.up = UpAxis::Y;  // compare in the file's own frame
    auto scene = loadScene(file.string(), options, diag);
    ASSERT_TRUE(scene) << formatDiagnostic(*diag.firstError());
    const bool coin = e == ".wrl" || e == ".wrz";
    const Bounds3f ours = scene->bounds();
    auto published = kPublishedTriangles.find(rel);
    if (published != kPublishedTriangles.end()) {
      EXPECT_EQ(scene->triangleCount(), published->second) << "README.md count";
      ++published_seen;
    }
    if (coin) {
      EXPECT_NE(published, kPublishedTriangles.end()) << "a VRML file without a published count";
      const Reference ref = coinReference(file.string());
      const float eps = 1e-4f * std::max({ref.bounds.size().x, ref.bounds.size().y, ref.bounds.size().z});
      EXPECT_GE(ours.min.x, ref.bounds.min.x - eps);
      EXPECT_GE(ours.min.y, ref.bounds.min.y - eps);
      EXPECT_GE(ours.min.z, ref.bounds.min.z - eps);
      EXPECT_LE(ours.max.x, ref.bounds.max.x + eps);
      EXPECT_LE(ours.max.y, ref.bounds.max.y + eps);
      EXPECT_LE(ours.max.z, ref.bounds.max.z + eps);
      auto box = kPublishedBounds.find(rel);
      if (box != kPublishedBounds.end()) {
        const float tol = 0.06f;  // the README rounds to one or two decimals
        EXPECT_NEAR(ours.min.x, box->second.min.x, tol);
        EXPECT_NEAR(ours.min.y, box->second.min.y, tol);
        EXPECT_NEAR(ours.min.z, box->second.min.z, tol);
        EXPECT_NEAR(ours.max.x, box->second.max.x, tol);
        EXPECT_NEAR(ours.max.y, box->second.max.y, tol);
        EXPECT_NEAR(ours.max.z, box->second.max.z, tol);
      }
    } else {
      const Reference ref = assimpReference(file.string());
      EXPECT_EQ(scene->triangleCount(), ref.triangles);
      const Vec3f size = ref.bounds.size();
      const float tol = 1e-5f * std::max({size.x, size.y, size.z}) + 1e-6f;
      EXPECT_NEAR(ours.min.x, ref.bounds.min.x, tol);
      EXPECT_NEAR(ours.min.y, ref.bounds.min.y, tol);
      EXPECT_NEAR(ours.min.z, ref.bounds.min.z, tol);
      EXPECT_NEAR(ours.max.x, ref.bounds.max.x, tol);
      EXPECT_NEAR(ours.max.y, ref.bounds.max.y, tol);
      EXPECT_NEAR(ours.max.z, ref.bounds.max.z, tol);
    }
    ++checked;
  }
  EXPECT_EQ(published_seen, kPublishedTriangles.size()) << "a published model was not found";
  EXPECT_GE(checked, 50u);
}

double surfaceArea(const Scene& s) {
  double area = 0;
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    const float* p = &s.positions[9 * t];
    const double e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]}, e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
    const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    area += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  }
  return area;
}

/// The acceptance test of an X3D twin `x` against its VRML97 file `w`: the same triangles,
/// bounds within 1e-4 of the size, surface area within 0.1 %, the same sidedness.
void expectTwins(const Scene& x, const Scene& w) {
  EXPECT_EQ(x.format, "X3D");
  ASSERT_EQ(x.triangleCount(), w.triangleCount());
  const Bounds3f bx = x.bounds(), bw = w.bounds();
  const Vec3f size = bw.size();
  const double tol = 1e-4 * std::max({size.x, size.y, size.z});
  EXPECT_NEAR(bx.min.x, bw.min.x, tol);
  EXPECT_NEAR(bx.min.y, bw.min.y, tol);
  EXPECT_NEAR(bx.min.z, bw.min.z, tol);
  EXPECT_NEAR(bx.max.x, bw.max.x, tol);
  EXPECT_NEAR(bx.max.y, bw.max.y, tol);
  EXPECT_NEAR(bx.max.z, bw.max.z, tol);
  const double ax = surfaceArea(x), aw = surfaceArea(w);
  EXPECT_NEAR(ax, aw, 1e-3 * aw);
  EXPECT_EQ(x.one_sided, w.one_sided) << "sidedness as in VRML97";
}

/// The .x3d files of the corpus that have a .wrl of the same name beside them.
std::vector<fs::path> x3dTwins() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::recursive_directory_iterator(test::sharedModelsDir())) {
    if (!entry.is_regular_file() || entry.path().extension() != ".x3d") continue;
    fs::path wrl = entry.path();
    wrl.replace_extension(".wrl");
    if (fs::is_regular_file(wrl)) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Corpus, X3dTwinsMatchTheirVrml97) {
  // models-external/README.md: an .x3d beside a .wrl of the same name is that scene converted
  // by an independent tool (tovrmlx3d). Same triangles, bounds within 1e-4 of the size,
  // surface area within 0.1 %, the same sidedness (the prototype twins too).
  TOURGEN_REQUIRE_SHARED();
  std::size_t twins = 0, equal = 0;
  for (const fs::path& x3d : x3dTwins()) {
    const fs::path wrl = fs::path(x3d).replace_extension(".wrl");
    SCOPED_TRACE(x3d.string());
    ++twins;
    Diagnostics dx, dw;
    auto x = loadScene(x3d.string(), {}, dx);
    auto w = loadScene(wrl.string(), {}, dw);
    ASSERT_TRUE(w) << formatDiagnostic(*dw.firstError());
    ASSERT_TRUE(x) << formatDiagnostic(*dx.firstError());
    for (const Diagnostic& d : dx.items()) EXPECT_EQ(d.message.find("does not read"), std::string::npos) << d.message;
    expectTwins(*x, *w);
    if (!HasFailure()) ++equal;
  }
  EXPECT_GE(twins, 17u) << "models-external/README.md lists 17 pairs";
  EXPECT_EQ(equal, twins) << "every twin the same";
}

TEST(Corpus, ClassicTwinsMadeByTovrmlx3dMatchTheXmlTwinAndTheVrml97) {
  // The same 17 scenes in X3D's classic encoding, written here by the independent converter
  // (tovrmlx3d, Debian view3dscene) from each .wrl, into a scratch folder that links the
  // .wrl's folder (its textures). Each equals its VRML97 file as above, and the XML twin
  // that the same converter wrote: the same triangles, vertex for vertex within 1e-5 m.
  TOURGEN_REQUIRE_SHARED();
  if (std::system("command -v tovrmlx3d >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "tovrmlx3d is not installed (Debian package view3dscene; make deps installs it)";
  std::size_t twins = 0, equal = 0;
  for (const fs::path& x3d : x3dTwins()) {
    const fs::path wrl = fs::path(x3d).replace_extension(".wrl");
    SCOPED_TRACE(x3d.string());
    ASSERT_EQ(wrl.string().find('\''), std::string::npos);
    ++twins;
    test::ScratchDir dir("classic");
    for (const auto& entry : fs::directory_iterator(wrl.parent_path()))
      fs::create_symlink(entry.path(), dir.dir / entry.path().filename());
    const fs::path x3dv = dir.dir / (wrl.stem().string() + ".x3dv");
    const std::string command = "tovrmlx3d --force-x3d --encoding classic --no-x3d-extensions '" + wrl.string() +
                                "' > '" + x3dv.string() + "' 2>/dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    Diagnostics dc, dx, dw;
    auto c = loadScene(x3dv.string(), {}, dc);
    auto x = loadScene(x3d.string(), {}, dx);
    auto w = loadScene(wrl.string(), {}, dw);
    ASSERT_TRUE(c) << formatDiagnostic(*dc.firstError());
    ASSERT_TRUE(x && w);
    expectTwins(*c, *w);
    ASSERT_EQ(c->positions.size(), x->positions.size());
    float worst = 0;
    for (std::size_t i = 0; i < c->positions.size(); ++i) worst = std::max(worst, std::fabs(c->positions[i] - x->positions[i]));
    EXPECT_LE(worst, 1e-5f) << "classic and XML twins differ by " << worst << " m";
    if (!HasFailure()) ++equal;
  }
  EXPECT_GE(twins, 17u);
  EXPECT_EQ(equal, twins) << "every classic twin the same";
}

TEST(Corpus, TheLabyrinthsOneDefAnd719UsesGiveEveryTriangle) {
  TOURGEN_REQUIRE_SHARED();
  Diagnostics d;
  auto s = loadScene(test::sharedModelsDir() + "/castle-engine-demo-models/x3d/regular_labirynth.x3d", {}, d);
  ASSERT_TRUE(s) << formatDiagnostic(*d.firstError());
  EXPECT_EQ(s->triangleCount(), 77760u);  // 720 cubes of 54 quads (108 triangles)
}

TEST(Corpus, AssembledScenesAreInMetresYUp) {
  TOURGEN_REQUIRE_SHARED();
  // The warehouse from models-external/README.md: x -6.99..7.01, y(Z-up) -10.45..10.47,
  // z(up) -0.09..10.02 -> in our Y-up world: x, up = z, depth = -y.
  // Its textures lie in ../models: inside the repository's folder, which the load names
  // as the asset root (without it each texture is left out with a warning naming it).
  const std::string repo = test::sharedModelsDir() + "/aws-robomaker-small-warehouse";
  const std::string model = repo + "/assembled/no_roof_small_warehouse.wrl";
  {
    Diagnostics alone;
    auto untextured = loadScene(model, {}, alone);
    ASSERT_TRUE(untextured);
    EXPECT_EQ(alone.warningCount(), 53);
    for (const Diagnostic& w : alone.warnings())
      EXPECT_NE(w.message.find("lies outside the model's folder"), std::string::npos) << w.message;
    for (const Material& m : untextured->materials) EXPECT_TRUE(m.texture_file.empty()) << m.texture_file;
  }
  LoadOptions with_root;
  with_root.asset_root = repo;
  Diagnostics diag;
  auto s = loadScene(model, with_root, diag);
  ASSERT_TRUE(s);
  EXPECT_EQ(diag.warningCount(), 0);
  const Bounds3f b = s->bounds();
  EXPECT_NEAR(b.min.x, -6.99f, 0.01f);
  EXPECT_NEAR(b.max.x, 7.01f, 0.01f);
  EXPECT_NEAR(b.min.y, -0.09f, 0.01f);
  EXPECT_NEAR(b.max.y, 10.02f, 0.01f);
  EXPECT_NEAR(b.min.z, -10.47f, 0.01f);
  EXPECT_NEAR(b.max.z, 10.45f, 0.01f);
  std::size_t textured = 0;
  for (const Material& m : s->materials)
    if (!m.texture_file.empty()) {
      ++textured;
      EXPECT_TRUE(fs::is_regular_file(m.texture_file)) << m.texture_file;
    }
  EXPECT_GT(textured, 0u);
  EXPECT_TRUE(s->has_background);
  EXPECT_EQ(s->viewpoints.size(), 1u);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

TEST(Corpus, AnIfcCutInHalfIsRefusedNotLoadedAsAFewTriangles) {
  TOURGEN_REQUIRE_SHARED();
  // AC14-FZK-Haus.ifc cut in half loaded as 48 of its triangles with exit 0 (assimp says
  // nothing); the whole file still loads.
  const std::string whole = test::sharedModelsDir() + "/assimp-testmodels/IFC/AC14-FZK-Haus.ifc";
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  const test::ScratchDir scratch("cut_ifc");
  const fs::path cut = scratch.dir / "cut.ifc";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  Diagnostics d1, d2;
  EXPECT_FALSE(loadScene(cut.string(), {}, d1));
  ASSERT_EQ(d1.errorCount(), 1);
  EXPECT_NE(d1.firstError()->message.find("the IFC file is cut short"), std::string::npos) << d1.firstError()->message;
  const auto s = loadScene(whole, {}, d2);
  ASSERT_TRUE(s);
  EXPECT_GT(s->triangleCount(), 10000u);
}

}  // namespace
}  // namespace tourgen

// Twins made from the X3D files themselves: tovrmlx3d (Castle, an independent reader) rewrites
// every .x3d of the corpus in the classic encoding and every .x3dv in XML; both encodings of
// one scene must give the same triangles and bounds.
namespace tourgen {
namespace {

using test::readTwinSide;
using test::sameGeometry;
using test::TwinSide;

std::string describe(const TwinSide& t) {
  if (!t.loaded) return "refused: " + t.error;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%zu triangles, bounds (%g, %g, %g) .. (%g, %g, %g)", t.triangles, t.bounds.min.x,
                t.bounds.min.y, t.bounds.min.z, t.bounds.max.x, t.bounds.max.y, t.bounds.max.z);
  return buf;
}

/// Fills `to` with the tree of `from`: the folders named in `real` (relative to the top,
/// with all their ancestors) are made as folders, everything else is a symbolic link to the
/// original, so a file written into a real folder sees the originals' relative references
/// (../models, an Inline beside it) as it would in the original folder.
void mirrorFolders(const fs::path& from, const fs::path& to, const std::set<fs::path>& real, const fs::path& rel = {}) {
  fs::create_directories(to);
  for (const auto& entry : fs::directory_iterator(from)) {
    const fs::path r = rel / entry.path().filename();
    if (real.count(r)) mirrorFolders(entry.path(), to / entry.path().filename(), real, r);
    else fs::create_symlink(entry.path(), to / entry.path().filename());
  }
}

/// True when `original` (X3D text, either encoding) sets a length unit other than metres and
/// `twin` states no unit at all: tovrmlx3d applies a length unit while reading and writes no
/// UNIT statement or <unit> element, so its twin holds the lengths unscaled and is another
/// scene (the angle unit it converts into the values it writes).
bool converterDroppedTheLengthUnit(const std::string& original, const std::string& twin) {
  static const std::regex xml_unit(R"(<unit\b[^>]*category\s*=\s*["']length["'][^>]*>)");
  static const std::regex classic_unit(R"((^|\n)\s*UNIT\s+length\s+\S+\s+(\S+))");
  static const std::regex factor(R"(conversionFactor\s*=\s*["']\s*([^"'\s]+))");
  std::smatch m, f;
  double scale = 1;
  if (std::regex_search(original, m, xml_unit)) {
    const std::string element = m.str();
    if (std::regex_search(element, f, factor)) scale = std::atof(f.str(1).c_str());
  } else if (std::regex_search(original, m, classic_unit)) {
    scale = std::atof(m.str(2).c_str());
  }
  const bool twin_has_unit = std::regex_search(twin, m, xml_unit) || std::regex_search(twin, m, classic_unit);
  return scale != 1 && !twin_has_unit;
}

/// A corpus X3D file and the twin tovrmlx3d writes of it in the other encoding.
struct TwinJob {
  fs::path original, twin;
  std::string encoding;  ///< of the twin: "classic" or "xml"
  int status = -1;       ///< of the conversion (std::system's)
};

/// Runs tovrmlx3d for every job, one at a time (test::writeTwin), each within 120 s.
void convertAll(std::vector<TwinJob>& jobs) {
  for (TwinJob& j : jobs) j.status = test::writeTwin(j.original, "--encoding " + j.encoding + " --no-x3d-extensions", j.twin, 120);
}

TEST(Corpus, TwinsInTheOtherEncodingMadeByTovrmlx3dFromEveryX3dFileMatch) {
  // Every .x3d of the corpus written by tovrmlx3d in the classic encoding and every .x3dv in
  // XML, into a scratch tree that mirrors the corpus with symbolic links (the twin stands in
  // a copy of its original's folder, so textures, ../ paths and Inlines resolve as for the
  // original). A pair holds geometry when either side has triangles, or either side is
  // refused (Castle read the file, so a refusal may hide its geometry: such a pair counts as
  // unequal). At least 97 % of the pairs that hold geometry have the same triangles and
  // bounds within 1e-4 of the size. Both sides load with the original's corpus folder as the
  // asset root. A file whose length unit the converter drops has no twin (see
  // converterDroppedTheLengthUnit). The castle-engine-demo-models .wrl files in XML are the
  // stored .x3d twins of X3dTwinsMatchTheirVrml97 (the same converter made them).
  TOURGEN_REQUIRE_SHARED();
  if (std::system("command -v tovrmlx3d >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "tovrmlx3d is not installed (Debian package view3dscene; make deps installs it)";
  const fs::path root = test::sharedModelsDir();
  const test::ScratchDir scratch("x3d_twins");
  std::vector<TwinJob> jobs;
  std::set<fs::path> real;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string e = ext(entry.path());
    if (!entry.is_regular_file() || (e != ".x3d" && e != ".x3dv")) continue;
    ASSERT_EQ(entry.path().string().find('\''), std::string::npos) << entry.path();
    const fs::path rel = fs::relative(entry.path(), root);
    for (fs::path p = rel.parent_path(); !p.empty(); p = p.parent_path()) real.insert(p);
    TwinJob j;
    j.original = entry.path();
    j.encoding = e == ".x3d" ? "classic" : "xml";
    j.twin = scratch.dir / rel.parent_path() / (rel.stem().string() + (e == ".x3d" ? ".twin.x3dv" : ".twin.x3d"));
    jobs.push_back(j);
  }
  std::sort(jobs.begin(), jobs.end(), [](const TwinJob& a, const TwinJob& b) { return a.original < b.original; });
  mirrorFolders(root, scratch.dir, real);
  for (const TwinJob& j : jobs)  // a name of the corpus's would be a link: writing it would write the corpus
    ASSERT_EQ(fs::symlink_status(j.twin).type(), fs::file_type::not_found) << j.twin;
  convertAll(jobs);

  std::size_t converted = 0, unit_dropped = 0, with_geometry = 0, equal = 0;
  for (const TwinJob& j : jobs) {
    const std::string rel = fs::relative(j.original, root).generic_string();
    if (j.status != 0) {
      std::printf("  tovrmlx3d failed (status %d) on %s: %s\n", j.status, rel.c_str(), test::slurp(j.twin.string() + ".err").c_str());
      continue;
    }
    ++converted;
    if (converterDroppedTheLengthUnit(test::slurp(j.original), test::slurp(j.twin))) {
      std::printf("  not a twin: %s: it sets a length unit, which tovrmlx3d leaves out of the %s text it writes\n",
                  rel.c_str(), j.encoding.c_str());
      ++unit_dropped;
      continue;
    }
    // The twin's folder links to the original's files: they resolve inside the corpus folder.
    const fs::path asset_root = root / fs::path(rel).begin()->string();
    const TwinSide a = readTwinSide(j.original, asset_root), b = readTwinSide(j.twin, asset_root);
    if (a.triangles == 0 && b.triangles == 0 && a.loaded && b.loaded) continue;
    ++with_geometry;
    if (sameGeometry(a, b)) {
      ++equal;
      continue;
    }
    std::printf("  unequal: %s\n    original:        %s\n    %-7s twin:    %s\n", rel.c_str(), describe(a).c_str(),
                j.encoding.c_str(), describe(b).c_str());
  }
  std::printf("  %zu X3D files, %zu converted, %zu not twins (length unit), %zu pairs hold geometry, %zu of them equal\n",
              jobs.size(), converted, unit_dropped, with_geometry, equal);
  EXPECT_GE(converted, 26u) << "the corpus has 25 .x3d files and one .x3dv";
  EXPECT_LE(unit_dropped, 1u) << "only units.x3d sets a length unit";
  EXPECT_GE(100 * equal, 97 * with_geometry) << equal << " of " << with_geometry << " twin pairs equal; 97 % must be";
}

}  // namespace
}  // namespace tourgen
