// Load time and peak memory of a generated 1M-triangle VRML97 scene (issue 2 goal:
// <= 1 s and <= 200 MB on the 2-core CI machine), read as tourgen reads it (in a child
// process) and in process (issue 15 goal: the child process costs at most 5 % more time
// and no more peak memory in the parent).
// The scene: 4 PROTO kinds (grid meshes of 250, 500, 1000 and 2000 triangles, as
// IndexedFaceSets with per-instance colour fields), instanced in Transforms at positions
// drawn from a fixed-seed generator until the total reaches the triangle target.
//
// BM_LoadX3dVsVrml1M (issue 16 goal: an X3D scene loads in at most 1.5x the time and peak
// memory of the same scene as VRML97): the same 4 prototypes, instanced at fixed-seed
// positions, every other instance a USE of an earlier one under its own Transform, written
// three times: VRML97, X3D XML (ProtoDeclare, ProtoInstance with fieldValue, DEF/USE) and
// X3D classic, and each loaded in fresh processes.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tourgen/scene/load.h"

namespace {

constexpr unsigned kSeed = 20261212;
constexpr long kTargetTriangles = 1000000;

struct Kind {
  const char* name;
  int nx, nz;  // grid quads; triangles = 2 nx nz
};
constexpr Kind kKinds[] = {{"PanelS", 25, 5}, {"PanelM", 25, 10}, {"PanelL", 25, 20}, {"PanelXL", 40, 25}};

void writeProto(std::FILE* f, const Kind& k) {
  std::fprintf(f, "PROTO %s [ field SFColor colour 0.6 0.6 0.6 ] {\n  Shape {\n", k.name);
  std::fprintf(f, "    appearance Appearance { material Material { diffuseColor IS colour } }\n");
  std::fprintf(f, "    geometry IndexedFaceSet {\n      coord Coordinate { point [\n");
  for (int j = 0; j <= k.nz; ++j)
    for (int i = 0; i <= k.nx; ++i)
      std::fprintf(f, "%g %g %g,\n", i * 0.1, 0.05 * ((i + j) % 3), j * 0.1);
  std::fprintf(f, "      ] }\n      coordIndex [\n");
  const int row = k.nx + 1;
  for (int j = 0; j < k.nz; ++j)
    for (int i = 0; i < k.nx; ++i) {
      const int a = j * row + i;
      std::fprintf(f, "%d %d %d -1 %d %d %d -1\n", a, a + row, a + 1, a + 1, a + row, a + row + 1);
    }
  std::fprintf(f, "      ]\n    }\n  }\n}\n");
}

/// Writes the scene once; returns its path and sets the triangle and instance counts.
std::string generateScene(long& triangles, long& instances) {
  const auto path = std::filesystem::temp_directory_path() / "tourgen_bench_1M.wrl";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) std::abort();
  std::fprintf(f, "#VRML V2.0 utf8\n# tourgen bench_load scene, seed %u\n", kSeed);
  for (const Kind& k : kKinds) writeProto(f, k);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), col(0.1, 0.9);
  std::uniform_int_distribution<int> kind(0, 3);
  triangles = 0;
  instances = 0;
  while (triangles < kTargetTriangles) {
    const Kind& k = kKinds[kind(rng)];
    std::fprintf(f, "DEF Part_%ld Transform { translation %.3f 0 %.3f children %s { colour %.2f %.2f %.2f } }\n",
                 instances, pos(rng), pos(rng), k.name, col(rng), col(rng), col(rng));
    triangles += 2L * k.nx * k.nz;
    ++instances;
  }
  std::fclose(f);
  return path.string();
}

enum class Encoding { Vrml97, X3dXml, X3dClassic };

/// A part's Shape in encoding `e` (any but VRML97's PROTO writer above, which the first
/// benchmark keeps): its colour from the prototype's field (IS) when `colour` is null.
void writeShape(std::FILE* f, const Kind& k, Encoding e, const double* colour) {
  const bool xml = e == Encoding::X3dXml;
  char material[160];
  if (colour && xml) std::snprintf(material, sizeof material, "<Material diffuseColor='%.2f %.2f %.2f'/>", colour[0], colour[1], colour[2]);
  else if (colour) std::snprintf(material, sizeof material, "Material { diffuseColor %.2f %.2f %.2f }", colour[0], colour[1], colour[2]);
  else if (xml) std::snprintf(material, sizeof material, "<Material><IS><connect nodeField='diffuseColor' protoField='colour'/></IS></Material>");
  else std::snprintf(material, sizeof material, "Material { diffuseColor IS colour }");
  if (xml) std::fprintf(f, "<Shape><Appearance>%s</Appearance>\n<IndexedFaceSet coordIndex='\n", material);
  else std::fprintf(f, "Shape {\n appearance Appearance { material %s }\n geometry IndexedFaceSet {\n coordIndex [\n", material);
  const int row = k.nx + 1;
  for (int j = 0; j < k.nz; ++j)
    for (int i = 0; i < k.nx; ++i) {
      const int a = j * row + i;
      std::fprintf(f, "%d %d %d -1 %d %d %d -1\n", a, a + row, a + 1, a + 1, a + row, a + row + 1);
    }
  std::fprintf(f, xml ? "'>\n<Coordinate point='\n" : " ]\n coord Coordinate { point [\n");
  for (int j = 0; j <= k.nz; ++j)
    for (int i = 0; i <= k.nx; ++i) std::fprintf(f, "%g %g %g,\n", i * 0.1, 0.05 * ((i + j) % 3), j * 0.1);
  std::fprintf(f, xml ? "'/></IndexedFaceSet></Shape>\n" : " ] }\n }\n}\n");
}

void writeX3dProto(std::FILE* f, const Kind& k, Encoding e) {
  if (e == Encoding::X3dXml)
    std::fprintf(f, "<ProtoDeclare name='%s'><ProtoInterface><field name='colour' type='SFColor' "
                    "accessType='initializeOnly' value='0.6 0.6 0.6'/></ProtoInterface>\n<ProtoBody>", k.name);
  else
    std::fprintf(f, "PROTO %s [ initializeOnly SFColor colour 0.6 0.6 0.6 ] {\n", k.name);
  writeShape(f, k, e, nullptr);
  std::fprintf(f, e == Encoding::X3dXml ? "</ProtoBody></ProtoDeclare>\n" : "}\n");
}

/// The DEF/USE scene in encoding `e`, each part a prototype instance or (`flat`) its own
/// Shape written out; its path, and the triangle count.
std::string generateMixedScene(Encoding e, bool flat, long& triangles) {
  const char* ext = e == Encoding::Vrml97 ? "wrl" : e == Encoding::X3dXml ? "x3d" : "x3dv";
  const auto path = std::filesystem::temp_directory_path() /
                    ((flat ? "tourgen_bench_1M_flat." : "tourgen_bench_1M_defuse.") + std::string(ext));
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) std::abort();
  if (e == Encoding::Vrml97) std::fprintf(f, "#VRML V2.0 utf8\n# tourgen bench_load DEF/USE scene, seed %u\n", kSeed);
  if (e == Encoding::X3dClassic) std::fprintf(f, "#X3D V3.3 utf8\nPROFILE Immersive\n# seed %u\n", kSeed);
  if (e == Encoding::X3dXml)
    std::fprintf(f, "<?xml version='1.0' encoding='UTF-8'?>\n<X3D profile='Immersive' version='3.3'>\n"
                    "<!-- tourgen bench_load DEF/USE scene, seed %u -->\n<Scene>\n", kSeed);
  for (const Kind& k : kKinds) {
    if (flat) break;
    if (e == Encoding::Vrml97) writeProto(f, k);
    else writeX3dProto(f, k, e);
  }
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), col(0.1, 0.9);
  std::uniform_int_distribution<int> kind(0, 3);
  std::vector<long> part_triangles;
  triangles = 0;
  for (long n = 0; triangles < kTargetTriangles; ++n) {
    const double x = pos(rng), z = pos(rng);
    if (n % 2 == 1) {  // a USE of an earlier part
      std::uniform_int_distribution<long> earlier(0, static_cast<long>(part_triangles.size()) - 1);
      const long k = earlier(rng);
      if (e == Encoding::X3dXml)
        std::fprintf(f, "<Transform translation='%.3f 0 %.3f'><Transform USE='Part_%ld'/></Transform>\n", x, z, k);
      else
        std::fprintf(f, "Transform { translation %.3f 0 %.3f children USE Part_%ld }\n", x, z, k);
      triangles += part_triangles[static_cast<std::size_t>(k)];
      continue;
    }
    const Kind& k = kKinds[kind(rng)];
    const double r = col(rng), g = col(rng), b = col(rng);
    const long id = static_cast<long>(part_triangles.size());
    const double colour[3] = {r, g, b};
    if (flat && e == Encoding::X3dXml) {
      std::fprintf(f, "<Transform DEF='Part_%ld' translation='%.3f 0 %.3f'>", id, x, z);
      writeShape(f, k, e, colour);
      std::fprintf(f, "</Transform>\n");
    } else if (flat) {
      std::fprintf(f, "DEF Part_%ld Transform { translation %.3f 0 %.3f children ", id, x, z);
      writeShape(f, k, e == Encoding::Vrml97 ? Encoding::X3dClassic : e, colour);
      std::fprintf(f, "}\n");
    } else if (e == Encoding::X3dXml)
      std::fprintf(f, "<Transform DEF='Part_%ld' translation='%.3f 0 %.3f'><ProtoInstance name='%s'>"
                      "<fieldValue name='colour' value='%.2f %.2f %.2f'/></ProtoInstance></Transform>\n",
                   id, x, z, k.name, r, g, b);
    else
      std::fprintf(f, "DEF Part_%ld Transform { translation %.3f 0 %.3f children %s { colour %.2f %.2f %.2f } }\n", id,
                   x, z, k.name, r, g, b);
    part_triangles.push_back(2L * k.nx * k.nz);
    triangles += part_triangles.back();
  }
  if (e == Encoding::X3dXml) std::fprintf(f, "</Scene>\n</X3D>\n");
  std::fclose(f);
  return path.string();
}

long peakRssKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

long childPeakRssKiB() {
  rusage ru{};
  return getrusage(RUSAGE_CHILDREN, &ru) == 0 ? ru.ru_maxrss : -1;
}

/// Arg 0: as tourgen loads (in a child process, issue 15); arg 1: in this process.
/// The child-process case runs first, so its peak_rss_MB is the parent's own peak.
void BM_LoadVrml1M(benchmark::State& state) {
  static long triangles = 0, instances = 0;
  static const std::string path = generateScene(triangles, instances);
  tourgen::LoadOptions options;
  options.in_process = state.range(0) == 1;
  std::size_t loaded = 0;
  for (auto _ : state) {
    tourgen::Diagnostics diag;
    auto scene = tourgen::loadScene(path, options, diag);
    if (!scene) {
      state.SkipWithError("load failed");
      return;
    }
    loaded = scene->triangleCount();
    benchmark::DoNotOptimize(scene->positions.data());
  }
  state.counters["triangles"] = static_cast<double>(loaded);
  state.counters["instances"] = static_cast<double>(instances);
  state.counters["peak_rss_MB"] = peakRssKiB() / 1024.0;
  if (!options.in_process) state.counters["child_peak_rss_MB"] = childPeakRssKiB() / 1024.0;
  state.counters["file_MB"] = std::filesystem::file_size(path) / 1048576.0;
  state.SetLabel(std::string(options.in_process ? "in process" : "child process") + ", seed " +
                 std::to_string(kSeed) + ", 4 PROTO kinds");
}
BENCHMARK(BM_LoadVrml1M)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);

/// `bench_load --one-load child|here PATH`: one load in a fresh process, as tourgen loads
/// (once per run, on a cold heap); prints "ms peak_kib".
int oneLoad(const std::string& mode, const std::string& path) {
  tourgen::LoadOptions options;
  options.in_process = mode == "here";
  tourgen::Diagnostics diag;
  const auto t0 = std::chrono::steady_clock::now();
  auto scene = tourgen::loadScene(path, options, diag);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!scene) return 1;
  benchmark::DoNotOptimize(scene->positions.data());
  std::printf("%.3f %ld\n", ms, peakRssKiB());
  return 0;
}

/// The isolation's cost as a user meets it: kRounds rounds, each loading the scene once
/// each way in a fresh process (the order alternating, so this machine's drift cancels),
/// and the median of the rounds' time ratios; peaks are the loading process's VmHWM.
void BM_LoadVrml1M_ChildVsInProcess(benchmark::State& state) {
  constexpr int kRounds = 21;
  long triangles = 0, instances = 0;
  const std::string path = generateScene(triangles, instances);
  std::vector<double> child_ms, here_ms, ratio, child_peak, here_peak;
  auto loadOnce = [&](const char* mode, std::vector<double>& peaks) {
    const std::string cmd = "/proc/" + std::to_string(getpid()) + "/exe --one-load " + mode + " " + path;
    std::FILE* p = popen(cmd.c_str(), "r");
    double ms = -1, kib = -1;
    if (!p || std::fscanf(p, "%lf %lf", &ms, &kib) != 2) std::abort();
    pclose(p);
    peaks.push_back(kib / 1024.0);
    return ms;
  };
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      double c, h;
      if (r % 2 == 0) c = loadOnce("child", child_peak), h = loadOnce("here", here_peak);
      else h = loadOnce("here", here_peak), c = loadOnce("child", child_peak);
      child_ms.push_back(c), here_ms.push_back(h), ratio.push_back(c / h);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["rounds"] = kRounds;
  state.counters["child_ms_median"] = median(child_ms);
  state.counters["in_process_ms_median"] = median(here_ms);
  state.counters["overhead_pct_median"] = 100.0 * (median(ratio) - 1.0);
  state.counters["parent_peak_MB_median"] = median(child_peak);
  state.counters["in_process_peak_MB_median"] = median(here_peak);
  state.SetLabel("seed " + std::to_string(kSeed) + ", 1M triangles, fresh process per load");
}
BENCHMARK(BM_LoadVrml1M_ChildVsInProcess)->Unit(benchmark::kMillisecond)->Iterations(1);

/// The X3D front end's cost: kRounds rounds, each loading the scene once per encoding in
/// fresh processes (the order rotating), as tourgen loads (a child process: time) and in
/// process (the reader's own peak memory, translation and Coin included); medians.
void BM_LoadX3dVsVrml1M(benchmark::State& state) {
  constexpr int kRounds = 9;
  long triangles = 0;
  const Encoding encodings[3] = {Encoding::Vrml97, Encoding::X3dXml, Encoding::X3dClassic};
  std::string paths[3];
  const bool flat = state.range(0) == 1;
  for (int i = 0; i < 3; ++i) paths[i] = generateMixedScene(encodings[i], flat, triangles);
  std::vector<double> ms[3], peak[3], time_ratio[3], peak_ratio[3];
  auto loadOnce = [&](const char* mode, const std::string& path, double& kib) {
    const std::string cmd = "/proc/" + std::to_string(getpid()) + "/exe --one-load " + mode + " " + path;
    std::FILE* p = popen(cmd.c_str(), "r");
    double t = -1;
    if (!p || std::fscanf(p, "%lf %lf", &t, &kib) != 2) std::abort();
    pclose(p);
    return t;
  };
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      double t[3], k[3];
      for (int j = 0; j < 3; ++j) {
        const int i = (r + j) % 3;
        double ignored = 0;
        t[i] = loadOnce("child", paths[i], ignored);
        loadOnce("here", paths[i], k[i]);
      }
      for (int i = 0; i < 3; ++i) {
        ms[i].push_back(t[i]), peak[i].push_back(k[i] / 1024.0);
        time_ratio[i].push_back(t[i] / t[0]), peak_ratio[i].push_back(k[i] / k[0]);
      }
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const char* names[3] = {"vrml", "x3d", "x3dv"};
  for (int i = 0; i < 3; ++i) {
    state.counters[std::string(names[i]) + "_ms"] = median(ms[i]);
    state.counters[std::string(names[i]) + "_peak_MB"] = median(peak[i]);
    state.counters[std::string(names[i]) + "_file_MB"] = std::filesystem::file_size(paths[i]) / 1048576.0;
  }
  for (int i = 1; i < 3; ++i) {
    state.counters[std::string(names[i]) + "_time_x"] = median(time_ratio[i]);
    state.counters[std::string(names[i]) + "_peak_x"] = median(peak_ratio[i]);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["rounds"] = kRounds;
  state.SetLabel("seed " + std::to_string(kSeed) + (flat ? ", every part's Shape written out" : ", 4 prototypes") +
                 ", half the parts USE, fresh process per load");
}
/// Arg 0: the parts are prototype instances (the scene); arg 1: each part's Shape
/// written out (about 20 MB of text: what the XML parse and the translation cost).
BENCHMARK(BM_LoadX3dVsVrml1M)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--one-load") return oneLoad(argv[2], argv[3]);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
