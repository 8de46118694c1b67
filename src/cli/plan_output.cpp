// The command line's side of the pipeline (see plan_output.h).
#include "plan_output.h"

#include <cstdio>

#include "model_args.h"

namespace tourgen::cli {

int exitStatusOf(PipelineStatus status, const Diagnostics& diag) {
  if (status == PipelineStatus::Ok) return kExitOk;
  printError(diag, "internal error: a pipeline step failed without saying why");
  switch (status) {
    case PipelineStatus::BadInput: return kExitBadInput;
    case PipelineStatus::Infeasible: return kExitInfeasible;
    default: return kExitInternal;
  }
}

int checkOutput(PlannedTour& t, const std::string& out) {
  if (checkOutputTarget(out, t.inputs, t.diag)) return kExitOk;
  printError(t.diag, "");
  return kExitBadInput;
}

int beginPlanOutput(PlannedTour& t, const std::string& out, OutputFolder& folder, nlohmann::json& report) {
  if (!folder.begin(out, t.inputs, t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (!writePlanFiles(t, folder.path(), report, out)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  return kExitOk;
}

void printPlanSummary(const PlannedTour& t, const std::string& out) {
  const GuidePlan& plan = t.walk;
  const CameraPlan& cam = t.cam;
  const GuideParams& gp = t.gp;
  const std::string& planner = t.planner;
  std::printf("%s -> %s/\n", t.tour_path.c_str(), out.c_str());
  std::printf("  guide        %.1f m in %.1f s through %zu stops, min clearance %.3f m (radius %.2f m), %d pivot%s\n",
              plan.length_m, plan.duration_s, plan.stops.size(), plan.min_clearance_m, gp.radius_m, plan.pivots,
              plan.pivots == 1 ? "" : "s");
  std::printf("  camera       %s: %zu steps, %zu cells visited, cost %.1f, %d occluded steps, %d speed violations\n",
              planner.c_str(), cam.steps.size(), cam.cells_visited, cam.cost.total, cam.occluded_steps, cam.vmax_violations);
  if (!t.online_mode.empty()) {
    const OnlineCounts& c = t.online_counts;
    std::size_t pushes = 0, visited = 0;
    for (const PlannedTour::OnlineRow& r : t.online_rows) pushes += r.dl_m != 0 || r.dalpha_deg != 0, visited += r.visited;
    std::printf("  online       %s (%s): %zu pushes over %zu steps, %d accepted, refused %d no way back, %d collision, "
                "%d speed, %d out of range; %.1f cells visited per step\n",
                t.online_mode.c_str(), t.online_source.c_str(), pushes, t.online_rows.size(), c.accepted - c.zero,
                c.no_return, c.collision, c.speed, c.out_of_range,
                t.online_rows.empty() ? 0.0 : double(visited) / t.online_rows.size());
  }
  std::printf("  times        load %.3f s, layout %.3f s, guide %.3f s, camera %.3f s\n", t.load_s, t.layout_s, plan.plan_s,
              cam.plan_s);
  std::printf("  files        guide.csv camera.csv tour.wrl tour.x3d camera_keyframes.json report.json map.svg map.png\n"
              "               walk/sight .pgm .yaml layout.json obstacles.json%s\n",
              t.online_mode.empty() ? "" : "\n               camera_planned.csv online.csv");
  for (const std::string& w : plan.warnings) std::printf("  %s: warning: %s\n", t.tour_path.c_str(), w.c_str());
  for (const Diagnostic& d : t.diag.warnings()) std::printf("  %s\n", formatDiagnostic(d).c_str());
}

}  // namespace tourgen::cli
