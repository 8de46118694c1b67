// The first half of planning: the model loaded and sliced, the guide's walk planned through
// the stops, then detoured, perturbed or replaced by a recorded one (see pipeline.h).
#include <cmath>
#include <cstdio>

#include "map_point_text.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/stage_timer.h"
#include "tourgen/base/units.h"
#include "tourgen/guide/perturb.h"
#include "tourgen/pipeline/guide_waits.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/plan_csv.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/pipeline/world_edits.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

/// The walk layout's extent as its cells hold it, for "lies outside the model" messages.
struct MapExtent {
  explicit MapExtent(const OccupancyGrid& grid)
      : g(grid),
        // Printed with %g (not rounded to 0.1 m, which made a bound of -0.04 read "-0.0"
        // beside a point at z = 0 it does not hold); + 0.0 turns a negative zero into 0.
        x0(g.origin_u_m + 0.0),
        x1(g.origin_u_m + g.width * g.cell_m + 0.0),
        z0(-(g.origin_v_m + g.height * g.cell_m) + 0.0),
        z1(-g.origin_v_m + 0.0) {}

  bool outside(double x_m, double z_m) const { return !g.inside(g.cellU(mapU(x_m)), g.cellV(mapV(z_m))); }

  /// "`what` (x, z) lies outside the model (x .. , z ..)".
  std::string outsideMessage(const std::string& what, double x_m, double z_m) const {
    char buf[1024];
    std::snprintf(buf, sizeof buf, "%s (%g, %g) lies outside the model (x %g .. %g, z %g .. %g)", what.c_str(), x_m, z_m,
                  x0, x1, z0, z1);
    return buf;
  }

  const OccupancyGrid& g;
  double x0, x1, z0, z1;
};

/// The one message for a walk that could not be planned, and its tour line.
std::string guideFailure(const Tour* tour, const std::vector<GuideStop>& stops, const GuideParams& gp,
                         const GuidePlan& plan, int& line) {
  const int k = plan.failed_stop;
  line = k >= 0 ? tour->guide.stops[k].line : tour->guide.start_line;
  const std::string who = k >= 0 ? "stop " + std::to_string(k + 1) + " " + quoteUserText(stops[k].label) + " at " +
                                       xzText(stops[k].u_m, stops[k].v_m)
                                 : std::string("the guide's start");
  std::string msg;
  char radius_buf[32];
  std::snprintf(radius_buf, sizeof radius_buf, "%.2f", gp.radius_m);
  const std::string radius = radius_buf;
  if (plan.status == GuideStatus::StopInObstacle)
    msg = who + " lies inside an obstacle; the nearest free point is " +
          xzText(plan.nearest_free_u_m, plan.nearest_free_v_m);
  else if (plan.status == GuideStatus::StartTooNarrow)
    msg = who + " is free, but in a passage too narrow for the guide (radius " + radius + " m) to walk out of; move the start to a roomier point, such as " +
          xzText(plan.nearest_free_u_m, plan.nearest_free_v_m) + ", or make guide.radius smaller";
  else if (plan.status == GuideStatus::NoRoom)
    msg = "no point of the walk layout has room for the guide (radius " + radius + " m): make guide.radius smaller, or check layout.walk_band and layout.floor";
  else if (plan.status == GuideStatus::StopUnreachable)
    msg = who + " cannot be reached from the start (it is in another free area, or the way is narrower than the "
                "guide); the nearest reachable point is " + xzText(plan.nearest_free_u_m, plan.nearest_free_v_m);
  else
    msg = "no path for the guide to " + who;
  return msg;
}

/// The model's animation: drawn at each frame's time; its moving parts planned around by the
/// area they sweep (sweepModelParts), whose rest grids are kept here. Said once per load, with
/// what the 3D sight model of camera height levels does not see.
void keepRestGrids(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const AnimationSet& a = t.scene->animation;
  t.rest_walk_grid.reset(), t.rest_sight_grid.reset();
  t.walk_sweep = {}, t.sight_sweep = {}, t.sweep_t0_s = t.sweep_t1_s = 0;
  t.swept_walk_grid.reset(), t.swept_sight_grid.reset();
  if (a.empty()) return;
  std::size_t moving = 0;
  for (const int n : a.object_node) moving += n >= 0;
  if (moving > 0) t.rest_walk_grid = t.layout->walk_grid, t.rest_sight_grid = t.layout->sight_grid;
  t.diag.warning(tour.model, 0,
                 "the model's animation (" + std::to_string(a.clocks.size()) + " clocks, " + std::to_string(moving) +
                     " moving objects) is drawn at each frame's world time; the plans keep clear of the area its moving "
                     "parts sweep over the tour" +
                     (tour.camera.height_levels ? " in the 2D layouts (camera.height's 3D sight model has them at rest)"
                                                : ""));
}

/// A model with moving parts: the area they sweep over world times [offset, offset +
/// duration_s + a time step] blocked in the layout's walk and sight grids, on top of the rest
/// grids (moving_occupancy.h), or the last sweep's grids when the window is the same (the
/// distance map's key holds the window). BadInput when a sweep refuses.
PipelineStatus sweepModelParts(PlannedTour& t, double duration_s) {
  if (!t.rest_walk_grid) return PipelineStatus::Ok;
  const Tour& tour = *t.tour;
  const double t0 = tour.world.time_offset_s, t1 = t0 + duration_s + tour.time_step_s;
  const ScopedStageTimer timer(t.stage_times, "layout");  // the layouts of this tour's time
  Layout& L = *t.layout;
  if (t.swept_walk_grid && t.sweep_t0_s == t0 && t.sweep_t1_s == t1) {
    L.walk_grid = *t.swept_walk_grid, L.sight_grid = *t.swept_sight_grid;
    return PipelineStatus::Ok;
  }
  OccupancyGrid walk = *t.rest_walk_grid, sight = *t.rest_sight_grid;
  t.walk_sweep = sweepMovingParts(*t.scene, t0, t1, L.floor_y_m + L.walk.lo_m, L.floor_y_m + L.walk.hi_m, walk);
  if (t.walk_sweep.ok)
    t.sight_sweep = sweepMovingParts(*t.scene, t0, t1, L.floor_y_m + L.sight.lo_m, L.floor_y_m + L.sight.hi_m, sight);
  const SweepResult& bad = t.walk_sweep.ok ? t.sight_sweep : t.walk_sweep;
  if (!bad.ok) {
    t.diag.error(tour.model, 0, "its moving parts cannot be planned around: " + bad.message);
    return PipelineStatus::BadInput;
  }
  L.walk_grid = walk, L.sight_grid = sight;
  t.swept_walk_grid = std::move(walk), t.swept_sight_grid = std::move(sight);
  t.sweep_t0_s = t0, t.sweep_t1_s = t1;
  return PipelineStatus::Ok;
}

/// world.movers whose path's centre line crosses an obstacle of the model's walk layout (at
/// rest): said once each, at its line, with the first such point (a path through a wall is the
/// tour's to mend; it is drawn and planned as given). Checked every cell along the path: at most
/// 5 km / the cell a mover.
void warnMoversThroughObstacles(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const OccupancyGrid& g = t.rest_walk_grid ? *t.rest_walk_grid : t.layout->walk_grid;
  for (const MoverSpec& m : tour.world.movers) {
    const std::size_t n = m.path_xz_m.size();
    for (std::size_t i = 0; i + 1 < n + (m.loop ? 1 : 0); ++i) {
      const auto [x0, z0] = m.path_xz_m[i];
      const auto [x1, z1] = m.path_xz_m[(i + 1) % n];
      const int steps = std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, z1 - z0) / g.cell_m)));
      int hit = -1;
      for (int s = 0; s <= steps && hit < 0; ++s) {
        const double f = static_cast<double>(s) / steps;
        const int ci = g.cellU(mapU(x0 + f * (x1 - x0))), cj = g.cellV(mapV(z0 + f * (z1 - z0)));
        if (g.inside(ci, cj) && g.isBlocked(ci, cj)) hit = s;
      }
      if (hit < 0) continue;
      const double f = static_cast<double>(hit) / steps;
      char buf[300];
      std::snprintf(buf, sizeof buf,
                    "world.movers %s: its path runs into an obstacle of the model at (%.2f, %.2f); it is drawn and "
                    "planned round as given: move the path if the model has no way there",
                    quoteUserText(m.label).c_str(), x0 + f * (x1 - x0), z0 + f * (z1 - z0));
      t.diag.warning(tour.file, m.line, buf);
      break;
    }
  }
}

/// world.movers: the planned walk gains the waits that keep every mover clear of the guide
/// (guide_waits.h); Infeasible at the mover's line when none do.
PipelineStatus waitForMovers(PlannedTour& t) {
  const Tour& tour = *t.tour;
  if (tour.world.movers.empty()) return PipelineStatus::Ok;
  const WaitOutcome w = planMoverWaits(t.walk, t.gp, tour.world.movers, tour.world.time_offset_s);
  if (w.too_much_work) {
    t.diag.error(tour.file, tour.world.line, w.message);
    return PipelineStatus::BadInput;
  }
  if (!w.ok) {
    t.diag.error(tour.file, tour.world.movers[static_cast<std::size_t>(w.conflict.mover)].line, w.message);
    return PipelineStatus::Infeasible;
  }
  return PipelineStatus::Ok;
}

/// Loads and slices the tour's model into t.scene and t.layout (stages "load" and
/// "layout"), or keeps them when the tour asks for the world they were made from.
PipelineStatus loadWorld(PlannedTour& t) {
  const Tour& tour = *t.tour;
  Diagnostics& diag = t.diag;
  const std::string world = worldKeyOf(tour);
  if (t.scene && t.layout && world == t.world_key) return PipelineStatus::Ok;
  t.world_key.clear(), t.dm_key.clear(), t.dm.reset();
  {
    const ScopedStageTimer timer(t.stage_times, "load");
    t.scene = loadScene(tour.model, loadOptionsOf(tour), diag);
  }
  if (!t.scene) {
    if (!diag.hasErrors()) diag.error(tour.model, 0, "the model could not be loaded");
    return PipelineStatus::BadInput;
  }
  {
    const ScopedStageTimer timer(t.stage_times, "layout");
    t.layout = buildLayout(*t.scene, layoutOptionsOf(tour), diag);
  }
  if (!t.layout) {
    if (!diag.hasErrors()) diag.error(tour.model, 0, "the model could not be sliced");
    return PipelineStatus::BadInput;
  }
  t.world_key = world;
  keepRestGrids(t);
  return PipelineStatus::Ok;
}

/// The guide's start and stops inside the model: BadInput at the first that is not, at its line.
PipelineStatus checkPositions(const Tour& tour, const MapExtent& map, Diagnostics& diag) {
  if (map.outside(tour.guide.start_x_m, tour.guide.start_z_m)) {
    diag.error(tour.file, tour.guide.start_line,
               map.outsideMessage("guide.start.position", tour.guide.start_x_m, tour.guide.start_z_m));
    return PipelineStatus::BadInput;
  }
  for (std::size_t k = 0; k < tour.guide.stops.size(); ++k) {
    const TourStop& s = tour.guide.stops[k];
    if (map.outside(s.x_m, s.z_m)) {
      diag.error(tour.file, s.line, map.outsideMessage("guide.stops[" + std::to_string(k) + "].position", s.x_m, s.z_m));
      return PipelineStatus::BadInput;
    }
  }
  return PipelineStatus::Ok;
}

/// The walk from the tour's start through `stops` on the walk layout.
GuidePlan walkThrough(const PlannedTour& t, const std::vector<GuideStop>& stops) {
  const Tour& tour = *t.tour;
  // The start heading: degrees in the map frame.
  return planGuide(t.layout->walk_grid, t.gp, mapU(tour.guide.start_x_m), mapV(tour.guide.start_z_m),
                   radians(tour.guide.start_heading_deg), stops);
}

/// t.walk through the tour's stops. A walk too long or of zero length is BadInput, a stop
/// the guide cannot reach Infeasible.
PipelineStatus planStops(PlannedTour& t, const std::vector<GuideStop>& stops) {
  const Tour& tour = *t.tour;
  Diagnostics& diag = t.diag;
  t.walk = walkThrough(t, stops);
  const GuidePlan& plan = t.walk;
  if (plan.status == GuideStatus::TooLong) {
    diag.error(tour.file, tour.time_step_line, "time_step: " + plan.too_long + "; make time_step larger, or the dwells shorter");
    return PipelineStatus::BadInput;
  }
  if (plan.status != GuideStatus::Ok) {
    int line = 0;
    const std::string msg = guideFailure(&tour, stops, t.gp, plan, line);
    diag.error(tour.file, line, msg);
    return PipelineStatus::Infeasible;
  }
  // A tour of zero length (every stop at the start, no dwell) has nothing to film.
  if (plan.samples.size() < 2) {
    diag.error(tour.file, tour.guide.stops.empty() ? tour.guide.start_line : tour.guide.stops[0].line,
               "the tour has zero length: every stop is at the start and none dwells; move a stop or give it a dwell");
    return PipelineStatus::BadInput;
  }
  return PipelineStatus::Ok;
}

/// guide.perturb.detour: t.walk again via the detour's point, planned as one more stop.
PipelineStatus detourWalk(PlannedTour& t, const std::vector<GuideStop>& stops, const MapExtent& map) {
  const Tour& tour = *t.tour;
  const GuidePerturbSpec& q = tour.guide.perturb;
  if (map.outside(q.via_x_m, q.via_z_m)) {
    t.diag.error(tour.file, q.detour_line, map.outsideMessage("guide.perturb.detour.via", q.via_x_m, q.via_z_m));
    return PipelineStatus::BadInput;
  }
  std::vector<GuideStop> via = stops;
  via.insert(via.begin() + q.before_stop, GuideStop{mapU(q.via_x_m), mapV(q.via_z_m), 0.0, std::nullopt, "detour"});
  GuidePlan detoured = walkThrough(t, via);
  if (detoured.status != GuideStatus::Ok) {
    int line = 0;
    t.diag.error(tour.file, q.detour_line,
                 "guide.perturb.detour cannot be walked: " + guideFailure(&tour, via, t.gp, detoured, line) +
                     " (with the detour counted as a stop); move guide.perturb.detour.via");
    return PipelineStatus::Infeasible;
  }
  t.walk = std::move(detoured);
  return PipelineStatus::Ok;
}

/// The stops' times on a recorded walk: the first sample within the guide's radius of each
/// stop, in order, to the last such sample after it. The stops it does not reach are left
/// out, with a warning naming `file`.
void timeStops(GuidePlan& recorded, double radius_m, const std::string& file, Diagnostics& diag) {
  std::size_t from = 0;
  for (std::size_t s = 0; s < recorded.stops.size() && s < recorded.arrival_s.size(); ++s) {
    std::size_t k = from;
    while (k < recorded.samples.size() &&
           std::hypot(recorded.samples[k].u_m - recorded.stops[s].u_m, recorded.samples[k].v_m - recorded.stops[s].v_m) >
               radius_m)
      ++k;
    if (k == recorded.samples.size()) {
      recorded.arrival_s.resize(s), recorded.departure_s.resize(s);  // the stops not reached
      diag.warning(file, 0, "the recorded walk does not reach stop " + std::to_string(s + 1) + " (" +
                                recorded.stops[s].label + "); its viewpoint and dwell are left out");
      recorded.stops.resize(s);
      break;
    }
    recorded.arrival_s[s] = recorded.samples[k].t_s;
    std::size_t e = k;
    while (e + 1 < recorded.samples.size() &&
           std::hypot(recorded.samples[e + 1].u_m - recorded.stops[s].u_m, recorded.samples[e + 1].v_m - recorded.stops[s].v_m) <=
               radius_m)
      ++e;
    recorded.departure_s[s] = recorded.samples[e].t_s;
    from = e;
  }
}

/// --guide FILE.csv: the recorded walk replaces t.walk (its stops kept, timed on the
/// recording). BadInput for a file that cannot be read, is too long to plan on, or leaves
/// the model.
PipelineStatus recordedWalk(PlannedTour& t, const MapExtent& map) {
  Diagnostics& diag = t.diag;
  GuidePlan recorded = t.walk;  // the planned stops, times replaced by the file's
  if (!readGuideCsv(t.recorded_guide, t.tour->time_step_s, recorded, diag)) return PipelineStatus::BadInput;
  std::string why;  // bounded work downstream, as a planned walk's (guide.h)
  const double steps = static_cast<double>(recorded.samples.size());
  if (!(steps <= kMaxGuideSteps) || !fitsMemoryBudget(steps * kBytesPerStep, why)) {
    diag.error(t.recorded_guide, 0, "holds " + std::to_string(recorded.samples.size()) + " steps; planning on them " +
                                        (why.empty() ? "is more than a plan takes" : why));
    return PipelineStatus::BadInput;
  }
  for (std::size_t k = 0; k < recorded.samples.size(); ++k) {
    const GuideSample& s = recorded.samples[k];
    if (!map.g.inside(map.g.cellU(s.u_m), map.g.cellV(s.v_m))) {
      diag.error(t.recorded_guide, static_cast<int>(k) + 2, map.outsideMessage("the guide at", s.u_m, -s.v_m));
      return PipelineStatus::BadInput;
    }
  }
  timeStops(recorded, t.gp.radius_m, t.recorded_guide, diag);
  t.walk = std::move(recorded);
  return PipelineStatus::Ok;
}

/// guide.perturb's seeded speed changes and pauses applied to t.walk (none: unchanged).
PipelineStatus perturbedWalk(PlannedTour& t) {
  const Tour& tour = *t.tour;
  const GuidePerturbSpec& q = tour.guide.perturb;
  GuidePerturbation perturbation;
  perturbation.seed = q.seed, perturbation.speed_change = q.speed, perturbation.change_every_s = q.every_s;
  perturbation.pauses = q.pauses, perturbation.pause_s = q.pause_s;
  if (!perturbation.any()) return PipelineStatus::Ok;
  t.walk = perturbWalk(t.walk, perturbation, tour.time_step_s);
  if (t.walk.status == GuideStatus::TooLong) {
    t.diag.error(tour.file, q.line, "guide.perturb: " + t.walk.too_long + "; make the pauses shorter or fewer");
    return PipelineStatus::BadInput;
  }
  return PipelineStatus::Ok;
}


/// The planned walk: through the stops, via guide.perturb's detour when it has one (planned as
/// one more stop), with its waits for world.movers.
PipelineStatus plannedWalk(PlannedTour& t, const std::vector<GuideStop>& stops, const MapExtent& map) {
  if (const PipelineStatus planned = planStops(t, stops); planned != PipelineStatus::Ok) return planned;
  if (t.tour->guide.perturb.detour)
    if (const PipelineStatus detoured = detourWalk(t, stops, map); detoured != PipelineStatus::Ok) return detoured;
  return waitForMovers(t);
}

}  // namespace

PipelineStatus planWalk(PlannedTour& t) {
  if (const PipelineStatus loaded = loadWorld(t); loaded != PipelineStatus::Ok) return loaded;
  const Tour& tour = *t.tour;
  const MapExtent map(t.layout->walk_grid);
  // Positions outside the model are tour errors (exit 2), at their line.
  if (const PipelineStatus inside = checkPositions(tour, map, t.diag); inside != PipelineStatus::Ok) return inside;
  const std::vector<GuideStop> stops = guideStopsOf(tour);
  t.gp = guideParamsOf(tour);
  warnMoversThroughObstacles(t);
  // The first walk on the layouts at rest, whatever an earlier plan swept (so that a plan
  // depends on its tour alone).
  if (t.rest_walk_grid) t.layout->walk_grid = *t.rest_walk_grid, t.layout->sight_grid = *t.rest_sight_grid;
  if (const PipelineStatus planned = plannedWalk(t, stops, map); planned != PipelineStatus::Ok) return planned;
  // A model with moving parts: planned again round the area they sweep over the walk's time
  // (which a detour round them may lengthen: the window grows until it holds the walk).
  if (t.rest_walk_grid) {
    double window_s = t.walk.duration_s;
    for (int round = 0;; ++round) {
      if (const PipelineStatus swept = sweepModelParts(t, window_s); swept != PipelineStatus::Ok) return swept;
      if (const PipelineStatus planned = plannedWalk(t, stops, map); planned != PipelineStatus::Ok) return planned;
      if (t.walk.duration_s <= window_s + 1e-9) break;
      if (round == 3) {
        t.diag.error(tour.model, 0, "internal error: the walk round the model's moving parts kept growing (" +
                                        std::to_string(t.walk.duration_s) + " s against a window of " +
                                        std::to_string(window_s) + " s)");
        return PipelineStatus::Internal;
      }
      window_s = std::max(t.walk.duration_s, 1.25 * window_s);
    }
  }
  const GuidePerturbSpec& q = tour.guide.perturb;
  if (!t.recorded_guide.empty()) {
    if (q.line) {
      t.diag.error(tour.file, q.line, "guide.perturb and --guide both give the guide's motion; use one of them");
      return PipelineStatus::BadInput;
    }
    if (const PipelineStatus recorded = recordedWalk(t, map); recorded != PipelineStatus::Ok) return recorded;
  } else if (const PipelineStatus perturbed = perturbedWalk(t); perturbed != PipelineStatus::Ok) {
    return perturbed;
  }
  t.stage_times.add("guide", t.walk.plan_s);  // the walk's search, as planGuide timed it
  // Obstacles that appear (online.edits): the guide re-plans round each from where it is.
  if (const PipelineStatus edited = applyWorldEdits(t); edited != PipelineStatus::Ok) return edited;
  if (!tour.world.movers.empty() && t.walk.sample_path_s_m.size() != t.walk.samples.size())
    t.diag.warning(tour.file, tour.world.line,
                   "the guide's waits for world.movers are planned on the planned walk; this walk (recorded, perturbed or "
                   "re-planned round online.edits) is not that walk, so report.json's movers say how close they came");
  t.target = targetOf(t.walk);
  t.op = observerParamsOf(tour);
  return PipelineStatus::Ok;
}

}  // namespace tourgen
