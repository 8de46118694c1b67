// The renderer (issue 6): deterministic frames, a box exactly where a look-at written
// here (not the renderer's matrices) projects it, the avatar visible where the guide
// stands (and hidden behind a wall), GL objects released, textures it cannot draw said.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>
#include <filesystem>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "renderer/gl_test.h"
#include "test_paths.h"
#include "tourgen/export/tour_export.h"
#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"
#include "tourgen/base/limits.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// An axis-aligned box of 12 triangles (outward normals) in material `material`, part of
/// object `object` (named "box" or "box<object>" when new).
void addBox(Scene& s, float x0, float y0, float z0, float x1, float y1, float z1, uint32_t material, uint32_t object = 0) {
  const float c[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                         {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
  const float normals[6][3] = {{0, 0, -1}, {0, 0, 1}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}};
  for (int f = 0; f < 6; ++f)
    for (int tri : {0, 1}) {
      const int idx[3] = {faces[f][0], faces[f][tri ? 2 : 1], faces[f][tri ? 3 : 2]};
      for (int v : idx) {
        s.positions.insert(s.positions.end(), {c[v][0], c[v][1], c[v][2]});
        s.normals.insert(s.normals.end(), {normals[f][0], normals[f][1], normals[f][2]});
      }
      s.object_ids.push_back(object);
      s.material_ids.push_back(material);
    }
  while (s.objects.size() <= object) s.objects.push_back({s.objects.empty() ? "box" : "box" + std::to_string(s.objects.size())});
}

Scene oneBox() {
  Scene s;
  s.materials.resize(1);
  s.materials[0].diffuse = {0.9f, 0.1f, 0.1f};
  s.has_background = true;
  s.background_color = {0.2f, 0.4f, 0.6f};
  addBox(s, -1, 0, -1, 1, 2, 1, 0);
  return s;
}

class Render : public test::GLTest {};

/// Window coordinates (pixels, top row 0, x right) of a world point seen by `cam`, by a
/// look-at and pinhole built here, not with the renderer's matrices: the camera's axes
/// (right, up, back) from eye, target and up as gluLookAt defines them, then the
/// perspective divide by the depth in front of the eye with gluPerspective's focal
/// length 1 / tan(fov_y / 2). False for points not in front of the near plane.
bool project(const RenderCamera& cam, int w, int h, const float p[3], double& px, double& py) {
  const Eigen::Vector3d eye(cam.eye[0], cam.eye[1], cam.eye[2]), target(cam.target[0], cam.target[1], cam.target[2]);
  const Eigen::Vector3d up(cam.up[0], cam.up[1], cam.up[2]);
  const Eigen::Vector3d back = (eye - target).normalized();
  const Eigen::Vector3d right = up.cross(back).normalized();
  Eigen::Matrix3d world_to_camera;
  world_to_camera.row(0) = right;
  world_to_camera.row(1) = back.cross(right);
  world_to_camera.row(2) = back;
  const Eigen::Vector3d c = world_to_camera * (Eigen::Vector3d(p[0], p[1], p[2]) - eye);
  const double depth = -c.z();  // the camera looks down its -z
  if (depth < cam.near_m) return false;
  const double focal = 1.0 / std::tan(cam.fov_y_rad / 2), aspect = double(w) / h;
  const double ndc_x = focal / aspect * c.x() / depth, ndc_y = focal * c.y() / depth;
  px = (ndc_x * 0.5 + 0.5) * w;
  py = (0.5 - ndc_y * 0.5) * h;
  return true;
}

TEST_F(Render, OneBoxIsWhereAnIndependentLookAtProjectsItAndBackgroundElsewhere) {
  const Scene scene = oneBox();
  Diagnostics diag;
  const int W = 160, H = 120;
  SceneRenderer r(scene, W, H, 4, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  RenderCamera cam;
  cam.eye[0] = 3, cam.eye[1] = 2.5, cam.eye[2] = 5;
  cam.target[0] = 0, cam.target[1] = 1, cam.target[2] = 0;
  std::vector<uint8_t> rgb;
  r.draw(cam, nullptr, rgb);
  ASSERT_EQ(rgb.size(), std::size_t(W) * H * 3);
  // The box's silhouette: the convex hull of its projected corners.
  std::vector<std::pair<double, double>> pts;
  for (float x : {-1.f, 1.f})
    for (float y : {0.f, 2.f})
      for (float z : {-1.f, 1.f}) {
        const float p[3] = {x, y, z};
        double px, py;
        ASSERT_TRUE(project(cam, W, H, p, px, py));
        pts.push_back({px, py});
      }
  std::sort(pts.begin(), pts.end());
  std::vector<std::pair<double, double>> hull;
  auto cross = [](auto o, auto a, auto b) { return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first); };
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t base = hull.size();
    for (const auto& p : pts) {
      while (hull.size() >= base + 2 && cross(hull[hull.size() - 2], hull.back(), p) <= 0) hull.pop_back();
      hull.push_back(p);
    }
    hull.pop_back();
    std::reverse(pts.begin(), pts.end());
  }
  // Signed distance of a pixel centre to the hull's outline (negative inside).
  auto distance = [&](double x, double y) {
    double dmin = 1e9;
    int pos = 0, neg = 0;
    for (std::size_t k = 0; k < hull.size(); ++k) {
      const auto a = hull[k], b = hull[(k + 1) % hull.size()];
      const double ex = b.first - a.first, ey = b.second - a.second, len2 = ex * ex + ey * ey;
      const double c = ex * (y - a.second) - ey * (x - a.first);
      (c > 0 ? pos : neg)++;
      const double t = std::clamp(((x - a.first) * ex + (y - a.second) * ey) / len2, 0.0, 1.0);
      dmin = std::min(dmin, std::hypot(x - a.first - t * ex, y - a.second - t * ey));
    }
    return (pos == 0 || neg == 0) ? -dmin : dmin;
  };
  const uint8_t bg[3] = {51, 102, 153};  // 0.2, 0.4, 0.6
  int inside = 0, outside = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint8_t* p = &rgb[(std::size_t(y) * W + x) * 3];
      const double d = distance(x + 0.5, y + 0.5);
      const bool is_bg = std::abs(p[0] - bg[0]) <= 1 && std::abs(p[1] - bg[1]) <= 1 && std::abs(p[2] - bg[2]) <= 1;
      if (d > 1.5) {
        EXPECT_TRUE(is_bg) << "pixel " << x << "," << y << " outside the box";
        ++outside;
      } else if (d < -1.5) {
        EXPECT_FALSE(is_bg) << "pixel " << x << "," << y << " inside the box";
        EXPECT_GT(p[0], 2 * p[1]) << "the box is red";
        ++inside;
      }
    }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 5000);
}

/// Shader and program objects alive in the current context, among the names 1..4096
/// (the context is the test's own, so all of them are a renderer's).
std::pair<int, int> shadersAndPrograms() {
  int shaders = 0, programs = 0;
  for (GLuint id = 1; id <= 4096; ++id) shaders += glIsShader(id) == GL_TRUE, programs += glIsProgram(id) == GL_TRUE;
  return {shaders, programs};
}

TEST_F(Render, ShadersAndProgramsAreReleasedWhenTheShadersFailAndWhenTheyWork) {
  ASSERT_EQ(shadersAndPrograms(), std::make_pair(0, 0));
  Diagnostics diag;
  {
    const Scene scene = oneBox();
    SceneRenderer r(scene, 64, 48, 1, diag);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(shadersAndPrograms(), std::make_pair(0, 4)) << "four linked programs, their shaders released";
  }
  EXPECT_EQ(shadersAndPrograms(), std::make_pair(0, 0));
  // A light the GLSL cannot spell (an infinite intensity is written as "inf"): the
  // first fragment shader does not compile, after its vertex shader did.
  Scene scene = oneBox();
  Light light;
  light.intensity = INFINITY;
  scene.lights.push_back(light);
  {
    SceneRenderer r(scene, 64, 48, 1, diag);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.error().find("shader does not compile"), std::string::npos) << r.error();
    EXPECT_EQ(shadersAndPrograms(), std::make_pair(0, 0)) << "nothing of the failed build is left";
  }
  EXPECT_EQ(shadersAndPrograms(), std::make_pair(0, 0));
}

TEST_F(Render, ATextureWithoutTextureCoordinatesIsAWarningNamingItAndTheObject) {
  Scene scene = oneBox();
  scene.source_path = "hand-made";
  scene.materials[0].texture_file = test::sourcePath("tests/data/good/checker.png");
  scene.materials.push_back(scene.materials[0]);  // a second user of the same image: still one warning
  scene.material_ids.back() = 1;
  ASSERT_FALSE(scene.has_uvs);
  Diagnostics diag;
  SceneRenderer r(scene, 64, 48, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(diag.warningCount(), 1);
  const Diagnostic& w = diag.items()[0];
  EXPECT_EQ(w.file, "hand-made");
  EXPECT_NE(w.message.find("checker.png"), std::string::npos) << w.message;
  EXPECT_NE(w.message.find("object \"box\""), std::string::npos) << w.message;
  EXPECT_NE(w.message.find("no texture coordinates"), std::string::npos) << w.message;
}

/// oneBox() with texture coordinates and `file` as its material's texture.
Scene texturedBox(const std::string& file) {
  Scene scene = oneBox();
  scene.source_path = "hand-made";
  scene.materials[0].texture_file = file;
  scene.has_uvs = true;
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) scene.uvs.insert(scene.uvs.end(), {0, 0, 1, 0, 1, 1});
  return scene;
}

/// Sets the memory budget for one test and restores the default afterwards.
struct Budget {
  explicit Budget(std::uint64_t bytes) { setMemoryBudgetBytes(bytes); }
  ~Budget() { setMemoryBudgetBytes(0); }
};

TEST_F(Render, ATextureBeyondTheMemoryBudgetIsSkippedFromItsHeaderNamingTheFigure) {
  // A 16,384^2 PNG (783 kB) rendered at 3.5 GB under --max-memory 1G. Its header is all
  // the estimate reads: this file has the header and no pixels, so decoding it would fail.
  const test::ScratchDir scratch("big_texture");
  std::string png("\x89PNG\r\n\x1a\n", 8);
  const unsigned char ihdr[] = {0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0x40, 0, 0, 0, 0x40, 0, 8, 6, 0, 0, 0, 0, 0, 0, 0};
  png.append(reinterpret_cast<const char*>(ihdr), sizeof ihdr);
  const std::string file = scratch.write("huge.png", png);
  const Budget budget(std::uint64_t(1) << 30);  // --max-memory 1G
  Diagnostics diag;
  SceneRenderer r(texturedBox(file), 64, 48, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(diag.warningCount(), 1);
  const std::string& w = diag.items()[0].message;
  EXPECT_NE(w.find("huge.png\" (16384 x 16384 texels) is not drawn: decoding it alone takes 1.07 GB (16384 x 16384 x 4 "
                   "bytes), which leaves no room in the memory budget of 1.07 GB (--max-memory)"),
            std::string::npos)
      << w;
}

TEST_F(Render, ATextureThatFitsOnlySmallerIsHalvedWithAWarning) {
  const test::ScratchDir scratch("halved_texture");
  const int side = 512;
  std::vector<uint8_t> rgb(static_cast<std::size_t>(side) * side * 3, 200);
  std::string why;
  const std::string file = (scratch.dir / "tex.png").string();
  ASSERT_TRUE(writePng(file, rgb.data(), side, side, side * 3, why)) << why;
  // Decoding takes 1.05 MB; with its mipmaps the full texture would add 1.4 MB: over 2 MB.
  const Budget budget(2000000);
  Diagnostics diag;
  SceneRenderer r(texturedBox(file), 64, 48, 1, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(diag.warningCount(), 1);
  const std::string& w = diag.items()[0].message;
  EXPECT_NE(w.find("(512 x 512 texels) is drawn at 256 x 256: at full size with its mipmaps (1.4 MB) it needs about"),
            std::string::npos)
      << w;
}

TEST_F(Render, ATextureThatIsAFifoIsNotWaitedOn) {
  // stb_image's fopen waited for a writer for ever. A writer that comes after 3 s lets the
  // old reader go on (to fail the test, not hang it); the renderer must not have waited.
  const test::ScratchDir scratch("fifo_texture");
  const std::string fifo = (scratch.dir / "fifo.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([fifo] {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(6);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    while (std::chrono::steady_clock::now() < until) {
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);  // succeeds only while a reader waits
      if (fd >= 0) {
        ::close(fd);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  Diagnostics diag;
  SceneRenderer r(texturedBox(fifo), 64, 48, 1, diag);
  writer.join();
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(diag.warningCount(), 1);
  EXPECT_NE(diag.items()[0].message.find("cannot be read (it is a FIFO, not a regular file)"), std::string::npos)
      << diag.items()[0].message;
}

TEST_F(Render, TheSameFrameTwiceIsByteIdentical) {
  const Scene scene = oneBox();
  Diagnostics diag;
  SceneRenderer a(scene, 200, 150, 4, diag);
  RenderCamera cam;
  cam.eye[0] = 2, cam.eye[1] = 1.5, cam.eye[2] = 4;
  AvatarPose pose;
  pose.x_m = 1.5, pose.z_m = 1.5, pose.stride = 1, pose.phase_rad = 1;
  const AvatarMesh avatar = buildAvatar(pose);
  std::vector<uint8_t> f1, f2, f3;
  a.draw(cam, &avatar, f1);
  a.draw(cam, &avatar, f2);
  EXPECT_EQ(f1, f2);
  SceneRenderer b(scene, 200, 150, 4, diag);
  b.draw(cam, &avatar, f3);
  EXPECT_EQ(f1, f3);
}

TEST_F(Render, TheAvatarIsVisibleWhereTheGuideStandsAndHiddenBehindAWall) {
  Scene scene;
  scene.materials.resize(1);
  scene.has_background = true;
  scene.background_color = {0, 0, 0};
  addBox(scene, -20, -0.1f, -20, 20, 0, 20, 0);  // a floor
  AvatarPose pose;
  pose.x_m = 0, pose.z_m = 0, pose.heading_rad = M_PI / 2;  // faces -z, towards the camera's far side
  const AvatarMesh avatar = buildAvatar(pose);
  RenderCamera cam;
  cam.eye[0] = 0, cam.eye[1] = 1.7, cam.eye[2] = 4;
  cam.target[0] = 0, cam.target[1] = 1.1, cam.target[2] = 0;
  const int W = 160, H = 120;
  {
    Diagnostics diag;
    SceneRenderer r(scene, W, H, 4, diag);
    std::vector<uint8_t> rgb;
    const FrameStats st = r.draw(cam, &avatar, rgb);
    EXPECT_GT(st.guide_samples, 2000);
    EXPECT_NEAR(st.visibleFraction(), 1.0, 1e-9);
    // The torso (1.2 m up) projects to a pixel in the vest's orange.
    const float torso[3] = {0, 1.2f, 0};
    double px, py;
    ASSERT_TRUE(project(cam, W, H, torso, px, py));
    const uint8_t* p = &rgb[(std::size_t(py) * W + std::size_t(px)) * 3];
    EXPECT_GT(p[0], 120) << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
    EXPECT_GT(p[0], p[1]);
    EXPECT_GT(p[1], p[2]);
  }
  addBox(scene, -3, 0, 1.5f, 3, 3, 1.7f, 0);  // a wall between
  Diagnostics diag;
  SceneRenderer r(scene, W, H, 4, diag);
  std::vector<uint8_t> rgb;
  const FrameStats st = r.draw(cam, &avatar, rgb);
  EXPECT_GT(st.guide_samples, 2000);
  EXPECT_LT(st.visibleFraction(), 0.01);
}

TEST_F(Render, TheIdPassNamesTheObjectTheColourPixelShows) {
  // Four objects in four colours: a red box, a green box behind it, a blue pane in front
  // that is 20 % transparent (it holds its ID) and a pane 80 % transparent in front of the
  // red box (looked through); a rod thinner than a pixel; the guide beside them.
  Scene scene;
  scene.has_background = true;
  scene.background_color = {0, 0, 0};
  scene.materials.resize(4);
  scene.materials[0].diffuse = {0.9f, 0.1f, 0.1f};
  scene.materials[1].diffuse = {0.1f, 0.9f, 0.1f};
  scene.materials[2].diffuse = {0.1f, 0.1f, 0.9f}, scene.materials[2].transparency = 0.2f;
  scene.materials[3].diffuse = {0.9f, 0.9f, 0.9f}, scene.materials[3].transparency = 0.8f;
  addBox(scene, -1, 0, -1, 1, 2, 1, 0, 0);            // value 1
  addBox(scene, 0.5f, 0, -4, 3.5f, 3, -3, 1, 1);      // value 2, behind and to the right
  addBox(scene, -3.5f, 0, 1.5f, -2, 1.5f, 1.6f, 2, 2);  // value 3, left, in front
  addBox(scene, -0.5f, 0.5f, 1.4f, 0.5f, 1.5f, 1.45f, 3, 3);  // value 4, mostly see-through
  addBox(scene, 0.3f, 0.2f, 1.2f, 0.315f, 1.8f, 1.215f, 1, 4);  // value 5: a rod a third of a pixel wide
  AvatarPose pose;
  pose.x_m = 2.2f, pose.z_m = 1.5f, pose.heading_rad = M_PI / 2;
  const AvatarMesh avatar = buildAvatar(pose);
  RenderCamera cam;
  cam.eye[0] = 0, cam.eye[1] = 1.6, cam.eye[2] = 7;
  cam.target[0] = 0, cam.target[1] = 1.0, cam.target[2] = 0;
  const int W = 200, H = 150;
  Diagnostics diag;
  SceneRenderer r(scene, W, H, 4, diag);
  ASSERT_TRUE(r.ok()) << r.error();
  std::vector<uint8_t> rgb;
  std::vector<uint16_t> ids;
  r.draw(cam, &avatar, rgb);
  std::vector<uint16_t> others;
  ASSERT_TRUE(r.drawIds(cam, &avatar, ids, &others)) << r.error();
  ASSERT_EQ(ids.size(), std::size_t(W) * H);
  ASSERT_EQ(others.size(), ids.size());
  // The rod, thinner than a pixel (0.015 m; a pixel is 0.045 m at 5.8 m), is some samples'
  // value along its length: the other value of the pixels it crosses (1.6 m: 36 rows).
  int rod_rows = 0;
  for (int y = 0; y < H; ++y) {
    bool in_row = false;
    for (int x = 0; x < W; ++x) in_row |= others[std::size_t(y) * W + x] == 5 || ids[std::size_t(y) * W + x] == 5;
    rod_rows += in_row;
  }
  EXPECT_GE(rod_rows, 28);
  // Where the 3 x 3 neighbourhood holds one value, the samples agree (no other value) but
  // for the rod's.
  // Every value is one of the five (no blend of two at edges, as multisampling would give).
  std::map<uint16_t, int> count;
  for (uint16_t v : ids) count[v]++;
  for (const auto& [v, n] : count) EXPECT_TRUE(v <= 3 || v == 5 || v == kIdGuide) << "value " << v << " on " << n << " pixels";
  EXPECT_EQ(count.count(4), 0u) << "the 80 % transparent pane is looked through";
  for (uint16_t v : {uint16_t(0), uint16_t(1), uint16_t(2), uint16_t(3), kIdGuide}) EXPECT_GT(count[v], 100) << "value " << v;
  // Away from edges (the 3 x 3 neighbourhood holds one value), the colour pixel shows the
  // colour of the object its ID names.
  int checked = 0;
  for (int y = 1; y + 1 < H; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      const uint16_t v = ids[std::size_t(y) * W + x];
      bool uniform = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) uniform &= ids[std::size_t(y + dy) * W + x + dx] == v;
      if (!uniform) continue;
      EXPECT_TRUE(others[std::size_t(y) * W + x] == 0 || others[std::size_t(y) * W + x] == 5) << x << "," << y;
      if (others[std::size_t(y) * W + x] != 0) continue;  // the rod's green blended in
      const uint8_t* p = &rgb[(std::size_t(y) * W + x) * 3];
      ++checked;
      switch (v) {
        case 0: EXPECT_EQ(p[0] + p[1] + p[2], 0) << x << "," << y; break;
        case 1: EXPECT_GT(p[0], 2 * p[1]) << x << "," << y; break;  // red (through the clear pane too)
        case 2: EXPECT_GT(p[1], 2 * p[0]) << x << "," << y; break;
        case 3: EXPECT_GT(p[2], 2 * p[0]) << x << "," << y; break;
        case kIdGuide: EXPECT_GT(p[0] + p[1] + p[2], 0) << x << "," << y; break;
        default: break;
      }
    }
  EXPECT_GT(checked, W * H / 2);
  // The same pass twice gives the same values; the colour frame is the same with or
  // without it.
  std::vector<uint16_t> again, others_again;
  std::vector<uint8_t> rgb2;
  r.draw(cam, &avatar, rgb2);
  ASSERT_TRUE(r.drawIds(cam, &avatar, again, &others_again));
  EXPECT_EQ(ids, again);
  EXPECT_EQ(others, others_again);
  EXPECT_EQ(rgb, rgb2);
  // Values by object index: k + 1, shared past the last value.
  EXPECT_EQ(objectIdValue(0), 1);
  EXPECT_EQ(objectIdValue(65532), 65533);
  EXPECT_EQ(objectIdValue(65533), kIdMoreObjects);
  EXPECT_EQ(objectIdValue(1000000), kIdMoreObjects);
}

}  // namespace
}  // namespace tourgen

namespace tourgen {
namespace {

/// The camera of a loaded Viewpoint: VRML's default view (down -Z, +Y up) rotated.
RenderCamera cameraOf(const Viewpoint& v) {
  RenderCamera cam;
  const Eigen::AngleAxisd aa(v.angle_rad, Eigen::Vector3d(v.axis.x, v.axis.y, v.axis.z).normalized());
  const Eigen::Vector3d f = aa * Eigen::Vector3d(0, 0, -1), u = aa * Eigen::Vector3d(0, 1, 0);
  cam.eye[0] = v.position.x, cam.eye[1] = v.position.y, cam.eye[2] = v.position.z;
  for (int i = 0; i < 3; ++i) cam.target[i] = cam.eye[i] + f[i], cam.up[i] = u[i];
  cam.fov_y_rad = v.field_of_view_rad;
  return cam;
}

TEST_F(Render, AnExportedStopViewpointShowsTheSamePictureAsThePlannedCamera) {
  // A tour around the one-box model; its stop Viewpoint read back through Coin from
  // tour.wrl must frame the scene like the planned camera pose (image diff).
  const fs::path dir = fs::temp_directory_path() / ("tourgen_vp_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string model = test::sourcePath("tests/data/good/one_box.wrl");
  Diagnostics diag;
  const auto scene = loadScene(model, {}, diag);
  ASSERT_TRUE(scene);
  std::vector<TourPoseSample> samples;
  for (int k = 0; k < 100; ++k) {
    TourPoseSample s;
    s.t_s = 0.1 * k;
    const double a = 0.02 * k;
    s.guide = {0.5, 0, 0.5};
    s.camera = {4 * std::cos(a), 1.7 + 0.01 * k, 4 * std::sin(a) + 1};
    s.look = {0.2, 0.6, -0.1};
    samples.push_back(s);
  }
  const TourExport e = makeTourExport(samples, {"the box"}, {5.0}, 0.9, fs::relative(model, dir).string(), "vp");
  std::string why;
  ASSERT_TRUE(writeTourVrml(e, (dir / "tour.wrl").string(), why)) << why;
  Diagnostics d2;
  const auto tour = loadScene((dir / "tour.wrl").string(), {}, d2);
  ASSERT_TRUE(tour);
  const Viewpoint& stop = tour->viewpoints.at(1);
  ASSERT_EQ(stop.description, "Stop 1: the box");
  const TourPoseSample& planned = samples[50];  // t = 5.0 s
  RenderCamera want;
  for (int i = 0; i < 3; ++i) want.eye[i] = planned.camera[i], want.target[i] = planned.look[i];
  want.fov_y_rad = 0.9;
  SceneRenderer r(*scene, 160, 120, 4, diag);
  std::vector<uint8_t> a, b;
  r.draw(want, nullptr, a);
  r.draw(cameraOf(stop), nullptr, b);
  double sum = 0;
  int differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const int d = std::abs(int(a[k]) - int(b[k]));
    sum += d, differing += d > 24;
  }
  EXPECT_LT(sum / a.size(), 1.0) << "mean difference per channel";
  EXPECT_LT(differing, static_cast<int>(a.size() / 100)) << "channels off by more than 24 levels";
  fs::remove_all(dir);
}

TEST_F(Render, SkippingBackFacesAndChunksOutOfViewLeavesTheDemoFactoryAsItIs) {
  // The factory's primitives are one-sided (their backs are not drawn) and chunks
  // outside the view are skipped: a wrongly oriented or wrongly culled part would show
  // as whole faces missing (tens of percent of the frame). Only pixels where two faces
  // lie in one plane may differ: the columns are overlapping boxes, whose coplanar
  // faces fight for depth (measured: 0.04 % to 0.9 % of the pixels of these views).
  Diagnostics diag;
  const auto scene = loadScene(test::sourcePath("models/factory.wrl"), {}, diag);
  ASSERT_TRUE(scene);
  const int W = 320, H = 180;
  SceneRenderer culled(scene.value(), W, H, 4, diag), full(scene.value(), W, H, 4, diag);
  full.setCulling(false);
  struct View {
    double eye[3], target[3];
  } views[] = {{{52, 42, 44}, {0, 0, 0}},                  // the overview
               {{0, 1.7, 30}, {0, 1.7, 0}},                // the entrance
               {{-31, 1.7, -13.95}, {-20, 1.7, -13.95}},   // a rack aisle
               {{5, 1.7, 8}, {-10, 0.5, -5}}};             // among the machines
  for (const View& v : views) {
    RenderCamera cam;
    std::copy(v.eye, v.eye + 3, cam.eye);
    std::copy(v.target, v.target + 3, cam.target);
    cam.far_m = 300;
    std::vector<uint8_t> a, b;
    const FrameStats sa = culled.draw(cam, nullptr, a), sb = full.draw(cam, nullptr, b);
    EXPECT_EQ(sb.chunks_culled, 0);
    int differing = 0;
    for (std::size_t i = 0; i < a.size(); i += 3)
      differing += std::max({std::abs(a[i] - b[i]), std::abs(a[i + 1] - b[i + 1]), std::abs(a[i + 2] - b[i + 2])}) > 8;
    EXPECT_LT(differing, W * H * 3 / 200) << "eye " << v.eye[0] << " " << v.eye[1] << " " << v.eye[2];
    std::printf("eye (%g, %g, %g): %d of %d chunks culled, %d pixels differ\n", v.eye[0], v.eye[1], v.eye[2], sa.chunks_culled,
                sa.chunks_culled + sa.chunks_drawn, differing);
  }
}

}  // namespace
}  // namespace tourgen
