// tourgen bench paper | online | horizon: the options, then the experiments of
// tourgen/experiments (the paper's §5.2, its on-line experiment of Figures 5-7, the
// receding camera against §6's claim) printed as a table or one JSON object.
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_horizon.h"
#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/experiments/online_experiment.h"
#include "tourgen/experiments/paper_experiment.h"

namespace tourgen::cli {
namespace {

struct BenchOptions {
  std::string what;
  std::string tour = "tours/paper-scenario.yaml";
  bool json = false;
  int runs = 0;      ///< 0: the benchmark's default (paper: runs per median, 9; online: repeats, 3)
  std::string maps;  ///< folder for the figures' pictures (paper: Figure 3; online: Figures 6 and 7)
  std::uint32_t seed = 2002;  ///< online: the Figure 7 drag's random walk
  int walks = 50;             ///< horizon: perturbed walks per scenario
  std::string f4;  ///< equation (1)'s f4: "paper" (guide's frame) or "world" (F4Mode); empty: the tour's camera.f4
  bool smoothing = true;  ///< paper: smooth the planned paths too (figures, maps); --no-smoothing: raw maps only
};

/// One weight set's lines of bench paper's table.
void printPaperResult(const nlohmann::json& r) {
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
  for (const char* who : {"best_first", "optimal"}) {
    const auto& sm = r["smoothing"][who];
    const auto &mo = sm["motion"], &rm = sm["raw_motion"];
    const double plan_s = r[who]["median_s"].get<double>();
    std::printf("    smoothed %-10s %5.2f ms (%3.0f %% of its plan), %d pinned; accel %.2f RMS / %.2f max m/s^2 (raw %.2f / %.2f),"
                " %d reversals (raw %d), yaw accel %.0f deg/s^2 max (raw %.0f); cost %.1f (raw %.1f)  occluded %d  v_max violations %d\n",
                std::string(who) == "best_first" ? "best-first" : "optimal", 1e3 * sm["median_s"].get<double>(),
                plan_s > 0 ? 100 * sm["median_s"].get<double>() / plan_s : 0.0, sm["pinned_steps"].get<int>(),
                mo["accel_rms_mps2"].get<double>(), mo["accel_max_mps2"].get<double>(), rm["accel_rms_mps2"].get<double>(),
                rm["accel_max_mps2"].get<double>(), mo["reversals"].get<int>(), rm["reversals"].get<int>(),
                mo["yaw_accel_max_degps2"].get<double>(), rm["yaw_accel_max_degps2"].get<double>(), sm["cost"].get<double>(),
                sm["raw_cost"].get<double>(), sm["occluded_steps"].get<int>(), sm["vmax_violations"].get<int>());
  }
  std::printf("    mean |l - l0| / |alpha - alpha0|: best-first %.2f m / %.1f deg, optimal %.2f m / %.1f deg\n",
              r["best_first"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
              r["best_first"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>(),
              r["optimal"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
              r["optimal"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>());
  std::printf("      smoothed: best-first %.2f m / %.1f deg, optimal %.2f m / %.1f deg\n",
              r["smoothing"]["best_first"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
              r["smoothing"]["best_first"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>(),
              r["smoothing"]["optimal"]["deviation"]["mean_abs_l_minus_l0_m"].get<double>(),
              r["smoothing"]["optimal"]["deviation"]["mean_abs_alpha_minus_alpha0_deg"].get<double>());
}

void printPaper(const nlohmann::json& j) {
  const auto& sc = j["scenario"];
  const auto& dm = j["distance_map"];
  const auto& ct = sc["ct_cells"];
  std::printf("The paper's experiment (§5.2) on %s\n", sc["tour"].get<std::string>().c_str());
  std::printf("  workspace %d x %d cells, %d time steps, CT'' %d x %d x %d, alpha +-%.0f deg in %.0f deg steps\n",
              sc["workspace_cells"][0].get<int>(), sc["workspace_cells"][1].get<int>(), sc["time_steps"].get<int>(),
              ct[0].get<int>(), ct[1].get<int>(), ct[2].get<int>(), sc["alpha_deg"][1].get<double>(),
              sc["alpha_deg"][2].get<double>());
  std::printf("  f4 (equation (1)): %s\n", sc["f4"] == "world" ? "world displacement, the guide's motion included, / (v_max dt)"
                                                            : "the paper's, in the guide's frame at the parent's time, / its largest move");
  std::printf("  paper (Celeron 400 MHz, Java): best-first 0.16 s with its distance map, 1.43 s without\n");
  std::printf("  distance map: %d bins, %zu KB; built in %.2f ms by the rotated sweep (used below), %.2f ms the paper's way (C-obstacles)\n",
              dm["bins"].get<int>(), dm["bytes"].get<std::size_t>() / 1024, 1e3 * dm["median_build_s"].get<double>(),
              1e3 * dm["c_obstacles_median_build_s"].get<double>());
  std::printf("  camera-disk index (distance transform): built in %.2f ms, once per layout like the distance map\n",
              1e3 * dm["sight_index_median_build_s"].get<double>());
  for (const auto& r : j["results"]) printPaperResult(r);
  std::printf("  (median of %d runs each; `tourgen bench paper --json` for all figures)\n", j["scenario"]["runs_per_median"].get<int>());
}

int runBenchPaper(const BenchOptions& o) {
  PaperExperimentOptions po;
  po.tour = o.tour, po.runs = o.runs, po.maps = o.maps, po.f4 = o.f4, po.smoothing = o.smoothing;
  nlohmann::json j;
  Diagnostics diag;
  if (const int status = exitStatusOf(runPaperExperiment(po, j, diag), diag)) return status;
  if (o.json)
    std::cout << jsonText(j, 2) << "\n";
  else
    printPaper(j);
  return kExitOk;
}

void printExecution(const char* label, const nlohmann::json& m) {
  const auto& r = m["refused"];
  const auto& v = m["visited"];
  const auto& us = m["micros_per_step"];
  std::printf("    %-22s accepted %3d of %3d commands (refused: %d collision, %d no return, %d speed, %d out of range); %d steps off the plan\n",
              label, m["accepted"].get<int>(), m["commands"].get<int>(), r["collision"].get<int>(), r["no_return"].get<int>(),
              r["speed"].get<int>(), r["out_of_range"].get<int>(), m["executed_off_plan_steps"].get<int>());
  if (v["searches"].get<int>() > 0)
    std::printf("    %-22s configurations visited %.1f per step, %.1f per search (%d searches), %zu at most; per step %.1f us mean, "
                "%.1f us p99, %.1f us max (that step visited %zu)\n",
                "", v["mean_per_step"].get<double>(), v["mean_per_search"].get<double>(), v["searches"].get<int>(),
                v["max"].get<std::size_t>(), us["mean"].get<double>(), us["p99"].get<double>(), us["max"].get<double>(),
                us["visited_by_slowest_step"].get<std::size_t>());
  else
    std::printf("    %-22s no search (one table entry per command); per step %.1f us mean, %.1f us p99, %.1f us max\n", "",
                us["mean"].get<double>(), us["p99"].get<double>(), us["max"].get<double>());
  std::printf("    %-22s precomputation %.2f ms; audit of the executed path: %d occluded steps, %d v_max violations\n", "",
              1e3 * m["precompute_s"]["median"].get<double>(), m["audit"]["occluded_steps"].get<int>(),
              m["audit"]["vmax_violations"].get<int>());
}

void printOnline(const nlohmann::json& j) {
  const auto& sc = j["scenario"];
  const auto& ct = sc["ct_cells"];
  const auto& plan = j["plan"];
  std::printf("The paper's on-line experiment (§4.1, Figures 5-7) on %s\n", sc["tour"].get<std::string>().c_str());
  std::printf("  CT'' %d x %d x %d, %d execution steps (one command each), l step %.2f m, alpha step %.0f deg, v_max %.1f m/s, dt %.2f s\n",
              ct[0].get<int>(), ct[1].get<int>(), ct[2].get<int>(), sc["execution_steps"].get<int>(), sc["l_step_m"].get<double>(),
              sc["alpha_step_deg"].get<double>(), sc["v_max_mps"].get<double>(), sc["dt_s"].get<double>());
  std::printf("  the plan: %s (as `tourgen plan`, the tour's own preferences", plan["planner"].get<std::string>().c_str());
  for (const auto& p : plan["windows"])
    std::printf("; l0 %.1f m, alpha0 %.0f deg, w = %g, %g, %g, %g", p["l0_m"].get<double>(), p["alpha0_deg"].get<double>(),
                p["w"][0].get<double>(), p["w"][1].get<double>(), p["w"][2].get<double>(), p["w"][3].get<double>());
  std::printf("), %zu cells visited, %.1f ms\n", plan["cells_visited"].get<std::size_t>(), 1e3 * plan["plan_s"].get<double>());
  std::printf("  the paper (Figure 7, on its own tour; Celeron 400 MHz, Java): \"out of the 346 execution steps, only 75\n"
              "  modifications are feasible\"; \"The average number of configurations visited in each on-line search is only 23,\n"
              "  and the maximal planning time in an execution step is around 60ms (about 230 configurations were visited)\".\n"
              "  (For Figure 6 it gives no figures.)\n");
  for (const auto& d : j["drags"]) {
    std::printf("  %s drag: %s\n", d["name"].get<std::string>() == "figure6" ? "Figure 6" : "Figure 7",
                d["description"].get<std::string>().c_str());
    printExecution("safe path (Figure 5)", d["modes"]["paper"]);
    const auto& v = d["modes"]["viability"];
    printExecution("viability", v);
    std::printf("    %-22s Figure 5 from the same states refused %d of %d decided commands although safe (accepted %d unsafe)\n",
                "", v["paper_refused_safe"].get<int>(), v["paper_compared"].get<int>(), v["paper_accepted_unsafe"].get<int>());
  }
  const auto& pvo = j["viability_precompute_vs_optimal"];
  std::printf("  the viability table against the optimal planner on the same CT'' (the tour's preferences; %d runs of each,\n"
              "  interleaved, after one warm-up; medians):",
              pvo["automatic_threads"]["runs"].get<int>());
  for (const char* team : {"automatic_threads", "one_thread"}) {
    const auto& r = pvo[team];
    const int threads = r["threads"].get<int>();
    std::printf(" %s%d thread%s %.2f ms vs %.2f ms (ratio %.2f)", team == std::string("one_thread") ? "; " : "", threads,
                threads == 1 ? "" : "s", 1e3 * r["viability_pass_median_s"].get<double>(),
                1e3 * r["optimal_planner_median_s"].get<double>(), r["ratio"].get<double>());
  }
  std::printf("\n");
  const int runs = j["parameters"]["runs"].get<int>();
  std::printf("  (per-step times from the executor, over %d run%s after one warm-up; precomputation the median; `--json` for all)\n",
              runs, runs == 1 ? "" : "s");
}

int runBenchOnline(const BenchOptions& o) {
  OnlineExperimentOptions oo;
  oo.tour = o.tour, oo.runs = o.runs, oo.maps = o.maps, oo.seed = o.seed, oo.f4 = o.f4;
  OnlineExperiment r;
  Diagnostics diag;
  const PipelineStatus status = runOnlineExperiment(oo, r, diag);
  if (!r.failed_check.empty()) {
    std::fprintf(stderr, "%s: %s\n", o.tour.c_str(), r.failed_check.c_str());
    return kExitInternal;
  }
  if (const int exit_status = exitStatusOf(status, diag)) return exit_status;
  if (o.json)
    std::cout << jsonText(r.figures, 2) << "\n";
  else
    printOnline(r.figures);
  return kExitOk;
}

}  // namespace

Run addBenchCommand(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run a built-in benchmark (paper: the paper's experiment, §5.2; online: its on-line experiment, Figures 6 "
               "and 7; horizon: the receding-horizon camera against §6's claim)");
  cmd->add_option("WHAT", opts->what, "Which benchmark: paper, online or horizon")
      ->required()
      ->check(CLI::IsMember({"paper", "online", "horizon"}));
  CLI::Option* tour = cmd->add_option("--tour", opts->tour,
                                      "The scenario's tour file (horizon: default both tours/paper-scenario.yaml and "
                                      "tours/factory-demo.yaml)")
                          ->default_val("tours/paper-scenario.yaml");
  CLI::Option* walks = cmd->add_option("--walks", opts->walks, "horizon: seeded perturbed walks per scenario (default 50)")
                           ->check(CLI::Range(1, 10000));
  cmd->add_option("--runs", opts->runs, "paper: runs per median (default 9); online: timed repeats of each execution (default 3)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", opts->json, "Print one JSON object");
  cmd->add_option("--maps", opts->maps,
                  "Also draw the figures into this folder as SVG and PNG (paper: Figure 3; online: Figures 6 and 7)");
  CLI::Option* seed = cmd->add_option("--seed", opts->seed, "online: the seed of the Figure 7 drag")->default_val(2002);
  CLI::Option* smoothing = cmd->add_flag("--smoothing,!--no-smoothing", opts->smoothing,
                                         "paper: also smooth best-first's and optimal's paths (default; the maps draw the "
                                         "smoothed paths, --no-smoothing the raw ones)");
  cmd->add_option("--f4", opts->f4,
                  "Equation (1)'s f4: paper (the camera's move in the guide's frame, the default) or world (its "
                  "displacement in the world, the guide's motion included); default: the tour's camera.f4")
      ->check(CLI::IsMember({"paper", "world"}));
  cmd->footer(
      "The scenario: a 128 x 128 workspace (0.1 m cells), a target walk of 302 steps, 3 deg angle\n"
      "steps, l_min / l0 / l_max = 12 / 20 / 60 units, alpha +-110 deg, alpha0 behind the target.\n\n"
      "paper: best-first, optimal and reactive with the two weight sets of the paper's Figure 3.\n\n"
      "online: the camera planned as `tourgen plan` plans it (the tour's planner and preferences), then\n"
      "executed by OnlineExecutor in the paper's mode (ExecuteSafePath, Figure 5) and the viability\n"
      "mode, one command per execution step, under two drags (in CT'' index steps of l and alpha):\n"
      "  Figure 6: the steps cut in four quarters of floor(steps / 4); in quarter p the first\n"
      "    min(30, quarter) steps push +alpha, -alpha, +l, -l (p = 0..3), the rest are zero commands\n"
      "    (the camera follows its safe path).\n"
      "  Figure 7: a held mouse drag: one of the 8 non-zero directions in {-1, 0, +1}^2, kept each\n"
      "    step with p = 0.85, else redrawn uniformly (std::mt19937(--seed), rng() % n).\n"
      "Every execution runs once as a warm-up, then --runs times (the same decisions each time,\n"
      "checked); per-step figures come from the executor's own timing over all runs. The viability\n"
      "mode runs once more with the paper's decision compared on every command.\n\n"
      "Examples:\n"
      "  tourgen bench paper\n"
      "  tourgen bench paper --f4 world\n"
      "  tourgen bench paper --json > paper.json\n"
      "  tourgen bench online\n"
      "  tourgen bench online --seed 7 --maps online-figures\n\n"
      "horizon: on each scenario, --walks seeded walks of the planned path with speed changes (±30 %\n"
      "every 4 s on average) and two pauses of 2 s; the receding camera (constant-turn prediction) with\n"
      "windows 1, 2, 5, 10, 20 and the whole tour, the reactive follow camera, and the optimal plan that\n"
      "knows the walk; the anytime mode at 50, 200 and 1000 us per step; faster and less predictable\n"
      "guides with windows 5 and 20.\n"
      "  tourgen bench horizon\n"
      "  tourgen bench horizon --tour tours/paper-scenario.yaml --walks 10 --json");
  return [opts, seed, smoothing, tour, walks] {
    BenchOptions o = *opts;
    if (o.what == "horizon") {
      if (seed->count() || smoothing->count() || o.runs || !o.maps.empty() || !o.f4.empty()) {
        std::fprintf(stderr, "tourgen bench horizon: error: it takes --tour, --walks and --json only\n");
        return static_cast<int>(kExitBadInput);
      }
      const std::vector<std::string> tours =
          tour->count() ? std::vector<std::string>{o.tour} : std::vector<std::string>{"tours/paper-scenario.yaml", "tours/factory-demo.yaml"};
      return runBenchHorizon(tours, o.walks, o.json);
    }
    if (walks->count()) {
      std::fprintf(stderr, "tourgen bench %s: error: --walks is for `tourgen bench horizon`\n", o.what.c_str());
      return static_cast<int>(kExitBadInput);
    }
    if (o.what == "online" && smoothing->count()) {
      std::fprintf(stderr, "tourgen bench online: error: --smoothing/--no-smoothing is for `tourgen bench paper` (the executor runs on the planner's steps)\n");
      return static_cast<int>(kExitBadInput);
    }
    if (o.what == "paper") {
      if (seed->count()) {
        std::fprintf(stderr, "tourgen bench paper: error: --seed is for `tourgen bench online` (bench paper draws nothing at random)\n");
        return static_cast<int>(kExitBadInput);
      }
      if (o.runs == 0) o.runs = 9;
      return runBenchPaper(o);
    }
    if (o.runs == 0) o.runs = 3;
    return runBenchOnline(o);
  };
}

}  // namespace tourgen::cli
