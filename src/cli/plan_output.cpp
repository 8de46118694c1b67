// The command line's side of the pipeline (see plan_output.h).
#include <algorithm>
#include "plan_output.h"

#include <cstdio>

#include "model_args.h"
#include "tourgen/pipeline/plan_report.h"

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
  if (!writePlanFiles(t, folder.path(), out)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  report = planReport(t);
  return kExitOk;
}

void printPlanSummary(const PlannedTour& t, const std::string& out) {
  const GuidePlan& plan = t.walk;
  const CameraPlan& cam = t.camera_as_executed;
  const GuideParams& gp = t.gp;
  const std::string& planner = t.planner;
  std::printf("%s -> %s/\n", t.tour_path.c_str(), out.c_str());
  std::printf("  guide        %.1f m in %.1f s through %zu stops, min clearance %.3f m (radius %.2f m), %d pivot%s\n",
              plan.length_m, plan.duration_s, plan.stops.size(), plan.min_clearance_m, gp.radius_m, plan.pivots,
              plan.pivots == 1 ? "" : "s");
  std::printf("  camera       %s: %zu steps, %zu cells visited, cost %.1f, %d occluded steps, %d speed violations\n",
              planner.c_str(), cam.steps.size(), cam.cells_visited, cam.cost.total, cam.occluded_steps, cam.vmax_violations);
  for (const PlannedTour::AppearingBox& b : t.edits)
    std::printf("  box appears  %s at %.1f s (step %d)%s; the guide and camera re-planned\n", b.label.c_str(), b.at_s, b.step,
                b.blocks_sight ? ", blocking sight" : ", below the sight band");
  if (!t.edits.empty())
    std::printf("  re-planning  guide %.1f ms, camera %.1f ms\n", 1e3 * t.stage_times.seconds("replan_guide"),
                1e3 * t.stage_times.seconds("replan_camera"));
  if (cam.kind == PlannerKind::Receding) {
    const RecedingStats& rs = t.receding;
    const StepTimes st = summarizeStepTimes(rs.step_us);
    const int window = t.tour->camera.window;
    std::printf("  receding     window %s, guide in view %.1f %% of steps, longest occlusion %.1f s, %d steps without a "
                "legal start; per step %.1f us mean, %.1f us p99, %.1f us max\n",
                window == 0 ? "whole" : std::to_string(window).c_str(),
                cam.steps.empty() ? 0.0 : 100.0 * (1.0 - double(cam.occluded_steps) / cam.steps.size()),
                rs.longest_occlusion_steps * t.op.dt_s, rs.fallback_steps, st.mean_us, st.p99_us, st.max_us);
  }
  if (!t.online_mode.empty()) {
    const OnlineCounts& c = t.online_counts;
    std::size_t pushes = 0, visited = 0, f5_visited = 0;
    double us = 0, f5_us = 0;
    for (const PlannedTour::OnlineRow& r : t.online_rows) {
      pushes += r.dl_m != 0 || r.dalpha_deg != 0, visited += r.visited, us += r.micros;
      f5_visited += r.compared_visited, f5_us += r.compared_micros;
    }
    const double steps = std::max<double>(1, t.online_rows.size());
    std::printf("  online       %s (%s): %zu pushes over %zu steps, %d accepted, refused %d no way back, %d collision, "
                "%d speed, %d out of range; %.1f cells visited, %.1f us per step\n",
                t.online_mode.c_str(), t.online_source.c_str(), pushes, t.online_rows.size(), c.accepted - c.zero,
                c.no_return, c.collision, c.speed, c.out_of_range, visited / steps, us / steps);
    if (t.online_mode == "viability")
      std::printf("               the comparison with Figure 5 (not the mode's work): %d commands decided, of them %d "
                  "safe but refused; %.1f cells visited, %.1f us per step\n",
                  c.paper_compared, c.paper_refused_safe, f5_visited / steps, f5_us / steps);
  }
  const CameraMotion &m = t.motion, &r = t.motion_before_smoothing;
  if (t.smoothed) {
    // The change as a percentage of the raw cost, or as a difference when the raw cost is 0
    // (a raw cost of 0 raised to 0.34 is not "+0.0 %").
    char change[64];
    if (t.camera_before_smoothing.cost.total > 0)
      std::snprintf(change, sizeof change, "%+.1f %%", 100 * (cam.cost.total / t.camera_before_smoothing.cost.total - 1));
    else
      std::snprintf(change, sizeof change, "%+.2f", cam.cost.total - t.camera_before_smoothing.cost.total);
    std::printf("  smoothing    %d rounds in %.3f s, %d step%s held at the plan, %d pulled towards it; cost %.1f (raw %.1f, %s)\n",
                t.smoothing.rounds, t.smoothing.seconds, t.smoothing.pinned_steps, t.smoothing.pinned_steps == 1 ? "" : "s",
                t.smoothing.pulled_steps, cam.cost.total, t.camera_before_smoothing.cost.total, change);
    std::printf("  motion       acceleration %.2f m/s^2 RMS, %.2f max (raw %.2f, %.2f); jerk %.1f m/s^3 max (raw %.1f);\n"
                "               %d direction reversals (raw %d); yaw %.0f deg/s, %.0f deg/s^2 max (raw %.0f, %.0f)\n",
                m.accel_rms_mps2, m.accel_max_mps2, r.accel_rms_mps2, r.accel_max_mps2, m.jerk_max_mps3, r.jerk_max_mps3,
                m.reversals, r.reversals, m.yaw_rate_max_dps, m.yaw_accel_max_dps2, r.yaw_rate_max_dps, r.yaw_accel_max_dps2);
  } else {
    std::printf("  motion       not smoothed%s%s: acceleration %.2f m/s^2 RMS, %.2f max; jerk %.1f m/s^3 max; %d direction "
                "reversals; yaw %.0f deg/s, %.0f deg/s^2 max\n",
                t.smoothing.message.empty() ? "" : " (", t.smoothing.message.empty() ? "" : (t.smoothing.message + ")").c_str(),
                m.accel_rms_mps2, m.accel_max_mps2, m.jerk_max_mps3, m.reversals, m.yaw_rate_max_dps, m.yaw_accel_max_dps2);
  }
  char smoothing_s[48] = "";
  if (t.smoothed) std::snprintf(smoothing_s, sizeof smoothing_s, ", smoothing %.3f s", t.smoothing.seconds);
  const StageTimes& st = t.stage_times;
  std::printf("  times        load %.3f s, layout %.3f s, guide %.3f s, camera %.3f s%s\n", st.seconds("load"),
              st.seconds("layout"), st.seconds("guide"), st.seconds("camera"), smoothing_s);
  std::printf("  files        guide.csv camera.csv tour.wrl tour.x3d camera_keyframes.json report.json map.svg map.png\n"
              "               walk/sight .pgm .yaml layout.json obstacles.json%s\n",
              t.online_mode.empty() ? (t.smoothed ? "\n               camera_raw.csv" : "")
                                    : (t.smoothed ? "\n               camera_planned.csv online.csv camera_raw.csv"
                                                  : "\n               camera_planned.csv online.csv"));
  if (!t.map_tiles.empty()) {
    std::string names;
    for (const std::string& n : t.map_tiles) names += (names.empty() ? "" : " ") + n;
    std::printf("  map tiles    map_tiles/<tile>.png along the route (outlined on map.png): %s\n", names.c_str());
  }
  for (const std::string& w : plan.warnings) std::printf("  %s: warning: %s\n", t.tour_path.c_str(), w.c_str());
  for (const Diagnostic& d : t.diag.warnings()) std::printf("  %s\n", formatDiagnostic(d).c_str());
}

}  // namespace tourgen::cli
