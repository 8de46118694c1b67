// A model's own animation, evaluated per frame (animation.h's evaluateAt, then materialsAt):
// 50 robot arms of 4 nested Transforms each (200 animated nodes: a base turning about y, three
// joints about z), each joint driven by an OrientationInterpolator of 10 keys, plus 20
// ColorInterpolators on materials; 10 TimeSensors (looped or not, some starting late, some
// stopped). Goal: evaluateAt <= 1 ms a frame. Frames at 30 fps over 60 s of world time,
// evaluated in a shuffled order (the renderer's shards and the planners ask for any t); the
// median and the 99th percentile of kRepeats passes. Fixed seed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tourgen/scene/animation.h"

namespace {

using namespace tourgen;

constexpr int kArms = 50, kJoints = 4, kKeys = 10, kColours = 20, kClocks = 10;
constexpr double kFps = 30, kSeconds = 60;
constexpr int kRepeats = 5;
constexpr unsigned kSeed = 35;

AnimationSet buildSet(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1, 1);
  AnimationSet a;
  for (int c = 0; c < kClocks; ++c) {
    AnimClock k;
    k.cycle_s = 2 + c, k.loop = c % 3 != 2, k.start_s = c % 4 == 1 ? 5.0 * c : 0;
    k.stop_s = c % 5 == 4 ? 40 : 0, k.name = "Clock" + std::to_string(c);
    a.clocks.push_back(k);
  }
  auto addCurve = [&](CurveKind kind, std::uint32_t width, int clock, const char* name) {
    AnimCurve c;
    c.kind = kind, c.width = width, c.clock = clock, c.name = name;
    c.key_first = std::uint32_t(a.keys.size()), c.key_count = kKeys, c.value_first = std::uint32_t(a.values.size());
    for (int k = 0; k < kKeys; ++k) a.keys.push_back(float(k) / (kKeys - 1));
    a.curves.push_back(c);
    return int(a.curves.size()) - 1;
  };
  for (int arm = 0; arm < kArms; ++arm)
    for (int j = 0; j < kJoints; ++j) {
      const int curve = addCurve(CurveKind::Orientation, 4, (arm + j) % kClocks, "Joint");
      for (int k = 0; k < kKeys; ++k) {  // base about y, joints about z, with a wobble
        a.values.insert(a.values.end(), {0.1f * u(rng), j == 0 ? 1.0f : 0.1f * u(rng), j == 0 ? 0.1f * u(rng) : 1.0f,
                                         1.5f * u(rng)});
      }
      AnimNode n;
      n.parent = j == 0 ? -1 : int(a.nodes.size()) - 1;
      n.above.m[12] = j == 0 ? 3.0 * arm : 0.0;  // arms along x; each joint 0.8 m up its parent
      n.translation[1] = j == 0 ? 0.0 : 0.8;
      n.center[1] = j == 0 ? 0.0 : 0.1;
      a.routes.push_back({curve, AnimField::Rotation, int(a.nodes.size())});
      a.nodes.push_back(n);
    }
  for (int m = 0; m < kColours; ++m) {
    const int curve = addCurve(CurveKind::Color, 3, m % kClocks, "Lamp");
    for (int k = 0; k < kKeys; ++k) a.values.insert(a.values.end(), {0.5f + 0.5f * u(rng), 0.5f, 0.5f - 0.5f * u(rng)});
    a.routes.push_back({curve, AnimField::DiffuseColor, m});
  }
  a.object_node.resize(a.nodes.size());
  for (std::size_t o = 0; o < a.object_node.size(); ++o) a.object_node[o] = int(o);
  return a;
}

/// The CPU's model name (Linux) and the hardware threads, for the printout.
std::string machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1))];
}

}  // namespace

int main() {
  std::mt19937 rng(kSeed);
  const AnimationSet a = buildSet(rng);
  const auto problems = animationProblems(a, a.object_node.size(), kColours);
  if (!problems.empty()) {
    std::fprintf(stderr, "bench_animation: the generated set is invalid: %s\n", problems.front().c_str());
    return 1;
  }
  std::vector<double> times;
  for (int f = 0; f < int(kFps * kSeconds); ++f) times.push_back(f / kFps);
  std::shuffle(times.begin(), times.end(), rng);
  const std::vector<Material> rest(kColours);
  std::vector<Material> materials;
  AnimPose pose;
  evaluateAt(a, 0, pose);  // sizes the pose
  std::vector<double> eval_us, mat_us;
  double checksum = 0;  // keeps the work observable
  for (int r = 0; r < kRepeats; ++r)
    for (double t : times) {
      const auto t0 = std::chrono::steady_clock::now();
      evaluateAt(a, t, pose);
      const auto t1 = std::chrono::steady_clock::now();
      materialsAt(a, pose, rest, materials);
      const auto t2 = std::chrono::steady_clock::now();
      eval_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      mat_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      checksum += pose.node_world.back().m[12] + materials.back().diffuse.x;
    }
  std::printf("bench_animation: %d arms x %d nested nodes = %zu animated nodes, %d orientation curves of %d keys, "
              "%d colour curves, %d clocks; %zu frames (%g fps, %g s, shuffled) x %d passes; seed %u\n",
              kArms, kJoints, a.nodes.size(), kArms * kJoints, kKeys, kColours, kClocks, times.size(), kFps, kSeconds,
              kRepeats, kSeed);
  std::printf("  machine: %s\n", machine().c_str());
  const double median = quantile(eval_us, 0.5);
  std::printf("  evaluateAt: median %.1f us, p99 %.1f us, max %.1f us a frame (goal <= 1000 us: %s)\n", median,
              quantile(eval_us, 0.99), quantile(eval_us, 1.0), median <= 1000 ? "met" : "MISSED");
  std::printf("  materialsAt (%d materials): median %.1f us a frame\n", kColours, quantile(mat_us, 0.5));
  std::printf("  checksum %.6g\n", checksum);
  return 0;
}
