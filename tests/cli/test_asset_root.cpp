// --asset-root DIR (issue 30, item 7): the folder a model's references may resolve in
// instead of the model's own folder; one that is not an existing folder exits 2 naming
// the flag, on every command that loads a model.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace tourgen {
namespace {

using test::runTourgen;

/// dir/models/m.wrl: a Box, and an Inline of dir/library/part.wrl (another Box).
struct LibraryModel {
  LibraryModel() {
    std::filesystem::create_directories(scratch.dir / "models");
    std::filesystem::create_directories(scratch.dir / "library");
    std::ofstream(scratch.dir / "library" / "part.wrl") << "#VRML V2.0 utf8\nShape { geometry Box { } }\n";
    model = (scratch.dir / "models" / "m.wrl").string();
    std::ofstream(model) << "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"../library/part.wrl\" }\n";
  }
  test::ScratchDir scratch{"asset_root"};
  std::string model;
};

TEST(CliAssetRoot, ANonexistentAssetRootExitsTwoNamingTheFlag) {
  const LibraryModel m;
  const std::string tour = test::sourcePath("tours/factory-demo.yaml");
  const std::string out = (m.scratch.dir / "out").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", m.model, "--asset-root", "/nonexistent"},
        std::vector<std::string>{"--asset-root", "/nonexistent", "inspect", m.model},
        std::vector<std::string>{"slice", m.model, "--asset-root", "/nonexistent", "--out", out},
        std::vector<std::string>{"plan", tour, "--asset-root", "/nonexistent", "--out", out},
        std::vector<std::string>{"inspect", m.model, "--asset-root", m.model}}) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    const auto r = runTourgen(args);
    ASSERT_TRUE(r.exited);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find("--asset-root"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("must be an existing folder"), std::string::npos) << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST(CliAssetRoot, TheModelInlinesFromTheNamedRootOnly) {
  const LibraryModel m;
  {  // without it: the library is outside the model's folder, skipped with a warning
    const auto r = runTourgen({"inspect", "--json", m.model});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["triangles"], 12);
    ASSERT_EQ(j["warnings"].size(), 1u) << r.out;
    const std::string w = j["warnings"][0]["message"];
    EXPECT_NE(w.find("\"../library/part.wrl\""), std::string::npos) << w;
    EXPECT_NE(w.find("--asset-root"), std::string::npos) << w;
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", "--json", m.model, "--asset-root", m.scratch.dir.string()},
        std::vector<std::string>{"--asset-root", m.scratch.dir.string(), "inspect", "--json", m.model}}) {
    const auto r = runTourgen(args);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["triangles"], 24) << "the library's part is read";
    EXPECT_EQ(j["warnings"].size(), 0u) << r.out;
  }
  {  // --strict refuses the model that reaches outside, naming the URL
    const auto r = runTourgen({"inspect", m.model, "--strict"});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("\"../library/part.wrl\""), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace tourgen
