// tourgen bench paper: the paper's experiment (§5.2) on tours/paper-scenario.yaml, with
// the two weight sets of its Figure 3, timed here beside the paper's own figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/units.h"
#include "tourgen/export/map_image.h"
#include "tourgen/guide/guide.h"
#include "tourgen/layout/layout.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"
#include "tourgen/tour/tour.h"

namespace tourgen::cli {
namespace {

struct BenchOptions {
  std::string what;
  std::string tour = "tours/paper-scenario.yaml";
  bool json = false;
  int runs = 9;
  std::string maps;  ///< folder for Figure 3's pictures (map of each weight set's paths)
  std::string f4;  ///< equation (1)'s f4: "paper" (guide's frame) or "world" (F4Mode); empty: the tour's camera.f4
};

template <class F>
double medianSeconds(int runs, F f) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int runBench(const BenchOptions& o) {
  // The same path as `tourgen plan` up to the guide's walk (tourgen/pipeline/pipeline.h).
  PlannedTour t;
  if (const int status = exitStatusOf(readTour(o.tour, t), t.diag)) return status;
  if (!o.maps.empty() && checkOutput(t, o.maps)) return kExitBadInput;
  if (const int status = exitStatusOf(planWalk(t), t.diag)) return status;
  const std::optional<Tour>& tour = t.tour;
  const std::optional<Layout>& layout = t.layout;
  const std::vector<TargetState>& target = t.target;
  ObserverParams op = t.op;
  if (!o.f4.empty()) op.f4 = o.f4 == "world" ? F4Mode::World : F4Mode::Paper;
  const CameraSpec& cs = tour->camera;
  const CTSpace ct = makeCTSpace(static_cast<int>(target.size()), op);

  struct WeightSet {
    const char* name;
    double w[4];
  } sets[] = {{"prefer distance (Figure 3a): w = 1, 10, 1, 1", {1, 10, 1, 1}},
              {"prefer angle (Figure 3b): w = 1, 1, 10, 1", {1, 1, 10, 1}}};
  nlohmann::json j;
  j["scenario"] = {{"tour", o.tour},
                   {"workspace_cells", {layout->walk_grid.width, layout->walk_grid.height}},
                   {"time_steps", ct.steps},
                   {"ct_cells", {ct.steps, ct.n_l, ct.n_alpha}},
                   {"l_min_l0_l_max_units", {op.l_min_m / tour->cell_m, 2.0 / tour->cell_m, op.l_max_m / tour->cell_m}},
                   {"alpha_deg", {-cs.angle_range_deg, cs.angle_range_deg, cs.angle_step_deg}},
                   {"runs_per_median", o.runs},
                   {"f4", op.f4 == F4Mode::World ? "world" : "paper"}};
  j["paper"] = {{"best_first_with_dm_s", 0.16}, {"best_first_without_dm_s", 1.43}, {"machine", "Celeron 400 MHz, Java"}};
  std::unique_ptr<DistanceMap> dm;
  const double dm_s = medianSeconds(o.runs, [&] {
    dm = std::make_unique<DistanceMap>(layout->sight_grid, static_cast<int>(std::lround(360.0 / cs.angle_step_deg)), op.l_max_m);
  });
  const double dm_paper_s = medianSeconds(std::max(1, o.runs / 3), [&] {
    DistanceMap cobst(layout->sight_grid, dm->bins(), op.l_max_m, DistanceMap::Build::CObstacles);
  });
  // The per-layout index of the camera's disk (distance transform), built once like the
  // distance map; the searches below are timed without it, as the paper times its search.
  std::unique_ptr<SightIndex> with_dm, without_dm;
  const double index_s = medianSeconds(o.runs, [&] {
    with_dm = std::make_unique<SightIndex>(layout->sight_grid, op.camera_radius_m, dm.get());
  });
  without_dm = std::make_unique<SightIndex>(layout->sight_grid, op.camera_radius_m);
  j["distance_map"] = {{"median_build_s", dm_s}, {"c_obstacles_median_build_s", dm_paper_s}, {"bins", dm->bins()},
                       {"bytes", dm->bytes()}, {"sight_index_median_build_s", index_s}};
  j["results"] = nlohmann::json::array();
  // --maps DIR: a staged output folder like plan's, checked above before any work.
  std::unique_ptr<OutputFolder> maps_folder;
  if (!o.maps.empty()) {
    maps_folder = std::make_unique<OutputFolder>();
    if (!maps_folder->begin(o.maps, {t.tour_path, tour->model}, t.diag)) {
      printError(t.diag, "");
      return kExitBadInput;
    }
  }
  for (const WeightSet& ws : sets) {  // (a pointer into sets: Figure 3a, then 3b)
    ViewPreference pref;
    pref.l0_m = 2.0, pref.alpha0_rad = 0;
    std::copy(ws.w, ws.w + 4, pref.w);
    const std::vector<ViewPreference> prefs{pref};
    CameraPlan bf, bf_nodm, opt, re;
    const double bf_s = medianSeconds(o.runs, [&] { bf = planBestFirst(*with_dm, target, op, prefs); });
    const double bf_nodm_s = medianSeconds(o.runs, [&] { bf_nodm = planBestFirst(*without_dm, target, op, prefs); });
    const double opt_s = medianSeconds(o.runs, [&] { opt = planOptimal(*with_dm, target, op, prefs); });
    const double re_s = medianSeconds(o.runs, [&] { re = planReactive(layout->sight_grid, target, op, prefs); });
    auditCameraPlan(layout->sight_grid, target, op, bf);
    auditCameraPlan(layout->sight_grid, target, op, opt);
    if (maps_folder) {
      // Figure 3 as maps: the target's walk, best-first's and optimal's camera paths, and
      // best-first's lines of sight every 2 s.
      const int n = static_cast<int>(&ws - sets);
      for (const CameraPlan* c : {&bf, &opt}) {
        MapPicture pic;
        pic.title = std::string(c == &bf ? "best-first" : "optimal") + ", " + ws.name + " (red: target, green: observer)";
        pic.max_size_px = 900;
        for (const TargetState& s : target) pic.guide_path.push_back({s.u_m, s.v_m});
        for (const CameraStep& s : c->steps) pic.camera_path.push_back({s.u_m, s.v_m});
        for (std::size_t k = 0; k < c->steps.size(); k += 20)
          pic.sight_lines.push_back({{c->steps[k].u_m, c->steps[k].v_m}, {target[k].u_m, target[k].v_m}});
        const std::string stem = maps_folder->file(std::string("figure3") + (n == 0 ? "a" : "b") + (c == &bf ? "_best_first" : "_optimal"));
        std::string why;
        if (!writeMapPictures(*layout, pic, stem + ".svg", stem + ".png", why)) {
          std::fprintf(stderr, "%s: error: %s\n", o.maps.c_str(), why.c_str());
          return kExitBadInput;
        }
      }
    }
    // Figure 3's point in numbers: the mean distance of l from l0 and of alpha from alpha0.
    auto deviation = [&](const CameraPlan& c) {
      double dl = 0, da = 0;
      for (const CameraStep& s : c.steps) dl += std::fabs(s.l_m - pref.l0_m), da += std::fabs(s.alpha_rad - pref.alpha0_rad);
      const double n = std::max<std::size_t>(1, c.steps.size());
      return nlohmann::json{{"mean_abs_l_minus_l0_m", dl / n}, {"mean_abs_alpha_minus_alpha0_deg", degrees(da / n)}};
    };
    j["results"].push_back({{"weights", ws.name},
                            {"best_first_without_dm", {{"median_s", bf_nodm_s}, {"exact_segment_tests", bf_nodm.exact_los_tests}}},
                            {"best_first", {{"found", bf.found}, {"status", toString(bf.status)}, {"median_s", bf_s}, {"cells_visited", bf.cells_visited},
                                            {"exact_segment_tests", bf.exact_los_tests},
                                            {"legality_checks", bf.legality_checks}, {"cost", bf.cost.total}, {"deviation", deviation(bf)},
                                            {"occluded_steps", bf.occluded_steps}, {"vmax_violations", bf.vmax_violations}}},
                            {"optimal", {{"found", opt.found}, {"status", toString(opt.status)}, {"median_s", opt_s}, {"legal_cells_reached", opt.cells_visited},
                                         {"exact_rays", opt.exact_los_tests}, {"legality_checks", opt.legality_checks},
                                         {"deviation", deviation(opt)},
                                         {"cost", opt.cost.total}, {"occluded_steps", opt.occluded_steps},
                                         {"vmax_violations", opt.vmax_violations}}},
                            {"reactive", {{"median_s", re_s}, {"cost", re.cost.total}, {"occluded_steps", re.occluded_steps},
                                          {"deviation", deviation(re)},
                                          {"pops", re.vmax_violations}}}});
  }
  if (maps_folder && !maps_folder->commit(t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("The paper's experiment (§5.2) on %s\n", o.tour.c_str());
  std::printf("  workspace %d x %d cells, %d time steps, CT'' %d x %d x %d, alpha +-%.0f deg in %.0f deg steps\n",
              layout->walk_grid.width, layout->walk_grid.height, ct.steps, ct.steps, ct.n_l, ct.n_alpha,
              cs.angle_range_deg, cs.angle_step_deg);
  std::printf("  f4 (equation (1)): %s\n", op.f4 == F4Mode::World ? "world displacement, the guide's motion included, / (v_max dt)"
                                                            : "the paper's, in the guide's frame at the parent's time, / its largest move");
  std::printf("  paper (Celeron 400 MHz, Java): best-first 0.16 s with its distance map, 1.43 s without\n");
  std::printf("  distance map: %d bins, %zu KB; built in %.2f ms by the rotated sweep (used below), %.2f ms the paper's way (C-obstacles)\n",
              dm->bins(), dm->bytes() / 1024, 1e3 * dm_s, 1e3 * dm_paper_s);
  std::printf("  camera-disk index (distance transform): built in %.2f ms, once per layout like the distance map\n", 1e3 * index_s);
  for (const auto& r : j["results"]) {
    std::printf("  %s\n", r["weights"].get<std::string>().c_str());
    std::printf("    best-first without DM %8.2f ms (%zu exact segment tests); with DM (exact rays cast where it cannot tell):\n",
                1e3 * r["best_first_without_dm"]["median_s"].get<double>(),
                r["best_first_without_dm"]["exact_segment_tests"].get<std::size_t>());
    std::printf("    best-first  %8.2f ms  %7zu cells visited  %6zu rays  cost %7.1f  occluded %d  v_max violations %d\n",
                1e3 * r["best_first"]["median_s"].get<double>(), r["best_first"]["cells_visited"].get<std::size_t>(),
                r["best_first"]["exact_segment_tests"].get<std::size_t>(),
                r["best_first"]["cost"].get<double>(), r["best_first"]["occluded_steps"].get<int>(),
                r["best_first"]["vmax_violations"].get<int>());
    std::printf("    optimal     %8.2f ms  %7zu cells reached  %6zu rays  cost %7.1f  occluded %d  v_max violations %d\n",
                1e3 * r["optimal"]["median_s"].get<double>(), r["optimal"]["legal_cells_reached"].get<std::size_t>(),
                r["optimal"]["exact_rays"].get<std::size_t>(),
                r["optimal"]["cost"].get<double>(), r["optimal"]["occluded_steps"].get<int>(),
                r["optimal"]["vmax_violations"].get<int>());
    std::printf("    reactive    %8.2f ms  cost %7.1f  occluded steps %d  pops (v_max violations) %d\n",
                1e3 * r["reactive"]["median_s"].get<double>(), r["reactive"]["cost"].get<double>(),
                r["reactive"]["occluded_steps"].get<int>(), r["reactive"]["pops"].get<int>());
    std::printf("    mean |l - l0| / |alpha - alpha0|: best-first %.2f m / %.1f deg, optimal %.2f m / %.1f deg\n",
                r["best_first"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["best_first"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>(),
                r["optimal"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
                r["optimal"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>());
  }
  std::printf("  (median of %d runs each; `tourgen bench paper --json` for all figures)\n", o.runs);
  return kExitOk;
}

}  // namespace

Run addBenchCommand(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Run a built-in benchmark (paper: the paper's experiment, §5.2)");
  cmd->add_option("WHAT", opts->what, "Which benchmark: paper")->required()->check(CLI::IsMember({"paper"}));
  cmd->add_option("--tour", opts->tour, "The scenario's tour file")->default_val("tours/paper-scenario.yaml");
  cmd->add_option("--runs", opts->runs, "Runs per median")->default_val(9)->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", opts->json, "Print one JSON object");
  cmd->add_option("--maps", opts->maps, "Also draw Figure 3 (each weight set's paths) into this folder as SVG and PNG");
  cmd->add_option("--f4", opts->f4,
                  "Equation (1)'s f4: paper (the camera's move in the guide's frame, the default) or world (its "
                  "displacement in the world, the guide's motion included); default: the tour's camera.f4")
      ->check(CLI::IsMember({"paper", "world"}));
  cmd->footer(
      "The scenario: a 128 x 128 workspace (0.1 m cells), a target walk of 302 steps, 3 deg angle\n"
      "steps, l_min / l0 / l_max = 12 / 20 / 60 units, alpha +-110 deg, alpha0 behind the target,\n"
      "with the two weight sets of the paper's Figure 3.\n\n"
      "Examples:\n"
      "  tourgen bench paper\n"
      "  tourgen bench paper --f4 world\n"
      "  tourgen bench paper --json > paper.json");
  return [opts] { return runBench(*opts); };
}

}  // namespace tourgen::cli
