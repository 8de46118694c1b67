// What a front end shows of a plan (see plan_summary.h).
#include "tourgen/pipeline/plan_summary.h"

#include "tourgen/observer/receding.h"

namespace tourgen {

PlanSummary planSummary(const PlannedTour& t) {
  PlanSummary s;
  s.tour_path = t.tour_path;
  const GuidePlan& w = t.walk;
  s.guide = {w.length_m, w.duration_s, w.min_clearance_m, t.gp.radius_m, w.stops.size(), w.pivots, w.plan_s, w.warnings, {}};
  for (const GuideWait& gw : w.waits) {
    char buf[200];
    if (gw.duration_s > 0)
      std::snprintf(buf, sizeof buf, "waited %.1f s for %s at (%.2f, %.2f) from t = %.1f s", gw.duration_s, gw.reason.c_str(),
                    gw.u_m, -gw.v_m, gw.t_s);
    else  // slowing down to a stop there was enough
      std::snprintf(buf, sizeof buf, "stopped for %s at (%.2f, %.2f) at t = %.1f s", gw.reason.c_str(), gw.u_m, -gw.v_m, gw.t_s);
    s.guide.waits.push_back(buf);
  }
  const CameraPlan& c = t.camera_as_executed;
  s.camera.planner = t.planner;
  s.camera.receding = c.kind == PlannerKind::Receding;
  s.camera.steps = c.steps.size(), s.camera.cells_visited = c.cells_visited;
  s.camera.cost = c.cost.total;
  s.camera.occluded_steps = c.occluded_steps, s.camera.vmax_violations = c.vmax_violations;
  s.camera.plan_s = c.plan_s;
  for (const PlannedTour::AppearingBox& b : t.edits) s.boxes.push_back({b.label, b.at_s, b.step, b.blocks_sight});
  if (s.camera.receding) {
    const StepTimes st = summarizeStepTimes(t.receding.step_us);
    s.receding = {t.tour->camera.window, t.receding.longest_occlusion_steps, t.receding.fallback_steps, t.op.dt_s,
                  st.mean_us, st.p99_us, st.max_us};
  }
  PlanSummary::Online& on = s.online;
  on.mode = t.online_mode, on.source = t.online_source, on.counts = t.online_counts;
  on.rows = t.online_rows.size();
  for (const PlannedTour::OnlineRow& r : t.online_rows) {
    on.pushes += r.dl_m != 0 || r.dalpha_deg != 0 || r.dh_m != 0, on.visited += r.visited, on.micros += r.micros;
    on.compared_visited += r.compared_visited, on.compared_micros += r.compared_micros;
  }
  PlanSummary::Smoothing& sm = s.smoothing;
  sm.on = t.smoothed;
  sm.rounds = t.smoothing.rounds, sm.pinned_steps = t.smoothing.pinned_steps, sm.pulled_steps = t.smoothing.pulled_steps;
  sm.seconds = t.smoothing.seconds, sm.message = t.smoothing.message;
  sm.raw_cost = t.camera_before_smoothing.cost.total;
  sm.motion = t.motion, sm.motion_raw = t.motion_before_smoothing;
  const StageTimes& st = t.stage_times;
  s.load_s = st.seconds("load"), s.layout_s = st.seconds("layout"), s.distance_map_s = st.seconds("distance_map");
  s.replan_guide_s = st.seconds("replan_guide"), s.replan_camera_s = st.seconds("replan_camera");
  s.map_tiles = t.map_tiles;
  s.warnings = t.diag.warnings();
  return s;
}

}  // namespace tourgen
