#pragma once
// What a front end shows of a plan (tourgen plan's summary lines, the page's plan report):
// flat figures read out of a PlannedTour once, so that printing and the page need none of
// the pipeline's working state.
#include <cstddef>
#include <string>
#include <vector>

#include "tourgen/observer/smoothing.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

struct PlanSummary {
  std::string tour_path;
  struct Guide {
    double length_m = 0, duration_s = 0, min_clearance_m = 0, radius_m = 0;
    std::size_t stops = 0;
    int pivots = 0;
    double plan_s = 0;                  ///< the guide planner's own time
    std::vector<std::string> warnings;  ///< the walk's own (GuidePlan::warnings)
    /// One line a wait for world.movers: "waited 4.2 s for AGV_1 at (12.00, -3.50) from t = 30.1 s".
    std::vector<std::string> waits;
  } guide;
  struct Camera {
    std::string planner;
    bool receding = false;  ///< planner receding: `receding` holds its figures
    std::size_t steps = 0, cells_visited = 0;
    double cost = 0;  ///< equation (1) of the path as written
    int occluded_steps = 0, vmax_violations = 0;
    double plan_s = 0;  ///< the camera search's own time
  } camera;
  struct Box {
    std::string label;
    double at_s = 0;
    int step = 0;
    bool blocks_sight = true;
  };
  std::vector<Box> boxes;  ///< online.edits, in time order
  struct Receding {
    int window = 0;  ///< camera.window (0: the whole tour)
    int longest_occlusion_steps = 0, fallback_steps = 0;
    double dt_s = 0;
    double step_mean_us = 0, step_p99_us = 0, step_max_us = 0;
  } receding;
  struct Online {
    std::string mode;  ///< "" when no on-line commands ran
    std::string source;
    OnlineCounts counts;
    std::size_t rows = 0, pushes = 0, visited = 0, compared_visited = 0;
    double micros = 0, compared_micros = 0;  ///< summed over the rows [µs]
  } online;
  struct Smoothing {
    bool on = false;  ///< the path was smoothed
    int rounds = 0, pinned_steps = 0, pulled_steps = 0;
    double seconds = 0;
    std::string message;  ///< why it did not run or gave up ("" when it did)
    double raw_cost = 0;  ///< equation (1) before smoothing
    CameraMotion motion, motion_raw;  ///< as written, and before smoothing
  } smoothing;
  /// Wall times [s]: stage_times' load, layout, distance_map, replan_guide and replan_camera.
  double load_s = 0, layout_s = 0, distance_map_s = 0, replan_guide_s = 0, replan_camera_s = 0;
  std::vector<std::string> map_tiles;
  std::vector<Diagnostic> warnings;  ///< every warning of the tour's diagnostics
};

/// The figures of a planned tour `t` (after planTour; writePlanFiles adds the map tiles).
PlanSummary planSummary(const PlannedTour& t);

}  // namespace tourgen
