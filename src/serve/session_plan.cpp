// A session's tour, its edits, its plans and its map, said to the page (session_impl.h).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "session_impl.h"
#include "tourgen/pipeline/plan_summary.h"

namespace tourgen::serve {
namespace {

/// The part of the edited tour a diagnostic's line names (LiveTour's lines), as the page
/// calls it: "start", "stops", "stops[k]", "preferences[k]"; "" for any other line.
std::string fieldOfLine(int line) {
  if (line == LiveTour::kStartLine) return "start";
  if (line == LiveTour::kStopsLine) return "stops";  // the stops as a whole (checkTourWork's estimate)
  if (line >= LiveTour::kStopLine0 && line < LiveTour::kStopLine0 + static_cast<int>(kMaxStops))
    return "stops[" + std::to_string(line - LiveTour::kStopLine0) + "]";
  if (line >= LiveTour::kPreferenceLine0 && line < LiveTour::kPreferenceLine0 + static_cast<int>(kMaxPreferences))
    return "preferences[" + std::to_string(line - LiveTour::kPreferenceLine0) + "]";
  return "";
}

/// An edit message as the live tour takes it.
TourEdit tourEditOf(const ClientMessage& m) {
  TourEdit e;
  e.stops = m.stops, e.start = m.start, e.preferences = m.preferences;
  e.planner = m.planner, e.online = m.online;
  return e;
}

/// Why an edit's preference windows do not fit the tour's camera heights ("" when they do),
/// and the field: h0 and a fifth weight need camera.height levels, h0 lies within them.
std::string preferenceHeightsRefusal(const ClientMessage& m, const CameraSpec& c, std::string& field) {
  if (!m.preferences) return "";
  for (std::size_t k = 0; k < m.preferences->size(); ++k) {
    const PreferenceEdit& p = (*m.preferences)[k];
    const std::string w = "preferences[" + std::to_string(k) + "]";
    if (!c.height_levels && (p.h0_m || p.w5)) {
      field = w + (p.h0_m ? ".h0" : ".w[4]");
      return field + " needs camera height levels (camera.height {min, max, step}); this tour has one height";
    }
    if (p.h0_m && (*p.h0_m < c.height_min_m - 1e-9 || *p.h0_m > c.height_max_m + 1e-9)) {
      field = w + ".h0";
      char range[96];
      std::snprintf(range, sizeof range, " must lie within the camera's height levels, %g .. %g m (got %g)", c.height_min_m,
                    c.height_max_m, *p.h0_m);
      return field + range;
    }
  }
  return "";
}

/// The plan's report as the page shows it (from its PlanSummary).
Json reportJson(const PlanSummary& s, double seconds) {
  Json warnings = Json::array();
  for (const Diagnostic& d : s.warnings) warnings.push_back(d.message);
  return {{"guide", {{"length_m", s.guide.length_m}, {"duration_s", s.guide.duration_s}, {"stops", s.guide.stops}}},
          {"camera", {{"planner", s.camera.planner},
                      {"steps", s.camera.steps},
                      {"cells_visited", s.camera.cells_visited},
                      {"cost", s.camera.cost},
                      {"occluded_steps", s.camera.occluded_steps},
                      {"smoothed", s.smoothing.on}}},
          {"seconds", {{"total", seconds}, {"load", s.load_s}, {"layout", s.layout_s}, {"distance_map", s.distance_map_s},
                       {"guide", s.guide.plan_s}, {"camera", s.camera.plan_s},
                       {"smoothing", s.smoothing.on ? s.smoothing.seconds : 0.0}}},
          {"warnings", warnings}};
}

}  // namespace

Json Session::Impl::tourJson() const {
  const Tour& tour = live.tour();
  Json stops = Json::array();
  for (const TourStop& s : tour.guide.stops)
    stops.push_back({{"x", s.x_m}, {"z", s.z_m}, {"dwell", s.dwell_s}, {"label", s.label}});
  Json prefs = Json::array();
  for (const PreferenceWindow& w : tour.preferences) {
    Json p = {{"from", w.from_s}, {"to", w.to_s}, {"l0", w.l0_m}, {"alpha0", w.alpha0_deg}, {"w", {w.w[0], w.w[1], w.w[2], w.w[3]}}};
    if (tour.camera.height_levels) {  // the page sends them back unchanged
      p["h0"] = w.h0_m;
      p["w"].push_back(w.w5);
    }
    prefs.push_back(std::move(p));
  }
  // camera.height levels: {min, max, step, neutral} [m], null for one height.
  Json levels = nullptr;
  const CameraSpec& c = tour.camera;
  if (c.height_levels)
    levels = {{"min", c.height_min_m}, {"max", c.height_max_m}, {"step", c.height_step_m}, {"neutral", c.height_neutral_m}};
  return {{"name", tour.name},
          {"file", tour.file},
          {"stops", stops},
          {"start", {{"x", tour.guide.start_x_m}, {"z", tour.guide.start_z_m}, {"heading", tour.guide.start_heading_deg}}},
          {"preferences", prefs},
          {"planner", tour.planner},
          {"online", live.onlineMode()},
          {"camera", {{"l_min", tour.camera.l_min_m}, {"l_max", tour.camera.l_max_m}, {"l_neutral", tour.camera.l_neutral_m},
                      {"angle_range", tour.camera.angle_range_deg}, {"height", c.height_m}, {"height_levels", levels}}},
          {"fps", tour.render.fps}};
}

void Session::Impl::edit(const ClientMessage& m) {
  std::string field;
  if (const std::string why = preferenceHeightsRefusal(m, live.tour().camera, field); !why.empty()) return sendError(why, field);
  live.edit(tourEditOf(m));
  stopPlaying();
  send({{"type", "edited"}, {"tour", tourJson()}});
}

void Session::Impl::planNow() {
  stopPlaying();
  stopSteering();
  const auto t0 = Clock::now();
  std::string why;
  const std::optional<PipelineStatus> status = live.plan(why);
  if (!status) return sendError(why);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  t_s = 0, last_frame = -1;
  if (!live.planned()) {
    const Diagnostic* e = live.plan().diag.firstError();
    send({{"type", "plan_error"},
          {"status", *status == PipelineStatus::Infeasible ? "infeasible" : *status == PipelineStatus::BadInput ? "bad input" : "internal"},
          {"message", e ? e->message : "the plan failed"},
          {"field", e ? fieldOfLine(e->line) : ""},
          {"seconds", seconds}});
    return;
  }
  sendPlanned(seconds);
}

void Session::Impl::sendPlanned(double seconds) {
  const PlannedTour& plan = live.plan();
  const GuidePlan& w = plan.walk;
  const std::vector<CameraStep>& cam = plan.camera_as_executed.steps;
  const std::size_t n = w.samples.size();
  const std::size_t stride = std::max<std::size_t>(1, n / 4000);  // at most ~4,000 points a path
  Json guide = Json::array(), camera = Json::array(), sight = Json::array();
  for (std::size_t k = 0; k < n; k += stride) {
    guide.push_back(xz(w.samples[k].u_m, w.samples[k].v_m));
    if (k < cam.size()) camera.push_back(xz(cam[k].u_m, cam[k].v_m));
  }
  // Lines of sight every two seconds.
  const std::size_t every = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(2.0 / plan.op.dt_s)));
  for (std::size_t k = 0; k < n && k < cam.size(); k += every)
    sight.push_back({xz(cam[k].u_m, cam[k].v_m), xz(w.samples[k].u_m, w.samples[k].v_m)});
  Json stops = Json::array();
  for (std::size_t s = 0; s < w.stops.size(); ++s)
    stops.push_back({{"label", w.stops[s].label},
                     {"at", xz(w.stops[s].u_m, w.stops[s].v_m)},
                     {"arrival", s < w.arrival_s.size() ? w.arrival_s[s] : -1.0},
                     {"departure", s < w.departure_s.size() ? w.departure_s[s] : -1.0}});
  send({{"type", "planned"},
        {"guide", guide},
        {"camera", camera},
        {"sight", sight},
        {"stops", stops},
        {"dt", plan.op.dt_s * static_cast<double>(stride)},
        {"duration", live.duration_s()},
        {"frames", live.frames()},
        {"report", reportJson(planSummary(plan), seconds)}});
  if (map_name.empty()) sendMap();
}

void Session::Impl::sendMap() {
  LiveTour::Map map;
  std::string why;
  if (!live.map(map, why)) return sendError(why);
  map_name = "map-" + std::to_string(id) + ".svg";
  ctx.files->putBytes(map_name, std::move(map.svg), "image/svg+xml");
  send({{"type", "map"},
        {"url", "/files/" + map_name},
        {"view", {{"scale", map.scale_px_per_m}, {"left", map.left_px}, {"top", map.top_px}, {"u0", map.u0_m}, {"v_top", map.v_top_m},
                  {"width", map.width_px}, {"height", map.height_px}}}});
}

}  // namespace tourgen::serve
