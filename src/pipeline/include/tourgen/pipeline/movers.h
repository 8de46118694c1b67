#pragma once
// world.movers (tour.h MoverSpec): vehicles without a model, a box or an upright cylinder that
// follows a polyline on the floor at a constant speed. moverPose is its closed form at any world
// time (the planners' and audits' truth); addMoversToScene draws each as an object of the scene
// that moves with the scene's own animation (scene/animation.h), so the renderer, the ID pass
// and every consumer of evaluateAt treat it like a model's animated part.
//
// The motion: before `start` the mover waits at the path's first point; from `start` it runs
// along the polyline at `speed` by arc length; `loop` adds the closing segment (the last point
// back to the first) and goes round for ever; once, it stops at the last point and stays.
// Heading: along the current segment, counter-clockwise seen from above in the map frame
// (heading 0 faces +x, 90° faces -z: atan2(-dz, dx)); at a corner it turns on the spot in no
// time: exactly at a vertex it already faces the next segment; waiting before the start it
// faces the first segment; stopped at the end of a once path, the last.
#include <cstddef>
#include <string>
#include <vector>

#include "tourgen/scene/scene.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

struct MoverPose {
  double x_m = 0, z_m = 0;  ///< the centre of its footprint, world [m]
  double heading_rad = 0;   ///< as above, in (-pi, pi]
  bool moving = false;      ///< false before the start and at or after the end of a once path
};

/// Where mover `m` is at world time t_s. Stateless: O(path points), no allocation. The path
/// must be as readTourFile leaves it (>= 2 points, no segment of length 0, speed > 0); a t_s
/// that is not finite gives the rest pose.
MoverPose moverPose(const MoverSpec& m, double world_t_s);

/// The farthest a point of mover m's footprint lies from its centre [m]: a box's half-diagonal
/// (length by width), a cylinder's radius.
double moverReach_m(const MoverSpec& m);

/// The seconds one pass takes: the path's length (the closing segment included when looped)
/// over the speed.
double moverCycle_s(const MoverSpec& m);

/// The distance [m] from the point (x, z) on the floor to mover m's footprint at world time t:
/// its box's rectangle (length along its heading, width across) or its cylinder's disk; 0 on or
/// inside it. Exact for the pose moverPose gives.
double moverFootprintDistance(const MoverSpec& m, double world_t_s, double x_m, double z_m);

/// A point of a moving body's path (world time [s], world x and z [m]); linear between points.
struct TimedPoint {
  double t_s = 0, x_m = 0, z_m = 0;
};

/// Where a body of radius r following `path` came closest to a mover.
struct MoverApproach {
  double clearance_m = 0;   ///< footprint distance - r at that time (negative: they overlap)
  double t_s = 0, x_m = 0, z_m = 0;  ///< the body's time and place then
  double within_m = 0;      ///< the true minimum over the path lies within this below clearance_m
  bool any = false;         ///< false when the path is empty
};

/// The closest approach of a body of radius r moving along `path` to mover m, over the path's
/// whole time span: checked at every point and between points at sub-steps such that neither the
/// body nor the mover's centre moves more than `step_m` from one check to the next (finer when
/// the work allows; at most kMaxApproachChecks checks a pair, so a long path gets a coarser step,
/// and within_m says what was reached: the true minimum is at most 2 x the step below, a corner's
/// jump of heading included). A corner turn is instantaneous in the mover's model: its footprints
/// just before and after are checked, the area a real turn would sweep is not.
constexpr std::size_t kMaxApproachChecks = 2000000;
MoverApproach closestApproach(const MoverSpec& m, const std::vector<TimedPoint>& path, double radius_m,
                              double step_m = 0.01);

/// A text that differs when any mover's field differs (labels, shapes, paths, speeds, loops,
/// starts, colours, with every digit): to tell whether a scene drawn with them is still right.
std::string moversKey(const std::vector<MoverSpec>& movers);

/// Triangles of one mover's shape: a box 12, a cylinder of kMoverCylinderSides sides 4 a side.
constexpr int kMoverCylinderSides = 24;
std::size_t moverTriangles(const MoverSpec& m);

/// What addMoversToScene adds to a scene [bytes] (triangles with their normals, uvs when the
/// scene has them and ids; animation keys and values, clocks, curves, routes, nodes, the
/// object_node entries; names and the transient buffers of one mover not counted): at most
/// ~10.5 kB a mover (a cylinder, 96 triangles, with uvs) plus 56 bytes a path point, under
/// 1.3 MB for kMaxMovers and kMaxMoverPathPoints. The scene's arrays grow once, by reserve, not
/// by doubling.
std::size_t moverSceneBytes(const std::vector<MoverSpec>& movers, bool scene_has_uvs);

/// Appends every mover to `scene`: its triangles at its rest pose (standing on the floor at
/// floor_y_m, at the path's first point, facing along the first segment), its own object
/// (named by its label) and material (its colour), and in scene.animation one AnimClock
/// (cycle moverCycle_s, startTime `start`, looped or not), a Position and an Orientation curve
/// (keys at the vertices by arc length, a jump of heading at each vertex), their routes and one
/// root AnimNode, with object_node sized to the objects. The scene's own animation is kept as it
/// is (its indices stay valid). A mover not as readTourFile leaves it (fewer than 2 points, a
/// speed <= 0) is its precondition, and is left out. Then evaluateAt(scene.animation, t) moves the mover's rest
/// triangles by node_delta to where moverPose(m, t) says, within float precision: the curves'
/// keys and values are floats, so positions agree within ~6e-8 × (the path's length + its
/// extent) [m] (measured in tests/pipeline/test_movers.cpp: 1.8e-7 m on a 20 m loop, 2.4e-6 m
/// on an 86 m loop 40 m wide, whose bound is 7.6e-6 m), headings within
/// 1e-6 rad except within float rounding of a vertex's time (~6e-8 × the cycle), where the
/// jump of heading falls a little earlier or later.
void addMoversToScene(const std::vector<MoverSpec>& movers, double floor_y_m, Scene& scene);

}  // namespace tourgen
