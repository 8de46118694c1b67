// The demo factory (models/factory.wrl) meets the brief of issue 2.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

#include "test_paths.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

TEST(DemoFactory, LoadsWithoutWarningsAndHasTheSizeAndContentOfAHall) {
  const std::string path = test::sourcePath("models/factory.wrl");
  Diagnostics diag;
  auto s = loadScene(path, {}, diag);
  ASSERT_TRUE(s) << formatDiagnostic(*diag.firstError());
  for (const Diagnostic& w : diag.warnings()) ADD_FAILURE() << formatDiagnostic(w);
  EXPECT_GE(s->triangleCount(), 20000u);
  EXPECT_LE(s->triangleCount(), 300000u);
  const Vec3f size = s->bounds().size();
  EXPECT_GE(size.x, 60.0f);
  EXPECT_GE(size.z, 40.0f);
  EXPECT_TRUE(s->has_background);
  EXPECT_GE(s->lights.size(), 2u);
  EXPECT_GE(s->viewpoints.size(), 2u);
  EXPECT_GE(s->objects.size(), 50u);
  EXPECT_GE(s->materials.size(), 8u);

  // At least four machine kinds as PROTOs, each instanced.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::set<std::string> protos;
  const std::regex proto_re("PROTO\\s+([A-Za-z_][A-Za-z0-9_]*)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), proto_re); it != std::sregex_iterator(); ++it)
    protos.insert((*it)[1]);
  EXPECT_GE(protos.size(), 4u);
  for (const std::string& p : protos) {
    const std::regex use_re("\\b" + p + "\\s*\\{");
    auto uses = std::distance(std::sregex_iterator(text.begin(), text.end(), use_re), std::sregex_iterator());
    EXPECT_GE(uses, 1) << "PROTO " << p << " is never instanced";
  }
}

}  // namespace
}  // namespace tourgen
