// References a model makes to other files (issue 30, item 7): Inline, EXTERNPROTO,
// ImageTexture (VRML97 and X3D), Inventor File and Texture2, glTF buffers and images, and
// OBJ material libraries resolve only inside the model's folder tree or the asset root;
// anything else is skipped with a warning naming the URL, and no message ever quotes bytes
// of a file that is not a model.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_paths.h"
#include "tourgen/base/limits.h"
#include "tourgen/scene/load.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// dir/models holds the model; dir/victim holds files a model must not read.
class References : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(models());
    fs::create_directories(victim());
    std::ofstream(victim() / "secret.txt") << "SECRET-TOKEN-1234 the first line of a file that is no model\n"
                                            << "API_KEY=SECRET-TOKEN-5678\n";
    std::ofstream(victim() / "secret.bin", std::ios::binary) << std::string(36, 'S') << "SECRET-TOKEN-bin";
    std::ofstream(victim() / "tex.png", std::ios::binary) << "SECRET-TOKEN-png";
    // A real model, outside the model's folder: found and parsed, it would add 12 triangles.
    std::ofstream(victim() / "real.wrl") << "#VRML V2.0 utf8\nShape { geometry Box { } }\n";
  }
  fs::path models() const { return scratch_.dir / "models"; }
  fs::path victim() const { return scratch_.dir / "victim"; }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = models() / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  test::ScratchDir scratch_{"references"};
};

/// No diagnostic quotes the victim's bytes or /etc/passwd's.
void expectNoLeak(const Diagnostics& d) {
  for (const Diagnostic& item : d.items()) {
    EXPECT_EQ(item.message.find("SECRET-TOKEN"), std::string::npos) << formatDiagnostic(item);
    EXPECT_EQ(item.message.find("root:"), std::string::npos) << formatDiagnostic(item);
    EXPECT_EQ(item.message.find("API_KEY"), std::string::npos) << formatDiagnostic(item);
  }
}

/// The warning that names `url` (in quotes) and says it lies outside; nullptr if none.
const Diagnostic* outsideWarning(const Diagnostics& d, const std::string& url) {
  for (const Diagnostic& item : d.items())
    if (item.severity == Severity::Warning && item.message.find("\"" + url) != std::string::npos &&
        item.message.find("outside") != std::string::npos && item.message.find("--asset-root") != std::string::npos)
      return &item;
  return nullptr;
}

std::string allMessages(const Diagnostics& d) {
  std::string s;
  for (const Diagnostic& item : d.items()) s += formatDiagnostic(item) + "\n";
  return s;
}

const std::vector<std::string>& outsideUrls() {
  static const std::vector<std::string> urls = {
      "/etc/passwd", "../../../../../../../../etc/passwd", "file:///etc/passwd", "%2fetc%2fpasswd",
      "../victim/secret.txt", "%2e%2e/victim/secret.txt", "file:../victim/secret.txt", "../victim/real.wrl",
      "/proc/self/environ"};
  return urls;
}

TEST_F(References, AnInlineOutsideTheModelsFolderIsSkippedWithAWarningNamingItsUrl) {
  for (const std::string& url : outsideUrls()) {
    SCOPED_TRACE(url);
    const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"" + url + "\" }\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 12u) << "only the Box: the outside file is not read";
    const Diagnostic* w = outsideWarning(d, url);
    ASSERT_NE(w, nullptr) << allMessages(d);
    EXPECT_EQ(w->line, 3);
    EXPECT_EQ(w->file, m);
    expectNoLeak(d);
  }
}

TEST_F(References, AStrictLoadRefusesAnInlineOutsideTheFolderWithoutQuotingIt) {
  const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"/etc/passwd\" }\n");
  LoadOptions o;
  o.strict = true;
  Diagnostics d;
  EXPECT_FALSE(loadScene(m, o, d));
  ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
  EXPECT_NE(d.firstError()->message.find("\"/etc/passwd\""), std::string::npos) << allMessages(d);
  expectNoLeak(d);
}

TEST_F(References, AnInlineInsideTheFolderTreeStillLoads) {
  write("parts/a.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"../b.wrl\" }\n");
  write("b.wrl", "#VRML V2.0 utf8\nTransform { translation 5 0 0 children Shape { geometry Box { } } }\n");
  const std::string m = write("m.wrl", "#VRML V2.0 utf8\nInline { url \"parts/a.wrl\" }\nInline { url \"./parts/../parts/a.wrl\" }\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 48u);
  EXPECT_EQ(d.warningCount(), 0) << allMessages(d);
}

TEST_F(References, ASymlinkInsideTheFolderThatPointsOutsideIsRefused) {
  fs::create_symlink(victim() / "real.wrl", models() / "link.wrl");
  fs::create_directory_symlink(victim(), models() / "linked_folder");
  for (const std::string url : {"link.wrl", "linked_folder/real.wrl"}) {
    SCOPED_TRACE(url);
    const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"" + url + "\" }\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 12u) << "the linked model is not read";
    EXPECT_NE(outsideWarning(d, url), nullptr) << allMessages(d);
  }
  // A symlink that stays inside is followed.
  write("parts/a.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
  fs::create_symlink(models() / "parts" / "a.wrl", models() / "inside_link.wrl");
  const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"inside_link.wrl\" }\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 24u);
  EXPECT_EQ(d.warningCount(), 0) << allMessages(d);
}

TEST_F(References, TheAssetRootReplacesTheModelsFolder) {
  fs::create_directories(scratch_.dir / "library");
  std::ofstream(scratch_.dir / "library" / "part.wrl") << "#VRML V2.0 utf8\nShape { geometry Box { } }\n";
  const std::string m =
      write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"../library/part.wrl\" }\n");
  {  // without it: outside the model's folder
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    EXPECT_NE(outsideWarning(d, "../library/part.wrl"), nullptr) << allMessages(d);
  }
  {  // the scratch folder as the root: the library is inside it
    LoadOptions o;
    o.asset_root = scratch_.dir.string();
    Diagnostics d;
    const auto s = loadScene(m, o, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 24u);
    EXPECT_EQ(d.warningCount(), 0) << allMessages(d);
  }
  {  // the library alone as the root: the model itself is read, its folder's files are not
    write("local.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n");
    const std::string m2 = write("m2.wrl", "#VRML V2.0 utf8\nInline { url \"../library/part.wrl\" }\n"
                                           "Inline { url \"local.wrl\" }\n");
    LoadOptions o;
    o.asset_root = (scratch_.dir / "library").string();
    Diagnostics d;
    const auto s = loadScene(m2, o, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    const Diagnostic* w = outsideWarning(d, "local.wrl");
    ASSERT_NE(w, nullptr) << allMessages(d);
    EXPECT_NE(w->message.find("library"), std::string::npos) << "names the root: " << w->message;
  }
  {  // a root that is no folder is refused
    LoadOptions o;
    o.asset_root = (scratch_.dir / "no_such_folder").string();
    Diagnostics d;
    EXPECT_FALSE(loadScene(m, o, d));
    ASSERT_EQ(d.errorCount(), 1);
    EXPECT_NE(d.firstError()->message.find("asset root"), std::string::npos) << allMessages(d);
  }
}

TEST_F(References, AnExternProtoOutsideTheFolderIsSkippedWithAWarningNamingItsUrl) {
  for (const std::string& url : outsideUrls()) {
    SCOPED_TRACE(url);
    const std::string m = write("m.wrl", "#VRML V2.0 utf8\nEXTERNPROTO Part [ ] \"" + url +
                                             "#Part\"\nShape { geometry Box { } }\nPart { }\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 12u);
    const Diagnostic* w = outsideWarning(d, url);
    ASSERT_NE(w, nullptr) << allMessages(d);
    EXPECT_EQ(w->line, 2);
    expectNoLeak(d);
  }
  // Inside the folder: the PROTO is read and instanced.
  write("protos/part.wrl", "#VRML V2.0 utf8\nPROTO Part [ ] { Shape { geometry Box { } } }\n");
  const std::string m = write("m.wrl", "#VRML V2.0 utf8\nEXTERNPROTO Part [ ] \"protos/part.wrl#Part\"\n"
                                       "Shape { geometry Box { } }\nPart { }\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 24u);
  EXPECT_EQ(d.warningCount(), 0) << allMessages(d);
}

TEST_F(References, AnImageTextureOutsideTheFolderIsDroppedWithAWarning) {
  write("tex/wood.png", "not decoded by the loader");
  for (const std::string url : {"../victim/tex.png", "/etc/passwd", "file:///etc/passwd", "%2e%2e/victim/tex.png"}) {
    SCOPED_TRACE(url);
    const std::string m = write(
        "m.wrl", "#VRML V2.0 utf8\nShape {\n appearance Appearance { texture ImageTexture { url \"" + url +
                     "\" } }\n geometry Box { }\n}\nShape {\n appearance Appearance { texture ImageTexture { url "
                     "\"tex/wood.png\" } }\n geometry Sphere { }\n}\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    const Diagnostic* w = outsideWarning(d, url);
    ASSERT_NE(w, nullptr) << allMessages(d);
    EXPECT_EQ(w->line, 3);
    bool inside_kept = false;
    for (const Material& mat : s->materials) {
      EXPECT_EQ(mat.texture_file.find("victim"), std::string::npos) << mat.texture_file;
      EXPECT_EQ(mat.texture_file.find("/etc/"), std::string::npos) << mat.texture_file;
      if (mat.texture_file == fs::weakly_canonical(models() / "tex" / "wood.png").string() ||
          mat.texture_file == (models() / "tex" / "wood.png").string())
        inside_kept = true;
    }
    EXPECT_TRUE(inside_kept) << "the texture inside the folder is kept";
    expectNoLeak(d);
  }
}

TEST_F(References, AnInventorFileOutsideTheFolderIsSkippedWithAWarning) {
  write("parts/p.iv", "#Inventor V2.1 ascii\nSeparator { Translation { translation 5 0 0 } Cube { } }\n");
  for (const std::string& url : {std::string("../victim/secret.txt"), std::string("/etc/passwd"),
                                 std::string("../victim/real.wrl")}) {
    SCOPED_TRACE(url);
    const std::string m = write("m.iv", "#Inventor V2.1 ascii\nSeparator {\n Cube { }\n File { name \"" + url +
                                            "\" }\n File { name \"parts/p.iv\" }\n}\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 24u) << "the Cube and the File inside the folder";
    const Diagnostic* w = outsideWarning(d, url);
    ASSERT_NE(w, nullptr) << allMessages(d);
    EXPECT_EQ(w->line, 4);
    expectNoLeak(d);
  }
}

TEST_F(References, AnInventorFileInsideTheFolderThatIsNoModelIsNotQuoted) {
  write("notes.txt", "SECRET-TOKEN-1234 notes, not a model\n");
  const std::string m = write("m.iv", "#Inventor V2.1 ascii\nSeparator {\n Cube { }\n File { name \"notes.txt\" }\n}\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  // Skipped with a warning, or refused with one error: either way, without its bytes.
  if (s) EXPECT_GE(d.warningCount(), 1) << allMessages(d);
  else EXPECT_EQ(d.errorCount(), 1) << allMessages(d);
  EXPECT_NE(allMessages(d).find("notes.txt"), std::string::npos) << allMessages(d);
  expectNoLeak(d);
}

TEST_F(References, AnInventorTextureOutsideTheFolderIsSkippedWithAWarning) {
  const std::string m = write("m.iv", "#Inventor V2.1 ascii\nSeparator {\n Texture2 { filename \"../victim/tex.png\" }\n"
                                      " Cube { }\n}\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 12u);
  EXPECT_NE(outsideWarning(d, "../victim/tex.png"), nullptr) << allMessages(d);
  expectNoLeak(d);
}

TEST_F(References, X3dInlinesAndTexturesOutsideTheFolderAreSkippedWithAWarning) {
  write("tex/wood.png", "not decoded by the loader");
  const std::string m = write(
      "m.x3d",
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D profile=\"Interchange\" version=\"3.3\">\n<Scene>\n"
      "<Shape><Box/></Shape>\n"
      "<Inline url='\"../victim/real.wrl\"'/>\n"
      "<Inline url='\"/etc/passwd\"'/>\n"
      "<Shape><Appearance><ImageTexture url='\"../victim/tex.png\"'/></Appearance><Sphere/></Shape>\n"
      "</Scene>\n</X3D>\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  const Diagnostic* inl = outsideWarning(d, "../victim/real.wrl");
  ASSERT_NE(inl, nullptr) << allMessages(d);
  EXPECT_EQ(inl->line, 5);
  const Diagnostic* passwd = outsideWarning(d, "/etc/passwd");
  ASSERT_NE(passwd, nullptr) << allMessages(d);
  EXPECT_EQ(passwd->line, 6);
  const Diagnostic* tex = outsideWarning(d, "../victim/tex.png");
  ASSERT_NE(tex, nullptr) << allMessages(d);
  EXPECT_EQ(tex->line, 7);
  for (const Material& mat : s->materials) EXPECT_EQ(mat.texture_file.find("victim"), std::string::npos);
  expectNoLeak(d);
}

TEST_F(References, AFileThatIsNoModelIsNeverQuoted) {
  write("notes.txt", "SECRET-TOKEN-1234 notes, not a model\n");
  {  // as an Inline
    const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"notes.txt\" }\n");
    Diagnostics d;
    loadScene(m, {}, d);
    EXPECT_NE(allMessages(d).find("notes.txt"), std::string::npos) << allMessages(d);
    expectNoLeak(d);
  }
  // As the model itself, under every name the VRML and X3D readers take.
  for (const char* name : {"secret.wrl", "secret.iv", "secret.x3dv", "secret.x3d", "secret.wrz"}) {
    SCOPED_TRACE(name);
    const std::string m = write(name, "SECRET-TOKEN-1234 notes, not a model\nAPI_KEY=SECRET-TOKEN-5678\n");
    Diagnostics d;
    EXPECT_FALSE(loadScene(m, {}, d));
    ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
    expectNoLeak(d);
  }
  {  // an XML file that is not X3D
    const std::string m = write("other.x3d", "<?xml version=\"1.0\"?>\n<SECRET-TOKEN-1234/>\n");
    Diagnostics d;
    EXPECT_FALSE(loadScene(m, {}, d));
    ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
    expectNoLeak(d);
  }
}

/// tests/data/good/two_triangles.gltf with its data: buffer replaced by `buffer_uri`, and
/// with `image_uri` (when given) as its material's base colour texture.
std::string gltfWith(const std::string& buffer_uri, const std::string& image_uri = "") {
  std::ifstream in(test::sourcePath("tests/data/good/two_triangles.gltf"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string data_uri = "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAEAAAAAA";
  const std::size_t at = text.find(data_uri);
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return text;
  text.replace(at, data_uri.size(), buffer_uri);
  if (!image_uri.empty()) {
    const std::string factor = "\"baseColorFactor\"";
    const std::size_t f = text.find(factor);
    EXPECT_NE(f, std::string::npos);
    text.insert(f, "\"baseColorTexture\": {\"index\": 0},\n    ");
    const std::size_t buffers = text.find("\"buffers\"");
    text.insert(buffers, "\"textures\": [{\"source\": 0}],\n \"images\": [{\"uri\": \"" + image_uri + "\"}],\n ");
  }
  return text;
}

/// The 36 bytes of two_triangles.gltf's data: buffer (one triangle).
std::string triangleBytes() {
  const unsigned char bytes[36] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80, 0x3f, 0, 0,
                                   0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x40, 0, 0};
  return std::string(reinterpret_cast<const char*>(bytes), sizeof bytes);
}

TEST_F(References, AGltfBufferOutsideTheFolderIsNotRead) {
  std::ofstream(victim() / "triangle.bin", std::ios::binary) << triangleBytes();
  for (const std::string url : {"../victim/secret.bin", "../victim/triangle.bin", "/etc/passwd",
                                "..%2fvictim%2ftriangle.bin", "file:///etc/passwd"}) {
    SCOPED_TRACE(url);
    const std::string m = write("m.gltf", gltfWith(url));
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    // Without its buffer the model has no geometry: one error naming the URI.
    EXPECT_FALSE(s) << allMessages(d);
    ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
    EXPECT_NE(d.firstError()->message.find("\"" + url + "\""), std::string::npos) << allMessages(d);
    EXPECT_NE(d.firstError()->message.find("--asset-root"), std::string::npos) << allMessages(d);
    expectNoLeak(d);
  }
  // The same buffer inside the folder tree loads; and with --asset-root, outside too.
  std::ofstream(models() / "bufs.bin", std::ios::binary) << triangleBytes();
  fs::create_directories(models() / "bufs");
  std::ofstream(models() / "bufs" / "triangle.bin", std::ios::binary) << triangleBytes();
  for (const std::string url : {"bufs/triangle.bin", "./bufs/../bufs.bin"}) {
    SCOPED_TRACE(url);
    const std::string m = write("inside.gltf", gltfWith(url));
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 2u);
    EXPECT_EQ(d.warningCount(), 0) << allMessages(d);
  }
  LoadOptions o;
  o.asset_root = scratch_.dir.string();
  const std::string m = write("m.gltf", gltfWith("../victim/triangle.bin"));
  Diagnostics d;
  const auto s = loadScene(m, o, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 2u);
}

TEST_F(References, AGltfBufferBehindASymlinkOutsideTheFolderIsNotRead) {
  std::ofstream(victim() / "triangle.bin", std::ios::binary) << triangleBytes();
  fs::create_symlink(victim() / "triangle.bin", models() / "triangle.bin");
  const std::string m = write("m.gltf", gltfWith("triangle.bin"));
  Diagnostics d;
  EXPECT_FALSE(loadScene(m, {}, d));
  ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
  EXPECT_NE(d.firstError()->message.find("\"triangle.bin\""), std::string::npos) << allMessages(d);
}

TEST_F(References, AGltfImageOutsideTheFolderIsDroppedWithAWarning) {
  std::ofstream(models() / "triangle.bin", std::ios::binary) << triangleBytes();
  write("tex/wood.png", "not decoded by the loader");
  for (const std::string url : {"../victim/tex.png", "/etc/passwd"}) {
    SCOPED_TRACE(url);
    const std::string m = write("m.gltf", gltfWith("triangle.bin", url));
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_EQ(s->triangleCount(), 2u);
    EXPECT_NE(outsideWarning(d, url), nullptr) << allMessages(d);
    for (const Material& mat : s->materials) {
      EXPECT_EQ(mat.texture_file.find("victim"), std::string::npos) << mat.texture_file;
      EXPECT_EQ(mat.texture_file.find("/etc/"), std::string::npos) << mat.texture_file;
    }
    expectNoLeak(d);
  }
  // Inside the folder the image is the material's texture (and, the mesh having no texture
  // coordinates, the warning about those names it: it was taken).
  const std::string m = write("inside.gltf", gltfWith("triangle.bin", "tex/wood.png"));
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(outsideWarning(d, "tex/wood.png"), nullptr) << allMessages(d);
  EXPECT_NE(allMessages(d).find("tex/wood.png\" but no texture coordinates"), std::string::npos) << allMessages(d);
}

TEST_F(References, AnObjMaterialLibraryOutsideTheFolderIsNotRead) {
  // The .mtl assimp opens itself: through tourgen's file system, which refuses it.
  std::ofstream(victim() / "evil.mtl") << "newmtl Red\nKd 1 0 0\nmap_Kd SECRET-TOKEN-1234.png\n";
  const std::string m = write("m.obj", "mtllib ../victim/evil.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl Red\nf 1 2 3\n");
  Diagnostics d;
  const auto s = loadScene(m, {}, d);
  ASSERT_TRUE(s) << allMessages(d);
  EXPECT_EQ(s->triangleCount(), 1u);
  EXPECT_NE(outsideWarning(d, "../victim/evil.mtl"), nullptr) << allMessages(d);
  for (const Material& mat : s->materials) EXPECT_EQ(mat.texture_file.find("SECRET"), std::string::npos);
  expectNoLeak(d);
}

TEST_F(References, AFileOutsideTheFolderIsNeverOpenedNotEvenToLookForIt) {
  // A FIFO blocks whoever opens it until a writer comes: Coin's search for an image or a
  // File opened each candidate (only to see that it is there), and the load hung until its
  // reader was stopped. Outside the folder nothing is opened, so each model loads at once.
  ASSERT_EQ(::mkfifo((victim() / "fifo").c_str(), 0600), 0);
  std::ofstream(models() / "triangle.bin", std::ios::binary) << triangleBytes();
  struct Timeout {  // a reader that hangs is stopped after 10 s (and the default is back after)
    double before_s = loadTimeoutSeconds();
    Timeout() { setLoadTimeoutSeconds(10); }
    ~Timeout() { setLoadTimeoutSeconds(before_s); }
  } timeout;
  const std::vector<std::pair<std::string, std::string>> models_ = {
      {"inline.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"../victim/fifo\" }\n"},
      {"texture.wrl", "#VRML V2.0 utf8\nShape { appearance Appearance { texture ImageTexture { url \"../victim/fifo\" } }"
                      " geometry Box { } }\n"},
      {"proto.wrl", "#VRML V2.0 utf8\nEXTERNPROTO Part [ ] \"../victim/fifo#Part\"\nShape { geometry Box { } }\nPart { }\n"},
      {"file.iv", "#Inventor V2.1 ascii\nSeparator {\n Cube { }\n File { name \"../victim/fifo\" }\n}\n"},
      {"texture2.iv", "#Inventor V2.1 ascii\nSeparator {\n Texture2 { filename \"../victim/fifo\" }\n Cube { }\n}\n"},
      {"texture.x3d", "<X3D><Scene><Shape><Appearance><ImageTexture url='\"../victim/fifo\"'/></Appearance><Box/></Shape>"
                      "</Scene></X3D>\n"},
      {"image.gltf", gltfWith("triangle.bin", "../victim/fifo")},
  };
  for (const auto& [name, text] : models_) {
    SCOPED_TRACE(name);
    const std::string m = write(name, text);
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    EXPECT_NE(outsideWarning(d, "../victim/fifo"), nullptr) << allMessages(d);
  }
}

TEST_F(References, AFifoADeviceOrAFolderInsideTheFolderIsNamedAsSuchAndNeverOpened) {
  // Inside the root a reference is resolved with stat() to a regular file before anything
  // opens it: a texture naming a FIFO is dropped with a warning that says so, an Inventor
  // File naming one (or a device, or a folder) refuses the model at its line, as a File
  // naming nothing does (its children are part of the model).
  ASSERT_EQ(::mkfifo((models() / "fifo.png").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((models() / "fifo.iv").c_str(), 0600), 0);
  fs::create_directories(models() / "folder.iv");
  struct Timeout {
    double before_s = loadTimeoutSeconds();
    Timeout() { setLoadTimeoutSeconds(10); }
    ~Timeout() { setLoadTimeoutSeconds(before_s); }
  } timeout;
  {
    const std::string m = write("texture.wrl", "#VRML V2.0 utf8\nShape { appearance Appearance {\n texture ImageTexture { url "
                                               "\"fifo.png\" } } geometry Box { } }\n");
    Diagnostics d;
    const auto s = loadScene(m, {}, d);
    ASSERT_TRUE(s) << allMessages(d);
    ASSERT_EQ(d.warningCount(), 1) << allMessages(d);
    EXPECT_EQ(d.items()[0].line, 3);
    EXPECT_NE(d.items()[0].message.find("texture \"fifo.png\" names a FIFO, not a regular file: not read"),
              std::string::npos)
        << allMessages(d);
    for (const Material& mat : s->materials) EXPECT_TRUE(mat.texture_file.empty()) << mat.texture_file;
  }
  {  // an Inline naming one is skipped, as a missing one is, with a warning that says what it is
    const std::string m = write("inline.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"fifo.iv\" }\n");
    Diagnostics d;
    ASSERT_TRUE(loadScene(m, {}, d)) << allMessages(d);
    ASSERT_EQ(d.warningCount(), 1) << allMessages(d);
    EXPECT_EQ(d.items()[0].line, 3);
    EXPECT_NE(d.items()[0].message.find("Inline \"fifo.iv\" names a FIFO, not a regular file: not read; skipped"),
              std::string::npos)
        << allMessages(d);
  }
  for (const auto& [name, kind] : std::vector<std::pair<std::string, std::string>>{
           {"fifo.iv", "a FIFO"}, {"folder.iv", "a folder"}, {"/dev/zero", "a device"}}) {
    SCOPED_TRACE(name);
    const std::string m = write("file.iv", "#Inventor V2.1 ascii\nSeparator {\n Cube { }\n File { name \"" + name + "\" }\n}\n");
    LoadOptions o;
    if (name[0] == '/') o.asset_root = "/";  // /dev/zero inside the root: only its kind keeps it out
    Diagnostics d;
    EXPECT_FALSE(loadScene(m, o, d));
    ASSERT_EQ(d.errorCount(), 1) << allMessages(d);
    EXPECT_EQ(d.firstError()->line, 4);
    EXPECT_NE(d.firstError()->message.find("File \"" + name + "\" names " + kind + ", not a regular file: not read"),
              std::string::npos)
        << allMessages(d);
  }
}

TEST_F(References, ReadInTheChildOrInProcessTheWarningsAreTheSame) {
  // The reader runs in a forked child by default; its warnings come back to the parent.
  const std::string m = write("m.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\nInline { url \"../victim/real.wrl\" }\n");
  LoadOptions in_process;
  in_process.in_process = true;
  Diagnostics child, here;
  ASSERT_TRUE(loadScene(m, {}, child)) << allMessages(child);
  ASSERT_TRUE(loadScene(m, in_process, here)) << allMessages(here);
  EXPECT_EQ(allMessages(child), allMessages(here));
  EXPECT_NE(outsideWarning(child, "../victim/real.wrl"), nullptr) << allMessages(child);
}

}  // namespace
}  // namespace tourgen
