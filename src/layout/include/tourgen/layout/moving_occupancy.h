#pragma once
// The swept occupancy of a model's moving parts over a time window: every grid cell a moving
// object may touch, in a height band, at any world time of the window — a conservative,
// static stand-in for the moving parts in a layout (the static layout is built as before;
// this blocks the moving parts' cells on top of it).
//
// What is rasterised: the objects attached to an AnimNode (scene.animation.object_node >= 0),
// their rest triangles moved by the node's D(t) (animation.h evaluateAt), skipped at a time
// their Switch hides them (objectVisible). Nothing else of the scene.
//
// Sample times. The window [t0, t1] is cut at its breakpoints: every time in it at which a
// curve reaches one of its keys (start + (n + key) · cycle, also cycle ends, startTime,
// stopTime), where a motion may change direction or jump (two equal keys; a loop whose last
// value is not its first). Each piece between breakpoints is sampled at n + 1 evenly spaced
// times (its ends moved kEdgeS · max(1, |t|) inward, so both one-sided poses of a breakpoint
// are seen), n the smallest power of two for which, between every two consecutive samples,
//  * no point of a moving object moves more than chord_m: the largest move of a rigid (affine)
//    object over its rest bounding box is at one of the box's 8 corners, so the corners are
//    measured (the chord bound, r below: the largest chord found, <= chord_m), and
//  * no AnimNode's rotation (or scale orientation) turns by more than max_turn_rad (so that no
//    turn of a whole revolution or more hides between two samples with equal poses).
//
// What is guaranteed. Every cell is blocked that a moving, visible object's triangles touch,
// at any sample, inside the band widened by r ([y_lo - r, y_hi + r]), or that lies within
// ceil(r / cell) cells (a square, which holds the disc of radius r) of such a cell. So a point
// of an object is covered at every time at which it is within r of where it was at the sample
// before. Between two samples a point moving along a line (a translation), or along an arc
// of one turn about a fixed axis (a single turning node; at most max_turn_rad < π), is never
// farther than the chord |p_k+1 − p_k| <= r from p_k: covered; the arc leaves the chord by its
// sagitta, c · tan(θ / 4) / 2 for a chord c and turn θ, which the full-chord dilation holds.
// A point of a chain of turning nodes (an arm on a turning base) follows a curve that is an
// arc only to first order in the step; tests/layout/test_moving_occupancy.cpp measures such a
// chain against a dense sampling (every dense sample within r of the sample before it).
// Not covered: the 2 · kEdgeS · max(1, |t|) around a breakpoint (a jump is a jump; a motion
// moves by its speed times that, nanometres), and what a curve does that evaluateAt does not
// (Coordinate, Normal, Boolean curves deform or change nothing here).
//
// Work. Before any rasterising, the breakpoints (curves' keys × cycles in the window) and the
// samples are counted and samples × moving triangles is the work; each above its limit is
// refused (ok false, a message naming the numbers, `grid` untouched). Memory: one pose, the
// breakpoints, two corner sets and two grids the size of `grid` (widened by the dilation), all
// allocated once per call; nothing per sample.
#include <cstddef>
#include <string>
#include <vector>

#include "tourgen/layout/grid.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

/// The ends of a piece between breakpoints are sampled this far inside it [s per s of |t|,
/// at least 1 s]: both one-sided poses of a breakpoint.
constexpr double kEdgeS = 1e-9;

struct SweepOptions {
  /// The chord bound: no point moves more than this between two samples [m] (> 0, finite).
  double chord_m = 0.05;
  /// No AnimNode turns more than this between two samples [rad] (0 < it < π).
  double max_turn_rad = 0.25;
  /// At most this many breakpoints in the window, and this many samples [Limit].
  std::size_t max_samples = 200000;
  /// At most this many samples × moving triangles [Limit] (about 10 s of rasterising).
  double max_work = 5e7;
  /// When set, receives the sample times in order (for tests and reports).
  std::vector<double>* sample_times = nullptr;
};

struct SweepResult {
  bool ok = false;
  std::string message;              ///< why not, when !ok
  std::size_t moving_objects = 0;   ///< objects attached to an AnimNode, with triangles
  std::size_t moving_triangles = 0;
  std::size_t breakpoints = 0;      ///< inside (t0, t1)
  std::size_t samples = 0;
  double work = 0;                  ///< samples × moving triangles
  double chord_m = 0;               ///< r: the largest chord between consecutive samples [m]
  int dilation_cells = 0;           ///< ceil(r / cell)
  std::size_t cells_blocked = 0;    ///< cells of `grid` this call blocked that were free
};

/// Blocks in `grid` (sized, as buildLayout's grids) every cell that a moving object of
/// `scene` touches in the world height band [y_lo_m, y_hi_m] at any world time in
/// [t0_s, t1_s] (see the guarantee above). Cells already blocked stay blocked. A scene
/// without animation blocks nothing (ok). Refused (ok false, `grid` untouched, the message
/// naming the value): a window or band not finite or reversed, a grid whose cells are not
/// width × height, options out of range, an animation with problems (animationProblems),
/// and the work limits above.
SweepResult sweepMovingParts(const Scene& scene, double t0_s, double t1_s, double y_lo_m, double y_hi_m,
                             OccupancyGrid& grid, const SweepOptions& options = {});

}  // namespace tourgen
