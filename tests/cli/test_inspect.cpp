// The tourgen command line: inspect, its JSON, and the reject tests for bad input
// (each bad file exits 2 with one "FILE[:LINE]: error: …" message and no crash).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <zlib.h>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace tourgen {
namespace {

using test::runTourgen;
using test::sourcePath;

using Scratch = test::ScratchDir;

std::vector<std::string> badInputs() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(sourcePath("tests/data/bad")))
    files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  files.push_back(sourcePath("tests/data/bad/this_file_does_not_exist.wrl"));
  return files;
}

/// Files of tests/data/bad that read, with warnings, as models of no triangles: inspect
/// reports them (CliInspect.AModelOfNoTrianglesIsReportedAndTheCommandsThatNeedTrianglesRefuseIt);
/// a command that needs triangles (slice here) refuses them.
bool holdsNoTriangles(const std::string& f) {
  const std::string name = std::filesystem::path(f).filename().string();
  return name == "zero_triangles.wrl" || name == "missing_inline.wrl" || name == "missing_externproto.wrl" ||
         name == "percent_in_externproto_url.wrl";
}

TEST(CliReject, EveryBadInputExitsTwoWithOneMessageNamingTheFile) {
  const auto files = badInputs();
  ASSERT_GE(files.size(), 15u);
  const Scratch scratch("bad");
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const auto r = holdsNoTriangles(f) ? runTourgen({"slice", f, "--out", (scratch.dir / "out").string()})
                                       : runTourgen({"inspect", f});
    ASSERT_TRUE(r.exited) << "killed by a signal (crash)";
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;
    // One line: "FILE: error: …" or "FILE:LINE: error: …"
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind(f + ":", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(": error: "), std::string::npos) << r.err;
  }
}

TEST(CliReject, ParseErrorsGiveTheLineWhereTheFormatHasOne) {
  const auto r = runTourgen({"inspect", sourcePath("tests/data/bad/undefined_use.wrl")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind(sourcePath("tests/data/bad/undefined_use.wrl") + ":5: error: ", 0), 0u) << r.err;
}

TEST(CliReject, StrictRefusesAModelWithWarningsAtTheWarningsLineOnEveryCommand) {
  // An unknown node: a warning and the model loads; --strict (before or after the command)
  // makes it one error at its line, exit 2, and no output folder.
  const std::string model = sourcePath("tests/data/lenient/unknown_node.wrl");
  const auto lenient = runTourgen({"inspect", model});
  EXPECT_EQ(lenient.status, 0) << lenient.err;
  EXPECT_NE(lenient.out.find("skipped 1 Frobnicator node, first at line 5"), std::string::npos) << lenient.out;
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", model, "--strict"}, std::vector<std::string>{"--strict", "inspect", model}}) {
    const auto r = runTourgen(args);
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind(model + ":5: error: skipped 1 Frobnicator node", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("--strict"), std::string::npos) << r.err;
  }
  const Scratch scratch("strict");
  const auto slice = runTourgen({"slice", model, "--strict", "--out", (scratch.dir / "out").string()});
  EXPECT_EQ(slice.status, 2) << slice.err;
  EXPECT_EQ(slice.err.rfind(model + ":5: error: ", 0), 0u) << slice.err;
  EXPECT_FALSE(std::filesystem::exists(scratch.dir / "out" / "walk.pgm"));
}

TEST(CliReject, BadOptionsExitTwo) {
  EXPECT_EQ(runTourgen({"inspect", sourcePath("tests/data/good/one_box.wrl"), "--up", "x"}).status, 2);
  EXPECT_EQ(runTourgen({"inspect", sourcePath("tests/data/good/one_box.wrl"), "--units", "-1"}).status, 2);
  EXPECT_EQ(runTourgen({"inspect"}).status, 2);
  EXPECT_EQ(runTourgen({"no-such-command"}).status, 2);
  // Numbers that are not finite (CLI::Range let nan through) and contradicting flag pairs.
  const std::string tour = sourcePath("tours/factory-demo.yaml");
  const std::string out = (std::filesystem::temp_directory_path() / ("tourgen_badopt_" + std::to_string(::getpid()))).string();
  struct Case {
    std::vector<std::string> args;
    const char* words;
  };
  const std::vector<Case> cases = {
      {{"inspect", sourcePath("tests/data/good/one_box.wrl"), "--units", "nan"}, "--units: must be a finite number"},
      {{"inspect", sourcePath("tests/data/good/one_box.wrl"), "--units", "inf"}, "--units: must be a finite number"},
      {{"render", tour, "--fps", "nan", "--out", out}, "--fps: must be a finite number (got nan)"},
      {{"slice", sourcePath("tests/data/good/one_box.wrl"), "--cell", "nan", "--out", out}, "--cell: must be a finite number"},
      {{"plan", tour, "--distance-map", "--no-distance-map", "--out", out}, "--distance-map / --no-distance-map: error: give one"},
      {{"plan", tour, "--smoothing", "--no-smoothing", "--out", out}, "--smoothing / --no-smoothing: error: give one"},
      {{"run", tour, "--no-smoothing", "--smoothing", "--out", out}, "--smoothing / --no-smoothing: error: give one"},
  };
  for (const Case& c : cases) {
    const auto r = runTourgen(c.args);
    EXPECT_EQ(r.status, 2) << c.words << "\n" << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.words;
  }
}

TEST(CliInspect, TextReportHasTheCountsAndBounds) {
  const auto r = runTourgen({"inspect", sourcePath("tests/data/good/one_box.wrl")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("triangles   12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min (9.000, 0.000, -5.000) m  max (11.000, 1.000, -1.000) m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"front\""), std::string::npos);
  EXPECT_NE(r.out.find("warnings    0"), std::string::npos);
}

TEST(CliInspect, JsonIsOneObjectWithTheSameFacts) {
  const auto r = runTourgen({"inspect", "--json", sourcePath("tests/data/good/inline_parent.wrl")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["triangles"], 48);
  EXPECT_EQ(j["objects"], 2);
  EXPECT_EQ(j["format"], "VRML97");
  EXPECT_DOUBLE_EQ(j["bounds_m"]["max"][2].get<double>(), 2.25);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0]["line"], 5);
}

TEST(CliInspect, JsonOfAModelWithBytesThatAreNotUtf8IsStillJson) {
  // A texture URL with bytes 0xFF 0xFE: the warning quoting it went into the JSON, where
  // nlohmann::json threw type_error.316 (exit 1, no file named). Now replaced by U+FFFD.
  const Scratch scratch("utf8");
  const std::string model =
      scratch.write("m.wrl", "#VRML V2.0 utf8\nShape { appearance Appearance { texture ImageTexture { url \"t\xff\xfe.png\" } }\n"
                             "  geometry Box { size 1 1 1 } }\n");
  const auto r = runTourgen({"inspect", "--json", model});
  EXPECT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws on a broken document
  EXPECT_EQ(j["triangles"], 12);
}

TEST(CliInspect, NestingDeeperThanTheParserTakesIsRefusedAtItsLine) {
  // 10,000 nested Transforms overflowed Coin's stack (a signal, no message); 600 load.
  const Scratch scratch("deep");
  auto nested = [&](int n) {
    std::string text = "#VRML V2.0 utf8\n";
    for (int k = 0; k < n; ++k) text += "Transform { children [\n";
    text += "Shape { geometry Box {} }\n";
    for (int k = 0; k < n; ++k) text += "] }\n";
    return scratch.write("deep" + std::to_string(n) + ".wrl", text);
  };
  const auto deep = runTourgen({"inspect", nested(10000)});
  EXPECT_TRUE(deep.exited) << deep.err;
  EXPECT_EQ(deep.status, 2) << deep.err;
  EXPECT_NE(deep.err.find("deep10000.wrl:1002: error: nodes nest more than 2000 levels deep here"), std::string::npos)
      << deep.err;
  const auto ok = runTourgen({"inspect", "--json", nested(600)});
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["triangles"], 12);
}

/// `levels` levels of DEF/USE doubling over one Box: level k holds level k-1 twice, and
/// every level is also placed at the top, so the walk makes 12 (2^(levels+1) - 1) triangles.
std::string doublingFile(const Scratch& scratch, int levels) {
  std::string text = "#VRML V2.0 utf8\nDEF L0 Shape { geometry Box {} }\n";
  for (int k = 1; k <= levels; ++k)
    text += "DEF L" + std::to_string(k) + " Transform { children [ USE L" + std::to_string(k - 1) +
            " Transform { translation 0.001 0 0 children USE L" + std::to_string(k - 1) + " } ] }\n";
  return scratch.write("doubling" + std::to_string(levels) + ".wrl", text);
}

TEST(CliInspect, ADefUseBombIsRefusedBeforeItExpands) {
  // 20 levels in 2 kB took 20 s and 2.1 GB, 22 levels over a minute and 5.4 GB.
  const Scratch scratch("doubling");
  for (int levels : {20, 40}) {
    const auto r = runTourgen({"inspect", doublingFile(scratch, levels)});
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("refused as an instancing bomb"), std::string::npos) << r.err;
  }
  const auto r = runTourgen({"inspect", doublingFile(scratch, 20)});
  EXPECT_NE(r.err.find("to about 2.52e+07 triangles"), std::string::npos) << "12 (2^21 - 1): " << r.err;
  // Sixteen levels are an instanced model like others (under 2M triangles): loaded whole.
  const auto ok = runTourgen({"inspect", "--json", doublingFile(scratch, 16)});
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["triangles"], 12 * ((1 << 17) - 1));
  // The memory budget holds them too: 1.57M triangles need about 393 MB.
  const auto tight = runTourgen({"--max-memory", "64M", "inspect", doublingFile(scratch, 16)});
  EXPECT_EQ(tight.status, 2) << tight.err;
  EXPECT_NE(tight.err.find("would make about 1.57e+06 triangles, which needs about 393 MB, more than the memory "
                           "budget of 67.1 MB (--max-memory)"),
            std::string::npos)
      << tight.err;
}

TEST(CliInspect, FacesAroundOneVertexLoadInLinearTime) {
  // 100,000 triangles on 3 vertices (0.9 MB) took 46 s in Coin's normal generator, which
  // is quadratic in the faces around a vertex; 10^7 indices on 4 vertices over a minute.
  const Scratch scratch("fan");
  std::string three = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 0 1] } coordIndex [";
  for (int i = 0; i < 100000; ++i) three += "0 1 2 -1 ";
  three += "] } }\n";
  const auto r = runTourgen({"inspect", "--json", scratch.write("three.wrl", three)});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["triangles"], 100000);
  ASSERT_EQ(j["warnings"].size(), 1u);
  const std::string warning = j["warnings"][0]["message"];
  EXPECT_EQ(warning.find("1 IndexedFaceSet has vertices shared by up to 100000 faces; they get face normals"), 0u)
      << warning;
  std::string four = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 0 1, 1 0 1] } coordIndex [";
  std::string quads;
  for (int i = 0; i < 1000; ++i) quads += "0 1 2 -1 1 3 2 -1 ";
  {
    std::ofstream f(scratch.dir / "four.wrl", std::ios::binary);
    f << four;
    for (int k = 0; k < 1250; ++k) f << quads;  // 10^7 indices
    f << "] } }\n";
  }
  const auto big = runTourgen({"inspect", "--json", (scratch.dir / "four.wrl").string()});
  ASSERT_EQ(big.status, 0) << big.err;
  EXPECT_EQ(nlohmann::json::parse(big.out)["triangles"], 2500000);
}

TEST(CliInspect, ACompressionBombIsRefusedWhileItUnpacks) {
  // 2 MB of .wrz that unpacked to 2 GB of blanks took 37 s and 4.2 GB, then said "no
  // triangles"; this one packs 128 MB into about 130 kB.
  const Scratch scratch("bomb");
  const std::string path = (scratch.dir / "bomb.wrz").string();
  {
    gzFile gz = gzopen(path.c_str(), "wb9");
    ASSERT_NE(gz, nullptr);
    const std::string header = "#VRML V2.0 utf8\n", blanks(1 << 20, ' ');
    gzwrite(gz, header.data(), static_cast<unsigned>(header.size()));
    for (int k = 0; k < 128; ++k) gzwrite(gz, blanks.data(), static_cast<unsigned>(blanks.size()));
    gzclose(gz);
  }
  const auto r = runTourgen({"inspect", path});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("bomb.wrz: error: cannot read the file (it unpacks to more than 200 times its 1"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("refused as a compression bomb"), std::string::npos) << r.err;
}

TEST(CliInspect, TooFewElevationGridHeightsOrANanColladaIndexAreRefusedAtTheirLine) {
  // A 20000 x 20000 grid with 4 heights ran out of memory; a COLLADA "nan" index took
  // assimp over a minute and 9.5 GB.
  const auto grid = runTourgen({"inspect", sourcePath("tests/data/bad/elevation_grid_short.wrl")});
  EXPECT_EQ(grid.status, 2) << grid.err;
  EXPECT_NE(grid.err.find("elevation_grid_short.wrl:2: error: the 1st ElevationGrid has 4 heights, needs "
                          "xDimension x zDimension = 20000 x 20000 = 400000000"),
            std::string::npos)
      << grid.err;
  const auto dae = runTourgen({"inspect", sourcePath("tests/data/bad/collada_nan_index.dae")});
  EXPECT_EQ(dae.status, 2) << dae.err;
  EXPECT_NE(dae.err.find("collada_nan_index.dae:8: error: the <p> index list holds \"nan\", not a whole number"),
            std::string::npos)
      << dae.err;
}

TEST(CliInspect, ColladaInstancingBombsAndCyclesAreRefusedBeforeTheImporter) {
  // 30 levels of a node placing the one below twice (2^30 copies), and two nodes placing
  // each other; a node placed twice loads as two copies.
  const auto bomb = runTourgen({"inspect", sourcePath("tests/data/bad/collada_instancing_bomb.dae")});
  EXPECT_EQ(bomb.status, 2) << bomb.err;
  EXPECT_NE(bomb.err.find("expand to more than 1000000 node copies"), std::string::npos) << bomb.err;
  const auto cycle = runTourgen({"inspect", sourcePath("tests/data/bad/collada_instancing_cycle.dae")});
  EXPECT_EQ(cycle.status, 2) << cycle.err;
  EXPECT_NE(cycle.err.find("node \"A\" instances itself (through <instance_node>)"), std::string::npos) << cycle.err;
  const auto ok = runTourgen({"inspect", "--json", sourcePath("tests/data/good/collada_instance_node.dae")});
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["triangles"], 2);
}

TEST(CliInspect, AGltfNodeChainTooDeepOrACycleIsRefusedBeforeTheImporter) {
  // A chain of 20,000 glTF nodes overflowed assimp's stack (a signal, no message).
  const Scratch scratch("gltf");
  auto gltf = [&](const std::string& name, const nlohmann::json& nodes) {
    return scratch.write(name, nlohmann::json{{"asset", {{"version", "2.0"}}}, {"scene", 0},
                                              {"scenes", {{{"nodes", {0}}}}}, {"nodes", nodes}}.dump());
  };
  nlohmann::json chain = nlohmann::json::array();
  for (int k = 0; k < 20000; ++k) chain.push_back(k + 1 < 20000 ? nlohmann::json{{"children", {k + 1}}} : nlohmann::json::object());
  const auto deep = runTourgen({"inspect", gltf("chain.gltf", chain)});
  EXPECT_TRUE(deep.exited) << deep.err;
  EXPECT_EQ(deep.status, 2) << deep.err;
  EXPECT_NE(deep.err.find("chain.gltf: error: the node hierarchy nests more than 1000 levels deep"), std::string::npos)
      << deep.err;
  const nlohmann::json cycle = {{{"children", {1}}}, {{"children", {0}}}};
  const auto loop = runTourgen({"inspect", gltf("cycle.gltf", cycle)});
  EXPECT_TRUE(loop.exited) << loop.err;
  EXPECT_EQ(loop.status, 2) << loop.err;
  EXPECT_NE(loop.err.find("is listed among its own descendants"), std::string::npos) << loop.err;
  // A node with two parents: 30 levels of them would be 2^30 copies for the importer.
  nlohmann::json doubling = nlohmann::json::array();
  for (int k = 0; k < 30; ++k) doubling.push_back(nlohmann::json{{"children", {k + 1, k + 1}}});
  doubling.push_back(nlohmann::json::object());
  const auto twice = runTourgen({"inspect", gltf("doubling.gltf", doubling)});
  EXPECT_EQ(twice.status, 2) << twice.err;
  EXPECT_NE(twice.err.find("doubling.gltf: error: node 1 is a child of node 0 twice; glTF's node hierarchy must be a "
                           "set of trees"),
            std::string::npos)
      << twice.err;
  const nlohmann::json diamond = {{{"children", {1, 2}}}, {{"children", {3}}}, {{"children", {3}}}, nlohmann::json::object()};
  const auto two = runTourgen({"inspect", gltf("diamond.gltf", diamond)});
  EXPECT_EQ(two.status, 2) << two.err;
  EXPECT_NE(two.err.find("node 3 is a child of node 1 and of node 2"), std::string::npos) << two.err;
}

TEST(CliInspect, AnIfcWithADanglingReferenceOrEntityZeroIsRefusedAtItsLine) {
  // Each crashed assimp's IFC importer (a signal, no message).
  const Scratch scratch("ifc");
  auto ifc = [&](const std::string& name, const std::string& data) {
    return scratch.write(name, "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('x'),'2;1');\n"
                               "FILE_NAME('a.ifc','2020',(''),(''),'','','');\nFILE_SCHEMA(('IFC2X3'));\nENDSEC;\nDATA;\n" +
                                   data + "ENDSEC;\nEND-ISO-10303-21;\n");
  };
  const std::string points = "#1= IFCCARTESIANPOINT((0.,0.,0.));\n#2= IFCAXIS2PLACEMENT3D(#1,$,$);\n";
  const auto dangling = runTourgen({"inspect", ifc("dangling.ifc", points + "#3= IFCEXTRUDEDAREASOLID(#99999999999,#2,$,2.7);\n")});
  EXPECT_TRUE(dangling.exited) << dangling.err;
  EXPECT_EQ(dangling.status, 2);
  EXPECT_NE(dangling.err.find("dangling.ifc:10: error: a reference to #99999999999, which the file does not define"),
            std::string::npos) << dangling.err;
  const auto zero = runTourgen({"inspect", ifc("zero.ifc", "#0= IFCCARTESIANPOINT((0.,0.,0.));\n" + points)});
  EXPECT_TRUE(zero.exited) << zero.err;
  EXPECT_EQ(zero.status, 2);
  EXPECT_NE(zero.err.find("zero.ifc:8: error: an entity is numbered #0"), std::string::npos) << zero.err;
  // A '#' inside a string is text, not a reference.
  const auto text = runTourgen({"inspect", ifc("text.ifc", points + "#3= IFCLABEL('see #42 and it''s #43');\n")});
  EXPECT_EQ(text.err.find("a reference to #4"), std::string::npos) << text.err;
}

TEST(CliInspect, APrototypeThatInstantiatesItselfIsRefusedAtItsLine) {
  // A PROTO containing itself made Coin recurse until it crashed.
  const Scratch scratch("proto");
  auto wrl = [&](const std::string& name, const std::string& text) { return scratch.write(name, "#VRML V2.0 utf8\n" + text); };
  const auto self = runTourgen({"inspect", wrl("self.wrl", "PROTO Loop [ field SFFloat s 1 ] {\n"
                                                           "  Transform { children [ Loop { } Shape { geometry Box {} } ] }\n}\n"
                                                           "Loop { }\n")});
  EXPECT_TRUE(self.exited) << self.err;
  EXPECT_EQ(self.status, 2);
  EXPECT_NE(self.err.find("self.wrl:2: error: PROTO Loop -> Loop instantiates itself"), std::string::npos) << self.err;
  const auto pair = runTourgen({"inspect", wrl("pair.wrl", "PROTO A [ ] { Group { children [ B { } ] } }\n"
                                                           "PROTO B [ ] { Group { children [ A { } ] } }\n"
                                                           "Shape { geometry Box {} }\n")});
  EXPECT_TRUE(pair.exited) << pair.err;
  EXPECT_EQ(pair.status, 2);
  EXPECT_NE(pair.err.find("pair.wrl:2: error: PROTO A -> B -> A instantiates itself"), std::string::npos) << pair.err;
  // Nested PROTOs without a cycle, and PROTO text in comments and strings, load.
  const auto fine = runTourgen({"inspect", "--json", wrl("fine.wrl", "# PROTO Fake [ ] { Fake { } }\n"
                                                                     "PROTO Box2 [ ] { Shape { geometry Box { } } }\n"
                                                                     "PROTO Two [ ] { Group { children [ Box2 { } Box2 { } ] } }\n"
                                                                     "Two { }\n"
                                                                     "WorldInfo { info \"PROTO X [ ] { X { } }\" }\n")});
  ASSERT_EQ(fine.status, 0) << fine.err;
  EXPECT_EQ(nlohmann::json::parse(fine.out)["triangles"], 24);
}

TEST(CliInspect, ADeviceIsNamedForWhatItIs) {
  const auto r = runTourgen({"inspect", "/dev/zero"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/dev/zero: error: is a character device, not a model file"), std::string::npos) << r.err;
}

TEST(CliInspect, UnitsAndUpOptions) {
  const auto r = runTourgen({"inspect", "--json", "--up", "z", "--units", "0.5",
                             sourcePath("tests/data/good/one_box.wrl")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["bounds_m"]["max"][0].get<double>(), 5.5);
  EXPECT_DOUBLE_EQ(j["bounds_m"]["min"][1].get<double>(), -2.5);
}

TEST(CliInspect, AModelOfNoTrianglesIsReportedAndTheCommandsThatNeedTrianglesRefuseIt) {
  // Valid files that hold no surface (tests/data/constructs/empty-scene-*): only a PROTO
  // declaration (VRML97), a Background (X3D XML), lines and points (classic X3D); and
  // files of tests/data/bad that read, with warnings, as no triangles. inspect: exit 0,
  // "triangles 0", no bounds, a warning that plan, render and run refuse it.
  const std::string refuse = "the model has no triangles (nothing with a surface to walk around or render); plan, "
                             "render and run refuse it";
  struct Case {
    std::string file;
    std::size_t warnings_before;  // the loader's own, said before the one above
  };
  const std::vector<Case> cases = {{sourcePath("tests/data/constructs/empty-scene-proto-only.wrl"), 0},
                                   {sourcePath("tests/data/constructs/empty-scene-background.x3d"), 0},
                                   {sourcePath("tests/data/constructs/empty-scene-lines-points.x3dv"), 2},
                                   {sourcePath("tests/data/bad/zero_triangles.wrl"), 1},
                                   {sourcePath("tests/data/bad/missing_inline.wrl"), 1}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const auto text = runTourgen({"inspect", c.file});
    ASSERT_EQ(text.status, 0) << text.err;
    EXPECT_NE(text.out.find("  triangles   0\n"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("  bounds      none (no triangles)\n"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("warnings    " + std::to_string(c.warnings_before + 1) + "\n"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find(c.file + ": warning: " + refuse + "\n"), std::string::npos) << text.out;
    const auto json = runTourgen({"inspect", "--json", c.file});
    ASSERT_EQ(json.status, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j["triangles"], 0);
    EXPECT_TRUE(j["bounds_m"].is_null());
    ASSERT_EQ(j["warnings"].size(), c.warnings_before + 1);
    EXPECT_EQ(j["warnings"].back()["message"], refuse);
    // --strict: the warning (the first one) refuses it, as plan --strict would.
    const auto strict = runTourgen({"inspect", c.file, "--strict"});
    EXPECT_EQ(strict.status, 2);
    EXPECT_EQ(std::count(strict.err.begin(), strict.err.end(), '\n'), 1) << strict.err;
    EXPECT_NE(strict.err.find("--strict"), std::string::npos) << strict.err;
  }
  EXPECT_EQ(runTourgen({"inspect", sourcePath("tests/data/constructs/empty-scene-background.x3d"), "--strict"}).err,
            sourcePath("tests/data/constructs/empty-scene-background.x3d") + ": error: " + refuse +
                " (--strict refuses a model with warnings)\n");
  // plan, render and run (and slice) refuse it as before: exit 2, one error, no output.
  const Scratch scratch("empty");
  const std::string model = sourcePath("tests/data/constructs/empty-scene-proto-only.wrl");
  const std::string tour = scratch.write("tour.yaml", "model: " + model +
                                                          "\nguide:\n  start: {position: [0, 0], heading: 0}\n  stops:\n"
                                                          "    - {position: [5, 0], dwell: 1}\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"plan", tour}, std::vector<std::string>{"render", tour},
        std::vector<std::string>{"run", tour}, std::vector<std::string>{"slice", model}}) {
    SCOPED_TRACE(args[0]);
    std::vector<std::string> with_out = args;
    with_out.insert(with_out.end(), {"--out", (scratch.dir / "out").string()});
    const auto r = runTourgen(with_out);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err, model + ": error: the model has no triangles (nothing with a surface to walk around or render)\n");
    EXPECT_FALSE(std::filesystem::exists(scratch.dir / "out"));
  }
  // A broken file stays an error in inspect: exit 2 (the bad inputs above, and this one).
  const std::string broken = scratch.write("broken.wrl", "#VRML V2.0 utf8\nPROTO Crate [ ] { Shape { geometry Box { }\n");
  const auto r = runTourgen({"inspect", broken});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(": error: "), std::string::npos) << r.err;
}

TEST(CliInspect, HelpHasExamplesAndVersionPrints) {
  const auto help = runTourgen({"inspect", "--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("Examples:"), std::string::npos) << help.out;
  const auto version = runTourgen({"--version"});
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out.rfind("tourgen ", 0), 0u) << version.out;
}

}  // namespace
}  // namespace tourgen
