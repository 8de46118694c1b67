#pragma once
// Angle units. Tour files and CSV files speak degrees, the planners radians. Evaluated as
// deg * pi / 180 (and rad * 180 / pi), the order the code has always used, so results are
// bit for bit what they were.
#include <cmath>

namespace tourgen {

constexpr double radians(double deg) { return deg * M_PI / 180.0; }
constexpr double degrees(double rad) { return rad * 180.0 / M_PI; }

/// The angle `a` [rad] wrapped into [-pi, pi]: a - 2 pi n with n the integer nearest a / 2 pi
/// (ties to even, so +pi stays +pi and -pi stays -pi), computed exactly (std::remainder): an
/// angle already in range comes back bit for bit. The one convention of every module.
inline double wrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace tourgen
