#pragma once
// The frames of a tour: at the frame rate (independent of the planner's time step), the
// guide's pose and the camera's, interpolated between planner steps in the guide's
// relative frame (l, alpha, beta between steps, the guide's position and heading between
// samples), then checked against the sight layout like the planned steps were.
#include <vector>

#include "tourgen/guide/guide.h"
#include "tourgen/observer/observer.h"
#include "tourgen/renderer/renderer.h"

namespace tourgen {

struct FramePoseParams {
  double fps = 30;
  double floor_y_m = 0;
  double camera_height_m = 1.7, look_at_height_m = 1.3;  ///< above the floor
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
  bool snapped = false;  ///< the interpolated pose was not legal: a legal one near the planned steps is used
  bool illegal = false;  ///< not even that: no legal pose was found; the nearer step's position is used
};

/// Frame count of a walk: one frame per 1/fps from t = 0 to the last sample, inclusive.
int frameCount(const GuidePlan& walk, double fps);

/// Frames [first, last) (clamped to the tour). The guide's and the camera's steps must be
/// as many as the walk's samples. Interpolated camera positions the sight index finds
/// illegal (disk or line of sight) are replaced by a legal one near the planned steps
/// (snapped), or, when there is none, flagged illegal.
std::vector<FramePose> framePoses(const GuidePlan& walk, const CameraPlan& camera, const SightIndex& sight,
                                  const FramePoseParams& p, int first, int last);

}  // namespace tourgen
