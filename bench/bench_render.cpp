// The renderer's frame rate (issue 6 goals): the scene from its first Viewpoint, no
// avatar (as view3dscene renders it), 4x multisampling, pixels read back each frame.
// Scenes: the demo factory (models/factory.wrl, 123,610 triangles) and the generated
// 100k-triangle scene (tools/bench/make_scene_100k.py, seed 20261212, 102,402 triangles).
// The factory also from its third Viewpoint, in a rack aisle at eye height, which is
// what a tour's frames look like (about 9 surfaces behind each other per pixel), with
// the culling of chunks outside the view on and off. Counters: chunks drawn and culled.
// The reference: view3dscene, about 9 frames/s at 640x480 on the 100k scene here; goal
// at least 5x that. Prints frames/s as a counter.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include "tourgen/renderer/renderer.h"
#include "tourgen/scene/load.h"

namespace {

const tourgen::Scene& scene(const std::string& which) {
  static std::map<std::string, std::unique_ptr<tourgen::Scene>> cache;
  auto& s = cache[which];
  if (!s) {
    std::string path = std::string(TOURGEN_SOURCE_DIR) + "/models/factory.wrl";
    if (which == "100k") {
      path = std::string(TOURGEN_BENCH_DIR) + "/scene100k.wrl";
      if (!std::filesystem::exists(path)) {
        const std::string cmd = "python3 " + std::string(TOURGEN_SOURCE_DIR) + "/tools/bench/make_scene_100k.py " + path;
        if (std::system(cmd.c_str()) != 0) std::abort();
      }
    }
    tourgen::Diagnostics diag;
    auto loaded = tourgen::loadScene(path, {}, diag);
    if (!loaded) std::abort();
    s = std::make_unique<tourgen::Scene>(std::move(*loaded));
  }
  return *s;
}

/// The camera of a scene's Viewpoint (VRML: looking down -Z, +Y up, rotated).
tourgen::RenderCamera viewpointCamera(const tourgen::Scene& s, std::size_t index) {
  tourgen::RenderCamera cam;
  const tourgen::Viewpoint& v = s.viewpoints.at(index);
  const double a = v.angle_rad, x = v.axis.x, y = v.axis.y, z = v.axis.z, n = std::sqrt(x * x + y * y + z * z);
  auto rotate = [&](const double p[3], double out[3]) {  // Rodrigues
    const double k[3] = {x / n, y / n, z / n}, c = std::cos(a), sn = std::sin(a);
    const double kd = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    const double kx[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]};
    for (int i = 0; i < 3; ++i) out[i] = p[i] * c + kx[i] * sn + k[i] * kd * (1 - c);
  };
  const double fwd[3] = {0, 0, -1}, up[3] = {0, 1, 0};
  double f[3], u[3];
  rotate(fwd, f), rotate(up, u);
  cam.eye[0] = v.position.x, cam.eye[1] = v.position.y, cam.eye[2] = v.position.z;
  for (int i = 0; i < 3; ++i) cam.target[i] = cam.eye[i] + f[i], cam.up[i] = u[i];
  cam.fov_y_rad = v.field_of_view_rad;
  cam.far_m = 500;
  return cam;
}

void BM_Render(benchmark::State& state, const std::string& which, std::size_t viewpoint, int w, int h, bool culling) {
  std::string why;
  static auto gl = tourgen::GLContext::create(why);
  if (!gl) {
    state.SkipWithError(why.c_str());
    return;
  }
  const tourgen::Scene& s = scene(which);
  tourgen::Diagnostics diag;
  tourgen::SceneRenderer r(s, w, h, 4, diag);
  r.setCulling(culling);
  const tourgen::RenderCamera cam = viewpointCamera(s, viewpoint);
  std::vector<uint8_t> rgb;
  const tourgen::FrameStats stats = r.draw(cam, nullptr, rgb);  // shaders compiled, buffers warm
  for (auto _ : state) r.draw(cam, nullptr, rgb);
  state.counters["chunks_drawn"] = stats.chunks_drawn;
  state.counters["chunks_culled"] = stats.chunks_culled;
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(s.triangleCount());
  state.SetLabel(gl->description());
}

#define TOURGEN_BENCH_RENDER(name, ...) \
  BENCHMARK_CAPTURE(BM_Render, name, __VA_ARGS__)->Unit(benchmark::kMillisecond)->MinTime(3)->UseRealTime()
TOURGEN_BENCH_RENDER(scene100k_640x480, std::string("100k"), 0, 640, 480, true);
TOURGEN_BENCH_RENDER(scene100k_1280x720, std::string("100k"), 0, 1280, 720, true);
TOURGEN_BENCH_RENDER(factory_640x480, std::string("factory"), 0, 640, 480, true);
TOURGEN_BENCH_RENDER(factory_1280x720, std::string("factory"), 0, 1280, 720, true);
TOURGEN_BENCH_RENDER(factory_aisle_640x480, std::string("factory"), 2, 640, 480, true);
TOURGEN_BENCH_RENDER(factory_aisle_1280x720, std::string("factory"), 2, 1280, 720, true);
TOURGEN_BENCH_RENDER(factory_aisle_1280x720_no_culling, std::string("factory"), 2, 1280, 720, false);

}  // namespace

BENCHMARK_MAIN();
