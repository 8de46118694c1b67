#pragma once
// Tour: everything a tour file says, as plain data with units in the names. The schema
// is designed whole (tours/README.md); later stages read the parts they use.
// Positions are world (x, z) on the floor [m]; headings and angles in degrees as
// written, counter-clockwise seen from above (map frame, DESIGN.md).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tourgen/base/diagnostics.h"

namespace tourgen {

struct TourStop {
  double x_m = 0, z_m = 0;
  double dwell_s = 0;
  std::string label;
  std::optional<std::pair<double, double>> face_xz_m;  ///< point to face while dwelling
  int line = 0;                                        ///< where the stop is in the file
};

/// guide.perturb (issue 19): the guide's real motion, the planned walk re-timed with seeded
/// speed changes and pauses (guide/perturb.h), optionally with a detour via a point.
struct GuidePerturbSpec {
  int line = 0;  ///< 0: not given
  uint32_t seed = 1;
  double speed = 0;      ///< relative speed change, 0..0.9
  double every_s = 4;    ///< mean time between speed changes
  int pauses = 0;
  double pause_s = 2;
  bool detour = false;   ///< walk via (via_x, via_z) before stop `before_stop`
  double via_x_m = 0, via_z_m = 0;
  int before_stop = 0;   ///< 0-based index into guide.stops
  int detour_line = 0;
};

struct GuideSpec {
  double radius_m = 0.3;
  double height_m = 1.75;
  double speed_mps = 1.2;
  double acceleration_mps2 = 0.8;
  double turning_radius_m = 0.5;
  double turn_rate_degps = 90;  ///< turning in place at a stop
  double start_x_m = 0, start_z_m = 0, start_heading_deg = 0;
  int start_line = 0;
  int stops_line = 0;  ///< where guide.stops is in the file
  std::vector<TourStop> stops;
  GuidePerturbSpec perturb;
};

/// The most camera height levels camera.height's mapping may give.
constexpr int kMaxCameraLevels = 64;

struct CameraSpec {
  /// camera.height: a number (one height, the 2D sight layout: the paper's planner) or a
  /// mapping {min, max, step, neutral} of levels planned in 3D (height_levels true).
  double height_m = 1.7;
  bool height_levels = false;
  double height_min_m = 1.7, height_max_m = 1.7, height_step_m = 0.4, height_neutral_m = 1.7;
  int height_line = 0;  ///< where camera.height is (0: not given)
  double vertical_speed_mps = 1.0;  ///< camera.vertical_speed
  int vertical_speed_line = 0;
  double look_at_height_m = 1.3;
  double fov_deg = 60;  ///< vertical
  double framing_deg = 0;  ///< the guide's offset from the frame's centre, to the right
  double radius_m = 0.2;
  double v_max_mps = 2.0;
  double l_min_m = 1.0, l_neutral_m = 3.0, l_max_m = 6.0;
  double angle_range_deg = 110;  ///< alpha in [-range, +range]
  double angle_step_deg = 3;
  double start_l_m = 3.0, start_alpha_deg = 0;
  int distance_line = 0;  ///< the line of camera.distance (0: not given)
  std::string f4 = "paper";  ///< equation (1)'s f4: "paper" (moves in the guide's frame) or "world"
  /// camera.smoothing: on (default), off, or a mapping of its limits (smoothing.h).
  bool smoothing = true;
  double smooth_max_accel_mps2 = 3.0, smooth_max_jerk_mps3 = 30.0, smooth_time_scale_s = 0.4;
  int smoothing_line = 0;
  /// planner: receding (observer/receding.h): time steps searched ahead (0: the whole rest
  /// of the tour, `window: whole`), and the per-step budget [µs] (0: none).
  int window = 5;
  double budget_us = 0;
};

/// A viewing-preference window (paper §3.2): in [from, to) the camera prefers
/// distance l0 and angle alpha0; w1..w4 weigh the terms of equation (1).
struct PreferenceWindow {
  double from_s = 0, to_s = 0;
  double l0_m = 3.0, alpha0_deg = 0;
  double w[4] = {1, 1, 1, 1};
  double h0_m = 1.7;  ///< preferred camera height (camera.height levels; default their neutral)
  double w5 = 1;      ///< the height term's weight (w's fifth entry)
  int line = 0;
};

/// An on-line modification: at time `at_s` an obstacle appears (a box on the map).
/// The most boxes online.edits takes (each keeps copies of the layouts and the scene).
constexpr std::size_t kMaxOnlineEdits = 32;

/// online.edits (issue 19): a box that appears at time `at` (a forklift parks in the aisle)
/// and is part of both layouts from then on.
struct OnlineEdit {
  double at_s = 0;
  double min_x_m = 0, min_z_m = 0, max_x_m = 0, max_z_m = 0;
  double height_m = 2.0;   ///< above the floor; it blocks sight when it reaches the sight band
  std::string label;       ///< "box 1" when not given
  int line = 0;
};

/// A user command (the paper's mouse drag, §5): during [from, to) the camera is pushed by
/// `dl_m` metres of view distance, `dalpha_deg` degrees of tracking angle and `dh_m` metres
/// of height (camera height levels only) per time step.
struct OnlineCommandWindow {
  double from_s = 0, to_s = 0;
  double dl_m = 0, dalpha_deg = 0;
  int line = 0;
  double dh_m = 0;
};

/// One row of a recorded drag (`--commands FILE.csv`: t,dl,dalpha[,dh]; dh 0 when absent).
struct OnlineCommandRow {
  double t_s = 0, dl_m = 0, dalpha_deg = 0;
  int line = 0;
  double dh_m = 0;
};

struct RenderSpec {
  int width_px = 1280, height_px = 720;
  double fps = 30;
  int samples = 4;
  std::string avatar = "builtin";  ///< or a model file (relative to the tour file)
  int line = 0;                    ///< where render.size (else `render`) is in the file (0: not given)
};

/// The most world.movers a tour takes, and the most path points all of them hold together
/// (counted before any is read; each point is a few keys of the movers' animation).
constexpr std::size_t kMaxMovers = 64;
constexpr std::size_t kMaxMoverPathPoints = 10000;

/// world.movers[i]: a vehicle without a model (an AGV, a forklift): a box or an upright
/// cylinder standing on the floor that follows a polyline on the floor at a constant speed
/// (pipeline/movers.h: its pose at any world time, and it in the scene's animation).
struct MoverSpec {
  enum class Shape : std::uint8_t { Box, Cylinder };
  std::string label;                 ///< its object's name (unique among the movers)
  Shape shape = Shape::Box;
  /// Box: length (along its path), height, width [m]; cylinder: radius, height [m], the third 0.
  double size_m[3] = {1, 1, 1};
  std::vector<std::pair<double, double>> path_xz_m;  ///< world (x, z) [m], at least 2 points
  double speed_mps = 1.0;
  bool loop = false;                 ///< true: back to the first point and round again
  double start_s = 0;                ///< world time it leaves the first point (waits there before)
  bool has_colour = false;
  double colour[3] = {0.9, 0.6, 0.1};  ///< RGB in [0, 1] (the default when not given)
  int line = 0;
};

/// The world's clock and what moves in it (`world`). World time t = tour time + time_offset:
/// the model's own animation (scene/animation.h) and the movers are evaluated at t.
struct WorldSpec {
  double time_offset_s = 0;  ///< world.time_offset [s]
  std::vector<MoverSpec> movers;  ///< world.movers
  int line = 0;              ///< where `world` is in the file (0: not given)
};

struct Tour {
  std::string file;        ///< the tour file as the user named it
  std::string name;        ///< output folder name; default: the file's stem
  std::string model;       ///< resolved path (relative to the tour file's folder)
  int model_line = 0;
  int cell_line = 0, floor_line = 0;  ///< where layout.cell and layout.floor are (0: not given)
  double units_m = 1.0;    ///< metres per model unit
  std::string up = "auto"; ///< auto | y | z
  double time_step_s = 0.1;
  int time_step_line = 0;  ///< where time_step is (0: not given)
  // Layout
  std::optional<double> floor_y_m;  ///< nullopt = auto
  double cell_m = 0.1;
  double margin_m = 1.0;  ///< free border round the model's footprint
  double walk_band_m[2] = {0.10, 2.0};
  double sight_band_m[2] = {1.25, 1.75};
  std::optional<double> ceiling_m;  ///< layout.ceiling: the height columns' top (nullopt: the model's, <= 8 m)
  int ceiling_line = 0;
  GuideSpec guide;
  CameraSpec camera;
  std::vector<PreferenceWindow> preferences;
  std::string planner = "best-first";  ///< best-first | optimal | reactive
  std::string online_mode = "none";    ///< none | safe-path | viability
  std::vector<OnlineEdit> online_edits;
  std::vector<OnlineCommandWindow> online_commands;
  int online_line = 0;                 ///< where online.mode (or else `online`) is in the file
  RenderSpec render;
  WorldSpec world;
};

/// Reads and checks a tour file. On bad input returns nullopt with exactly one error
/// naming the file and line ("tours/hall.yaml:17: error: guide.stops[3].dwell must be
/// >= 0 (got -2)"); unknown keys are errors with a suggestion.
std::optional<Tour> readTourFile(const std::string& path, Diagnostics& diag);

/// The most stops guide.stops may hold: every leg is planned on the walk grid, so the
/// stops are counted before any is read (a 0.9 MB file of YAML aliases can hold 100,000).
constexpr std::size_t kMaxTourStops = 1000;

/// The most rows a commands file may have (a drag of over a day at 0.1 s steps).
constexpr std::size_t kMaxCommandRows = 1000000;

/// Reads a recorded drag: CSV rows `t,dl,dalpha` (seconds, metres per step, degrees per
/// step), an optional header row `t,dl,dalpha`, blank lines and `#` comments skipped; t
/// strictly increasing and >= 0, every value finite, |dl| <= 10 m and |dalpha| <= 180
/// degrees. On bad input returns nullopt with exactly one error naming the file and line.
std::optional<std::vector<OnlineCommandRow>> readCommandsFile(const std::string& path, Diagnostics& diag);

}  // namespace tourgen
