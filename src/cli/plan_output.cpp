// The command line's side of the pipeline (see plan_output.h).
#include "plan_output.h"

#include <algorithm>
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
  if (const std::string bad = planHeightsError(t); !bad.empty()) {  // a planner's bug: no file, exit 1
    t.diag.error(out, 0, "internal error: cannot write the plan's files (" + bad + ")");
    printError(t.diag, "");
    return kExitInternal;
  }
  if (!writePlanFiles(t, folder.path(), out)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  report = planReport(t);
  return kExitOk;
}

void printPlanSummary(const PlanSummary& s, const std::string& out) {
  const PlanSummary::Guide& g = s.guide;
  const PlanSummary::Camera& cam = s.camera;
  std::printf("%s -> %s/\n", s.tour_path.c_str(), out.c_str());
  std::printf("  guide        %.1f m in %.1f s through %zu stops, min clearance %.3f m (radius %.2f m), %d pivot%s\n",
              g.length_m, g.duration_s, g.stops, g.min_clearance_m, g.radius_m, g.pivots, g.pivots == 1 ? "" : "s");
  for (const std::string& w : g.waits) std::printf("  guide        %s\n", w.c_str());
  std::printf("  camera       %s: %zu steps, %zu cells visited, cost %.1f, %d occluded steps, %d speed violations\n",
              cam.planner.c_str(), cam.steps, cam.cells_visited, cam.cost, cam.occluded_steps, cam.vmax_violations);
  for (const PlanSummary::Box& b : s.boxes)
    std::printf("  box appears  %s at %.1f s (step %d)%s; the guide and camera re-planned\n", b.label.c_str(), b.at_s, b.step,
                b.blocks_sight ? ", blocking sight" : ", below the sight band");
  if (!s.boxes.empty())
    std::printf("  re-planning  guide %.1f ms, camera %.1f ms\n", 1e3 * s.replan_guide_s, 1e3 * s.replan_camera_s);
  if (cam.receding) {
    const PlanSummary::Receding& rs = s.receding;
    std::printf("  receding     window %s, guide in view %.1f %% of steps, longest occlusion %.1f s, %d steps without a "
                "legal start; per step %.1f us mean, %.1f us p99, %.1f us max\n",
                rs.window == 0 ? "whole" : std::to_string(rs.window).c_str(),
                cam.steps == 0 ? 0.0 : 100.0 * (1.0 - double(cam.occluded_steps) / cam.steps),
                rs.longest_occlusion_steps * rs.dt_s, rs.fallback_steps, rs.step_mean_us, rs.step_p99_us, rs.step_max_us);
  }
  const PlanSummary::Online& on = s.online;
  if (!on.mode.empty()) {
    const OnlineCounts& c = on.counts;
    const double steps = std::max<double>(1, on.rows);
    std::printf("  online       %s (%s): %zu pushes over %zu steps, %d accepted, refused %d no way back, %d collision, "
                "%d speed, %d out of range; %.1f cells visited, %.1f us per step\n",
                on.mode.c_str(), on.source.c_str(), on.pushes, on.rows, c.accepted - c.zero, c.no_return, c.collision,
                c.speed, c.out_of_range, on.visited / steps, on.micros / steps);
    if (on.mode == "viability")
      std::printf("               the comparison with Figure 5 (not the mode's work): %d commands decided, of them %d "
                  "safe but refused; %.1f cells visited, %.1f us per step\n",
                  c.paper_compared, c.paper_refused_safe, on.compared_visited / steps, on.compared_micros / steps);
  }
  const PlanSummary::Smoothing& sm = s.smoothing;
  const CameraMotion &m = sm.motion, &r = sm.motion_raw;
  if (sm.on) {
    // The change as a percentage of the raw cost, or as a difference when the raw cost is 0
    // (a raw cost of 0 raised to 0.34 is not "+0.0 %").
    char change[64];
    if (sm.raw_cost > 0)
      std::snprintf(change, sizeof change, "%+.1f %%", 100 * (cam.cost / sm.raw_cost - 1));
    else
      std::snprintf(change, sizeof change, "%+.2f", cam.cost - sm.raw_cost);
    std::printf("  smoothing    %d rounds in %.3f s, %d step%s held at the plan, %d pulled towards it; cost %.1f (raw %.1f, %s)\n",
                sm.rounds, sm.seconds, sm.pinned_steps, sm.pinned_steps == 1 ? "" : "s", sm.pulled_steps, cam.cost,
                sm.raw_cost, change);
    std::printf("  motion       acceleration %.2f m/s^2 RMS, %.2f max (raw %.2f, %.2f); jerk %.1f m/s^3 max (raw %.1f);\n"
                "               %d direction reversals (raw %d); yaw %.0f deg/s, %.0f deg/s^2 max (raw %.0f, %.0f)\n",
                m.accel_rms_mps2, m.accel_max_mps2, r.accel_rms_mps2, r.accel_max_mps2, m.jerk_max_mps3, r.jerk_max_mps3,
                m.reversals, r.reversals, m.yaw_rate_max_dps, m.yaw_accel_max_dps2, r.yaw_rate_max_dps, r.yaw_accel_max_dps2);
  } else {
    std::printf("  motion       not smoothed%s%s: acceleration %.2f m/s^2 RMS, %.2f max; jerk %.1f m/s^3 max; %d direction "
                "reversals; yaw %.0f deg/s, %.0f deg/s^2 max\n",
                sm.message.empty() ? "" : " (", sm.message.empty() ? "" : (sm.message + ")").c_str(), m.accel_rms_mps2,
                m.accel_max_mps2, m.jerk_max_mps3, m.reversals, m.yaw_rate_max_dps, m.yaw_accel_max_dps2);
  }
  char smoothing_s[48] = "";
  if (sm.on) std::snprintf(smoothing_s, sizeof smoothing_s, ", smoothing %.3f s", sm.seconds);
  std::printf("  times        load %.3f s, layout %.3f s, guide %.3f s, camera %.3f s%s\n", s.load_s, s.layout_s,
              g.plan_s, cam.plan_s, smoothing_s);
  std::printf("  files        guide.csv camera.csv tour.wrl tour.x3d camera_keyframes.json report.json map.svg map.png\n"
              "               walk/sight .pgm .yaml layout.json obstacles.json%s\n",
              on.mode.empty() ? (sm.on ? "\n               camera_raw.csv" : "")
                              : (sm.on ? "\n               camera_planned.csv online.csv camera_raw.csv"
                                       : "\n               camera_planned.csv online.csv"));
  if (!s.map_tiles.empty()) {
    std::string names;
    for (const std::string& n : s.map_tiles) names += (names.empty() ? "" : " ") + n;
    std::printf("  map tiles    map_tiles/<tile>.png along the route (outlined on map.png): %s\n", names.c_str());
  }
  for (const std::string& w : g.warnings) std::printf("  %s: warning: %s\n", s.tour_path.c_str(), w.c_str());
  for (const Diagnostic& d : s.warnings) std::printf("  %s\n", formatDiagnostic(d).c_str());
}

}  // namespace tourgen::cli
