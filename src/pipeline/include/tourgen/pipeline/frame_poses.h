#pragma once
// The frames of a tour: at the frame rate (independent of the planner's time step), the
// guide's pose and the camera's, interpolated between planner steps in the guide's
// relative frame (l, alpha, beta and the camera's height between steps, the guide's
// position and heading between samples), then checked against the sight layout like the
// planned steps were (in the height columns, when the sight index has them).
#include <string>
#include <vector>

#include "tourgen/guide/guide.h"
#include "tourgen/observer/observer.h"
#include "tourgen/renderer/renderer.h"

namespace tourgen {

struct FramePoseParams {
  double fps = 30;
  double floor_y_m = 0;
  double look_at_height_m = 1.3;  ///< above the floor (the camera's own: each step's h_m)
  double fov_y_rad = 1.0471976;
  double far_m = 1000;
  double step_length_m = 0.75;  ///< the avatar's step: a walk cycle (2 pi) per two steps
  double walk_speed_mps = 1.2;  ///< speed of a full stride; slower walks swing less
  /// true (render --camera): the camera as given, even where the sight layout finds it
  /// illegal (a changed model); such frames are flagged illegal, not moved.
  bool keep_given_poses = false;
};

struct FramePose {
  double t_s = 0;
  RenderCamera camera;
  AvatarPose guide;
  double camera_u_m = 0, camera_v_m = 0, guide_u_m = 0, guide_v_m = 0;  ///< map frame
  double camera_h_m = 0;  ///< the camera's height above the floor [m] (camera.eye's y is floor + this)
  bool snapped = false;  ///< the interpolated pose was not legal: a legal one near the planned steps is used
  bool illegal = false;  ///< not even that: no legal pose was found; the nearer step's position is used
};

/// Frame count of a walk: one frame per 1/fps from t = 0 to the last sample, inclusive.
int frameCount(const GuidePlan& walk, double fps);

/// "" when every step of `camera` has a finite planned height (CameraStep::h_m), else an
/// internal error naming the first step that has none: a step no planner made. Every
/// consumer of a plan (camera.csv, the frames, the tour files, the map) refuses such a plan.
std::string cameraHeightsError(const CameraPlan& camera);

/// Frames [first, last) (clamped to the tour). The guide's and the camera's steps must be
/// as many as the walk's samples, each with its planned height (cameraHeightsError is "";
/// otherwise no poses). The camera's height goes linearly between steps, like l and alpha.
/// Interpolated camera poses the sight index finds illegal are replaced by a legal one
/// near the planned steps, at that step's height (snapped), or, when there is none, flagged
/// illegal. Legal: without height columns, the camera's disk free and the line of sight
/// clear in the sight layout; with them (SightIndex::columns()), the camera's body free and
/// the lines of sight to the guide's chest and head clear at the pose's height
/// (SightIndex::bodyFree3d, sight3d).
std::vector<FramePose> framePoses(const GuidePlan& walk, const CameraPlan& camera, const SightIndex& sight,
                                  const FramePoseParams& p, int first, int last);

}  // namespace tourgen
