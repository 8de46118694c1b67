#pragma once
// The plan as CSV (world frame: x = u, z = -v, metres; angles in degrees; tours/README.md):
//   guide.csv   t,x,y,z,heading
//   camera.csv  t,x,y,z,look_x,look_y,look_z,l,alpha,beta
// Values that print as zero are written as zero (no "-0.0000").
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/guide/guide.h"
#include "tourgen/observer/observer.h"

namespace tourgen {

/// One row per guide sample, feet at floor_y [m]. False on I/O error (errno tells).
bool writeGuideCsv(const GuidePlan& plan, double floor_y_m, const std::string& path);
/// As above; on failure `why` says what failed (the failing call's own reason, never an
/// errno an earlier call left behind).
bool writeGuideCsv(const GuidePlan& plan, double floor_y_m, const std::string& path, std::string& why);

/// One row per camera step (as many as the guide's samples): the camera at its step's
/// planned height above the floor (y = floor_y + CameraStep::h_m), looking at lookPoint() at
/// look_h above it (look_y: the pitch follows the height). False on I/O error (errno tells),
/// and, writing nothing, for a plan with a step without a height (cameraHeightsError).
bool writeCameraCsv(const CameraPlan& cam, const GuidePlan& guide, double floor_y_m, double look_h_m,
                    const std::string& path);
/// As above, with `why` as writeGuideCsv's (the internal error for a step without a height).
bool writeCameraCsv(const CameraPlan& cam, const GuidePlan& guide, double floor_y_m, double look_h_m,
                    const std::string& path, std::string& why);

/// Reads back dir/guide.csv and dir/camera.csv of an earlier plan (render --camera) into
/// `walk`'s samples and `cam`'s steps (positions, heading, l, alpha, beta; a sample's speed
/// from its neighbours; the camera's height h_m = camera.csv's y − guide.csv's y of the same
/// row, the floor the plan was made on, with height index 0). Both files must have the same
/// rows, at t = 0, time_step_s, 2 time_step_s, ... (to the files' millisecond), each camera
/// 0.05 .. 100 m above the floor. False with one error naming the file and line otherwise.
bool readPlanCsv(const std::string& dir, double time_step_s, GuidePlan& walk, CameraPlan& cam, Diagnostics& diag);

/// Reads a guide walk in guide.csv's format (a plan's, or one recorded: --guide FILE.csv)
/// into `walk`'s samples, with the same checks as readPlanCsv's guide.csv.
bool readGuideCsv(const std::string& path, double time_step_s, GuidePlan& walk, Diagnostics& diag);

}  // namespace tourgen
