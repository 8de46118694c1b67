#pragma once
// The tour as VRML97 (tour.wrl) and X3D (tour.x3d) for other browsers and pipelines, and
// its camera keyframes as JSON: the model by Inline, an animated tour Viewpoint bound
// first (TimeSensor -> Position/OrientationInterpolator -> Viewpoint), the guide as an
// animated Transform, one Viewpoint per stop, and a NavigationInfo that leaves the
// animation alone. World frame (DESIGN.md): +Y up, metres.
#include <array>

#include "tourgen/scene/scene.h"
#include <string>
#include <vector>

namespace tourgen {

/// One pose per planner step: where the camera is and where it looks, and the guide.
struct TourPoseSample {
  double t_s = 0;
  /// World; camera: the eye at its planned height (y = floor + CameraStep::h_m), so the
  /// decimation's position tolerance holds in 3D; look: a point the camera looks at.
  std::array<double, 3> camera{}, look{};
  std::array<double, 3> guide{};           ///< world, the guide's feet
  double guide_yaw_rad = 0;                ///< rotation about +Y taking +X to the guide's facing
};

/// A keyframe: time, position, and orientation as a unit quaternion (w, x, y, z)
/// rotating VRML's default view (looking down -Z, +Y up) onto the pose.
struct Keyframe {
  double t_s = 0;
  std::array<double, 3> position{};
  std::array<double, 4> q{1, 0, 0, 0};
};

/// Bounds the decimation keeps at every planner step (stated in the files' headers).
struct KeyframeTolerance {
  double position_m = 0.02;
  double angle_rad = 0.5 * 3.14159265358979 / 180;
  double max_key_angle_rad = 1.5707963;  ///< between neighbouring keys (far below 180°)
};

/// The camera's orientation for a pose: looking at `look`, no roll.
std::array<double, 4> lookRotation(const std::array<double, 3>& eye, const std::array<double, 3>& look);
/// Orientation about +Y by yaw (the guide).
std::array<double, 4> yawRotation(double yaw_rad);

/// Keeps the fewest keys (greedily, from the first step) such that VRML97's
/// interpolation between neighbours (linear position, spherical orientation) stays
/// within `tol` of every step in between. Quaternion signs are chosen so neighbours are
/// less than 180° apart (the interpolators never take the long way round).
std::vector<Keyframe> decimateKeyframes(const std::vector<Keyframe>& steps, const KeyframeTolerance& tol);

/// VRML97 interpolation of `keys` at time t: linear position, slerp orientation.
Keyframe interpolateKeyframes(const std::vector<Keyframe>& keys, double t_s);

/// VRML's SFRotation (axis x y z, angle) of a unit quaternion.
std::array<double, 4> axisAngle(const std::array<double, 4>& q);

struct TourStopView {
  std::string label;
  double t_s = 0;
  Keyframe pose;
};

/// A file path as a URL path: every byte outside the unreserved set (and '/', ':') is
/// percent-encoded, so that "m%20x y.wrl" reads back as that file ("m%2520x%20y.wrl").
std::string urlOfPath(const std::string& path);

/// A part that moves on the tour's clock (TourClock): a mover (world.movers: drawn as a Box
/// or Cylinder primitive) or, with an embedded model, one of the model's moving parts (its
/// `triangles`, the scene's at rest, left out of the still shapes). Its Transform's
/// translation and rotation follow `keys` (tour time): a mover's pose (the centre of its body),
/// a model part's delta D(t) (rigidKeyframe).
struct TourMovingPart {
  std::string name;
  std::vector<Keyframe> keys;
  std::vector<uint32_t> triangles;
  bool mover = false, cylinder = false;
  std::array<double, 3> size_m{1, 1, 1};  ///< box: length (along +X), height, width; cylinder: radius, height, 0
  std::array<double, 3> rgb{0.9, 0.6, 0.1};
};

/// The keyframe of a rigid affine map (column-major 4 × 4, m[col * 4 + row]) at tour time t:
/// its translation and the rotation of its 3 × 3 part (the nearest rotation, when it scales).
Keyframe rigidKeyframe(double t_s, const double m[16]);

struct TourExport {
  std::string title;
  std::string model_url;        ///< relative to the output folder, or a file: URL
  /// When set, the model's triangles are written into the files (one IndexedFaceSet per
  /// material) instead of the Inline: for models VRML/X3D browsers cannot inline (glTF,
  /// OBJ, ...) and on request. Not owned.
  const Scene* embed = nullptr;
  /// Movers, and with `embed` the model's moving parts, played on the tour's clock.
  std::vector<TourMovingPart> moving_parts;
  double duration_s = 0;
  double field_of_view_rad = 1.0471976;  ///< VRML fieldOfView (the smaller image side)
  std::vector<Keyframe> camera, guide;   ///< decimated
  std::size_t camera_steps = 0, guide_steps = 0;  ///< before decimation
  std::vector<TourStopView> stops;
  KeyframeTolerance tol;
  /// The model's sky and headlight, written into the tour files: a browser binds the
  /// first Background and NavigationInfo of the file it opens, never an inlined one.
  bool has_background = false;
  std::array<double, 3> background_rgb{};  ///< the sky colour the frames show
  int headlight = -1;                      ///< the model's: 1 on, 0 off; -1: none (on)
};

/// Builds the export from per-step poses: decimates both paths, picks each stop's view
/// at the middle of its dwell.
TourExport makeTourExport(const std::vector<TourPoseSample>& samples, const std::vector<std::string>& stop_labels,
                          const std::vector<double>& stop_times_s, double field_of_view_rad, const std::string& model_url,
                          const std::string& title, const KeyframeTolerance& tol = {});

/// The writers: false with `why` on failure; a key that is not finite (a pose no planner
/// made) is an internal error, and no file is written.
bool writeTourVrml(const TourExport& e, const std::string& path, std::string& why);
bool writeTourX3d(const TourExport& e, const std::string& path, std::string& why);
bool writeCameraKeyframesJson(const TourExport& e, const std::string& path, std::string& why);

}  // namespace tourgen
