#pragma once
// The planning pipeline behind `tourgen plan`, `render`, `run` and `bench` (and the
// on-line executor and the interactive server to come): read the tour, load and slice
// the model, plan the guide's walk and the camera (paper §3–4), then write the plan's
// files. A library: it prints nothing and exits nothing; every problem is one error in
// the tour's Diagnostics and a status the caller turns into an exit status.
// Not thread-safe: loading a model uses Coin's and assimp's globals (scene/load.h).
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/base/stage_timer.h"
#include "tourgen/guide/guide.h"
#include "tourgen/layout/audit3d.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/moving_occupancy.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/executor.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/receding.h"
#include "tourgen/observer/smoothing.h"
#include "tourgen/pipeline/audit3d_plan.h"
#include "tourgen/pipeline/camera_movers.h"
#include "tourgen/scene/scene.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

/// How a pipeline step ended (as OMPL's planner status: one value, the details in the
/// diagnostics). The command line maps them to exit statuses 0, 2, 3 and 1.
enum class PipelineStatus {
  Ok,
  BadInput,    ///< a model, tour or layout problem the user can fix (one error names it)
  Infeasible,  ///< no plan exists (one error says where and when)
  Internal,    ///< a bug of ours (one error says what failed)
};

struct PipelineOptions {
  std::string planner;       ///< overrides the tour's when not empty
  bool distance_map = true;  ///< build the paper's distance map (the plan is the same without)
  bool embed_model = false;  ///< tour.wrl/x3d hold the model's triangles instead of an Inline
  /// The frame actually rendered, which bounds the view angle beta (0: the tour's render.size).
  int frame_width_px = 0, frame_height_px = 0;
  /// The frame rate rendered (0: the tour's render.fps): the smoother checks the camera at
  /// least at every frame between two steps.
  double frames_per_s = 0;
  /// A recorded drag (t,dl,dalpha rows) to execute on the plan (online_run.h); overrides
  /// the tour's online.commands.
  std::string commands_file;
  /// --guide FILE.csv: the guide's real motion (PlannedTour::recorded_guide).
  std::string guide_file;
  /// The camera planner's budgets (CameraRequest), 0 = none.
  std::size_t max_nodes = 0;
  double time_budget_s = 0;
  /// false (--no-smoothing): the planned steps as the planner gives them, whatever the
  /// tour's camera.smoothing says.
  bool smoothing = true;
};

/// Everything a planned tour holds. Not movable: the sight index refers to the layout.
struct PlannedTour {
  PlannedTour() = default;
  PlannedTour(const PlannedTour&) = delete;
  PlannedTour& operator=(const PlannedTour&) = delete;
  std::string tour_path;
  /// Files the run reads (the tour and its model, from readTour; callers add theirs, such
  /// as a commands file): no output folder may hold them.
  std::vector<std::string> inputs;
  Diagnostics diag;  ///< the warnings of every stage, and the one error when a step fails
  std::optional<Tour> tour;
  std::optional<Scene> scene;
  std::optional<Layout> layout;
  /// A model with moving parts: the layout's two grids as sliced (the parts at rest), kept so
  /// that each plan blocks the area the parts sweep over its own tour (moving_occupancy.h) on
  /// top of them in layout's grids; the sweeps' figures and their window (world time [s]).
  std::optional<OccupancyGrid> rest_walk_grid, rest_sight_grid;
  SweepResult walk_sweep, sight_sweep;
  double sweep_t0_s = 0, sweep_t1_s = 0;
  /// The last sweep's grids, kept for its window: a plan of the same tour again (the page)
  /// finds the same layouts without sweeping, and the distance map made for them (its key
  /// holds the window) stays valid.
  std::optional<OccupancyGrid> swept_walk_grid, swept_sight_grid;
  GuideParams gp;
  GuidePlan walk;
  std::vector<TargetState> target;
  ObserverParams op;
  std::string planner;
  /// --guide FILE.csv: the guide's real motion, recorded (guide.csv's format), instead of the
  /// planned walk; set before planWalk ("" = the planned walk, perturbed if the tour says).
  std::string recorded_guide;
  RecedingStats receding;  ///< planner receding: per-step figures (observer/receding.h)
  /// online.edits (world_edits.h), in time order: each box from its step on, in map
  /// coordinates; the layouts after each (cumulative) and their sight indices; the guide's
  /// walk as known before the first and after each (the last is t.target).
  struct AppearingBox {
    double at_s = 0;
    int step = 0;
    double u0_m = 0, v0_m = 0, u1_m = 0, v1_m = 0;
    double height_m = 2;
    bool blocks_sight = true;
    std::string label;
    int line = 0;
    int index = 0;  ///< its place in online.edits
  };
  std::vector<AppearingBox> edits;
  std::vector<OccupancyGrid> walk_after, sight_after;
  std::vector<std::unique_ptr<DistanceMap>> dm_after;
  std::vector<std::unique_ptr<SightIndex>> sight_index_after;
  std::vector<std::vector<TargetState>> known_targets;
  bool embed_model = false;
  std::unique_ptr<DistanceMap> dm;
  std::unique_ptr<SightIndex> sight;
  /// world.movers as the camera planners see them (camera_movers.h; t.sight points at it), and
  /// the executed camera's exact audit against them.
  MovingObstacles moving;
  MoverCameraAudit mover_audit;
  /// camera.height levels: the 3D sight model over the sight grid's frame (the sight index
  /// plans in it; stage "distance_map"), the model's triangles for the exact audit, and its
  /// figures (report.json "audit3d"). Empty with one height.
  std::optional<HeightColumns> columns;
  std::unique_ptr<TriangleAudit> triangles;
  Audit3dFigures audit3d;
  /// The camera as camera.csv holds it: the plan as executed (by the on-line executor when there
  /// are commands), then smoothed when the tour asks.
  CameraPlan camera_as_executed;
  /// Smoothing (smoothing.h): whether it ran, its report, the path before it (as the planner
  /// or the executor left it, with its own view angles), and the motion figures of both.
  bool smoothed = false;
  SmoothingReport smoothing;
  CameraPlan camera_before_smoothing;
  CameraMotion motion_before_smoothing, motion;
  /// On-line modification (online_run.h): the mode ("" when none), the plan before the
  /// commands, one row per execution step, the executor's counts.
  struct OnlineRow {
    double t_s = 0, dl_m = 0, dalpha_deg = 0;
    double dh_m = 0;  ///< the height push [m per step] (camera height levels)
    bool accepted = true;
    OnlineReason reason = OnlineReason::None;
    std::size_t visited = 0;  ///< the mode's own (OnlineStepResult::visited)
    double micros = 0;        ///< the mode's own [µs], the comparison's not included
    /// Viability: the Figure 5 comparison's work on this step (OnlineStepResult::paper_*).
    bool compared = false;
    std::size_t compared_visited = 0;
    double compared_micros = 0;
  };
  std::string online_mode;
  std::string online_source;  ///< "online.commands", the commands file, or "none"
  CameraPlan camera_as_planned;
  std::vector<OnlineRow> online_rows;
  OnlineCounts online_counts;
  /// Wall times [s] by stage, in the order they ran: kPlanStages (plan_report.h: "load",
  /// "layout", "guide", "distance_map" with the sight index, "camera" the search, "checks"
  /// its audits, on-line commands, smoothing and angles, "files", "map"), and "replan_guide",
  /// "replan_camera" (online.edits), "online_precompute" (the on-line executor's).
  StageTimes stage_times;
  /// What writePlanFiles wrote into tour.wrl/x3d and camera_keyframes.json (report.json's
  /// "export"), and a large map's tiles (map_tiles/<name>.png) with their extents.
  struct ExportFigures {
    std::string model_url;  ///< relative to the output folder, else file:; "" when embedded
    std::string warning;    ///< why the URL is not relative ("" when it is)
    bool model_embedded = false;
    std::size_t camera_keys = 0, camera_steps = 0, guide_keys = 0;  ///< steps: before decimation
    /// The parts played on the tour's clock (movers, an embedded model's moving parts), and
    /// what the model's own animation runs on: "tour clock" (embedded), "browser clock" (an
    /// Inlined model's clocks start when the browser loads it), "" (none).
    std::size_t moving_parts = 0;
    std::string model_animation;
    double position_tolerance_m = 0, angle_tolerance_rad = 0;       ///< the decimation's
  };
  ExportFigures exported;
  struct MapTileArea {
    double u0_m = 0, v0_m = 0, u1_m = 0, v1_m = 0;  ///< the part of the map it shows
  };
  std::vector<std::string> map_tiles;
  std::vector<MapTileArea> map_tile_areas;  ///< map_tiles' extents, in the same order
  /// When the command began (readTour): report.json's "total" is the time since.
  std::chrono::steady_clock::time_point t_all;
  /// Re-planning (tourgen serve): what the scene and layouts were made from (the model, its
  /// load and layout settings), and the distance map (its bins and reach). planWalk keeps
  /// t.scene and t.layout when a new tour asks for the same world, planCameraOf keeps t.dm
  /// when it asks for the same map; stage_times then has no "load" and "layout", and its
  /// "distance_map" is the sight index's alone.
  std::string world_key, dm_key;
};

/// Clears everything `t` holds but its world (scene, layout, distance map and their keys),
/// so that the next readTour/planTour into it re-plans without loading and slicing again
/// (tourgen serve). A field added to PlannedTour is reset here too.
void keepWorldOnly(PlannedTour& t);

/// Reads the tour file `path` into `t` (and refuses what tourgen cannot do yet).
PipelineStatus readTour(const std::string& path, PlannedTour& t);

/// Plans the tour read into `t`: planWalk, then planCameraOf.
PipelineStatus planTour(const PipelineOptions& options, PlannedTour& t);

/// The first half (plan_walk.cpp): loads the model, slices the layouts, plans the guide's
/// walk (t.scene, t.layout, t.gp, t.walk, t.target, t.op). Positions outside the model and a
/// tour of zero length are BadInput, a stop the guide cannot reach Infeasible.
PipelineStatus planWalk(PlannedTour& t);

/// The second half (plan_camera.cpp): the distance map and sight index, the camera plan
/// (paper §3–4), its exact audit, and the view angle beta within the rendered frame (t.dm,
/// t.sight, t.camera_as_executed, t.planner). Needs planWalk's results.
PipelineStatus planCameraOf(const PipelineOptions& options, PlannedTour& t);

/// The largest view angle beta [rad] that keeps the guide in a frame of frame_w x frame_h
/// pixels (0: the tour's render.size) with the tour's camera.fov: 60 % of half the
/// horizontal field of view.
double maxViewAngle(const Tour& tour, int frame_w, int frame_h);

/// The view angle beta of every step: for a smoothed path the offline look direction
/// (dampViewAngles), for a planner's steps the paper's low-pass (smoothViewAngles).
void viewAngles(CameraPlan& cam, const std::vector<TargetState>& target, const ObserverParams& op, double max_beta_rad,
                double framing_rad, bool smoothed);

/// Why a camera the plan's files would show (as executed; before smoothing when smoothed; as
/// planned with an on-line mode) lacks a planned height at some step (cameraHeightsError), or
/// empty. Every planner sets the heights, so a non-empty answer is a bug of ours, not the input's.
std::string planHeightsError(const PlannedTour& t);

/// The plan's files in `dir` (plan_files.cpp: layouts, guide.csv, camera.csv, tour.wrl/x3d,
/// camera_keyframes.json, map.svg/png), what they hold in t.exported and t.map_tiles (for
/// planReport, plan_report.h). False with one error in t.diag, naming `shown_as` (the folder
/// as the user knows it; `dir` when empty). A camera without heights (planHeightsError) writes
/// no file.
bool writePlanFiles(PlannedTour& t, const std::string& dir, const std::string& shown_as = "");

}  // namespace tourgen
