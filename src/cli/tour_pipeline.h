#pragma once
// The pipeline behind `tourgen plan`, `render` and `run`: read the tour, load and slice
// the model, plan the guide's walk and the camera (paper §3–4), then write the plan's
// files. Errors are printed here, one message each, and come back as exit statuses.
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/guide/guide.h"
#include "tourgen/layout/layout.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"
#include "tourgen/scene/scene.h"
#include "tourgen/tour/tour.h"

namespace tourgen::cli {

struct PlanRequest {
  std::string tour;     ///< the tour file
  std::string planner;  ///< overrides the tour's when not empty
  bool distance_map = true;
  bool embed_model = false;  ///< tour.wrl/x3d hold the model's triangles instead of an Inline
  /// The frame actually rendered, which bounds the view angle beta (0: the tour's render.size).
  int frame_width_px = 0, frame_height_px = 0;
};

/// Everything a planned tour holds. Not movable: the sight index refers to the layout.
struct PlannedTour {
  PlannedTour() = default;
  PlannedTour(const PlannedTour&) = delete;
  PlannedTour& operator=(const PlannedTour&) = delete;
  std::string tour_path;
  Diagnostics diag;
  std::optional<Tour> tour;
  std::optional<Scene> scene;
  std::optional<Layout> layout;
  GuideParams gp;
  GuidePlan walk;
  std::vector<TargetState> target;
  ObserverParams op;
  std::string planner;
  bool embed_model = false;
  std::unique_ptr<DistanceMap> dm;
  std::unique_ptr<SightIndex> sight;
  CameraPlan cam;
  double load_s = 0, layout_s = 0;
  std::chrono::steady_clock::time_point t_all;
};

/// Reads the tour file into `t`: 0, or the exit status after printing the one message.
int readTourOf(const PlanRequest& req, PlannedTour& t);

/// Whether the run may write `out` (checkOutputTarget, the tour and the model as
/// inputs): 0, or the exit status after printing the message. Before planning, so a
/// refused folder costs nothing.
int checkOutput(PlannedTour& t, const std::string& out);

/// Plans the tour read into `t`: 0, or the exit status after printing the one message
/// (2 bad input, 3 infeasible, 1 internal).
int planTour(const PlanRequest& req, PlannedTour& t);

/// The plan's files in `dir` (layouts, guide.csv, camera.csv, map.svg/png), and its
/// figures in `report` (report.json is the caller's: later stages add to it).
bool writePlanFiles(const PlannedTour& t, const std::string& dir, nlohmann::json& report, std::string& why);

/// Starts the staged output folder `out` and writes the plan's files into it: 0, or the
/// exit status after printing the message.
int beginPlanOutput(PlannedTour& t, const std::string& out, OutputFolder& folder, nlohmann::json& report);

/// The plan's summary lines on stdout.
void printPlanSummary(const PlannedTour& t, const std::string& out);

}  // namespace tourgen::cli
