// On-line modification in the pipeline (see online_run.h).
#include "tourgen/pipeline/online_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/base/units.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/pipeline/command_steps.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen {
namespace {

/// A refusal's name in online.csv: one word ("no-return", "out-of-range").
std::string csvReason(OnlineReason r) {
  std::string s = toString(r);
  for (char& c : s)
    if (c == ' ') c = '-';
  return s;
}

}  // namespace

bool wantsOnline(const Tour& tour, const PipelineOptions& options) {
  return tour.online_mode != "none" || !tour.online_commands.empty() || !options.commands_file.empty();
}

PipelineStatus runOnline(const PipelineOptions& req, PlannedTour& t) {
  const Tour& tour = *t.tour;
  if (!wantsOnline(tour, req)) return PipelineStatus::Ok;
  // Commands without a mode get the paper's (ExecuteSafePath).
  t.online_mode = tour.online_mode == "viability" ? "viability" : "safe-path";
  const OnlineMode mode = t.online_mode == "viability" ? OnlineMode::Viability : OnlineMode::Paper;
  if (t.camera_as_executed.kind == PlannerKind::Reactive) {
    t.diag.error(tour.file, tour.online_line,
                 "on-line modification keeps the guide in view along a planned path; the reactive camera plans none: "
                 "choose planner best-first or optimal");
    return PipelineStatus::BadInput;
  }
  const int steps = static_cast<int>(t.camera_as_executed.steps.size());
  std::vector<OnlineCommandRow> per_step;
  if (!commandsPerStep(req.commands_file, t.tour->online_commands, t.op.dt_s, steps, per_step, t.online_source, t.diag))
    return PipelineStatus::BadInput;
  if (!tour.camera.height_levels)
    for (const OnlineCommandRow& c : per_step)
      if (c.dh_m != 0) {
        // A height push needs levels to move between: say so at its line rather than refuse every step.
        const bool file = !req.commands_file.empty();
        t.diag.error(file ? req.commands_file : tour.file, c.line,
                     std::string(file ? "dh" : "online.commands height") +
                         " pushes the camera's height, which has one level: give camera.height levels "
                         "({min, max, step, neutral}) or a dh of 0");
        return PipelineStatus::BadInput;
      }

  OnlineExecutor exec(t.camera_as_executed, *t.sight, t.target, t.op, preferencesOf(tour), mode, mode == OnlineMode::Viability);
  if (!exec.ready()) {
    t.diag.error(tour.file, 0, "internal error: the on-line executor refuses the plan (" + exec.message() + ")");
    return PipelineStatus::Internal;
  }
  t.stage_times.add("online_precompute", exec.precomputeSeconds());
  t.online_rows.clear();
  for (const OnlineCommandRow& c : per_step) {
    const OnlineStepResult r = exec.step({c.dl_m, radians(c.dalpha_deg), c.dh_m});
    PlannedTour::OnlineRow row;
    row.t_s = c.t_s, row.dl_m = c.dl_m, row.dalpha_deg = c.dalpha_deg, row.dh_m = c.dh_m;
    row.accepted = r.accepted, row.reason = r.reason, row.visited = r.visited, row.micros = r.micros;
    row.compared = r.paper_checked, row.compared_visited = r.paper_visited, row.compared_micros = r.paper_micros;
    t.online_rows.push_back(row);
  }
  t.online_counts = exec.counts();
  const std::vector<CameraStep>& executed = exec.executedPath();
  if (static_cast<int>(executed.size()) != steps) {
    t.diag.error(tour.file, 0, "internal error: the on-line execution ended after " + std::to_string(executed.size()) +
                                   " of " + std::to_string(steps) + " steps");
    return PipelineStatus::Internal;
  }
  // The executed camera replaces the plan, under the same exact audit (with height levels, in
  // the height columns; the triangles' audit follows in the pipeline).
  t.camera_as_planned = t.camera_as_executed;
  t.camera_as_executed.steps = executed;
  sumCameraCost(t.camera_as_executed, preferencesOf(tour), t.op);  // equation (1) of the path as executed
  if (t.sight->columns()) auditCameraPlanInColumns(*t.sight, t.target, t.op, t.camera_as_executed);
  else auditCameraPlan(t.layout->sight_grid, t.target, t.op, t.camera_as_executed);
  if (t.camera_as_executed.occluded_steps || t.camera_as_executed.vmax_violations) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "internal error: the executed camera failed its audit (%d occluded steps, %d speed violations)",
                  t.camera_as_executed.occluded_steps, t.camera_as_executed.vmax_violations);
    t.diag.error(tour.file, 0, buf);
    return PipelineStatus::Internal;
  }
  return PipelineStatus::Ok;
}

bool writeOnlineCsv(const PlannedTour& t, const std::string& path, std::string& why) {
  AtomicFile file;  // a unique temporary renamed over path (safe_write.h)
  if (!file.open(path, why)) return false;
  std::FILE* f = file.file();
  // visited, microseconds: the mode's own; figure5_*: the viability mode's comparison with
  // Figure 5 from the same state (empty where none ran: the paper's mode, or no decision).
  // With camera height levels a dh column [m per step] follows dalpha.
  const bool levels = t.tour->camera.height_levels;
  std::fprintf(f, "t,dl,dalpha%s,accepted,reason,visited,microseconds,figure5_visited,figure5_microseconds\n",
               levels ? ",dh" : "");
  for (const PlannedTour::OnlineRow& r : t.online_rows) {
    std::fprintf(f, "%.3f,%.4f,%.3f,", r.t_s, r.dl_m, r.dalpha_deg);
    if (levels) std::fprintf(f, "%.4f,", r.dh_m);
    std::fprintf(f, "%d,%s,%zu,%.2f,", r.accepted ? 1 : 0, r.accepted ? "" : csvReason(r.reason).c_str(), r.visited,
                 r.micros);
    if (r.compared) std::fprintf(f, "%zu,%.2f\n", r.compared_visited, r.compared_micros);
    else std::fprintf(f, ",\n");
  }
  return file.commit(why);  // checks every write
}

nlohmann::json onlineReport(const PlannedTour& t) {
  const OnlineCounts& c = t.online_counts;
  std::size_t pushes = 0;
  for (const PlannedTour::OnlineRow& r : t.online_rows) pushes += r.dl_m != 0 || r.dalpha_deg != 0 || r.dh_m != 0;
  // Cells visited and microseconds per step, over every execution step (own: the mode's
  // decision; compared: the viability mode's Figure 5 comparison, 0 where none ran).
  auto perStep = [&](bool compared) {
    std::vector<double> us;
    std::size_t visited_sum = 0, visited_max = 0;
    for (const PlannedTour::OnlineRow& r : t.online_rows) {
      const std::size_t v = compared ? r.compared_visited : r.visited;
      us.push_back(compared ? r.compared_micros : r.micros);
      visited_sum += v, visited_max = std::max(visited_max, v);
    }
    std::sort(us.begin(), us.end());
    auto at = [&](double q) { return us.empty() ? 0.0 : us[std::min(us.size() - 1, static_cast<std::size_t>(q * us.size()))]; };
    double us_sum = 0;
    for (double v : us) us_sum += v;
    return std::make_pair(
        nlohmann::json{{"mean", us.empty() ? 0.0 : double(visited_sum) / us.size()}, {"max", visited_max}},
        nlohmann::json{{"mean", us.empty() ? 0.0 : us_sum / us.size()}, {"p50", at(0.5)}, {"p99", at(0.99)},
                       {"max", us.empty() ? 0.0 : us.back()}});
  };
  const auto [own_visited, own_us] = perStep(false);
  nlohmann::json j = {{"mode", t.online_mode},
                      {"commands", t.online_source},
                      {"execution_steps", t.online_rows.size()},
                      {"pushes", pushes},
                      {"accepted", c.accepted - c.zero},
                      {"zero_commands", c.zero},
                      {"refused", {{"collision", c.collision}, {"no_return", c.no_return}, {"speed", c.speed},
                                   {"out_of_range", c.out_of_range}}},
                      {"visited_per_step", own_visited},
                      {"microseconds_per_step", own_us},
                      {"precompute_s", t.stage_times.seconds("online_precompute")}};
  if (t.online_mode == "viability") {
    j["paper_mode_would_refuse_although_safe"] = {{"compared", c.paper_compared}, {"refused_safe", c.paper_refused_safe}};
    // Not the mode's own figures: what deciding every command as Figure 5 also took.
    const auto [f5_visited, f5_us] = perStep(true);
    j["figure5_comparison"] = {{"commands_compared", c.paper_compared},
                               {"refused_safe", c.paper_refused_safe},
                               {"accepted_unsafe", c.paper_accepted_unsafe},
                               {"visited_per_step", f5_visited},
                               {"microseconds_per_step", f5_us}};
  }
  return j;
}

}  // namespace tourgen
