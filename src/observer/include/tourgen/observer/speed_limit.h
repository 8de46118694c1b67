#pragma once
// The one v_max predicate of the camera: the planners, the on-line executor, the smoother,
// the receding camera and the audit all ask it, so that at the boundary (a move of exactly
// v_max · dt) every component gives the same answer.
namespace tourgen {

/// Tolerance on one step's longest move [m]: positions computed from (l, α) round by a
/// few ulps, so a move the planners build as exactly v_max · dt may measure 1e-15 m longer.
inline constexpr double kStepLimitTolerance_m = 1e-9;

/// The longest legal move of one step [m]: v_max · dt plus the tolerance.
/// Precondition: v_max_mps and dt_s finite and > 0.
inline double stepLimit_m(double v_max_mps, double dt_s) { return v_max_mps * dt_s + kStepLimitTolerance_m; }

/// True when a move of (du, dv) [m] is within the step limit: du² + dv² <= limit². Squared,
/// not hypot, so that hot loops can call it branch-free; every caller uses this form.
/// Precondition: limit_m from stepLimit_m (finite, > 0), or n times it for n steps (the
/// executor's cones). Components agree to the last bit when they pass the same du, dv: the
/// differences of positions from one formula (Legality::observerAt for CT'' cells, the plan's
/// stored u, v in the audit). The build enables no FMA (no -march; the avx2 clones have none),
/// so du² + dv² rounds alike in the scalar and the vectorised callers.
inline bool moveWithinLimit(double du_m, double dv_m, double limit_m) {
  return du_m * du_m + dv_m * dv_m <= limit_m * limit_m;
}

/// True when a change of height dh [m] in one step is within the vertical limit
/// (stepLimit_m(vz_max, dt)): the planners build level changes of h_step <= vz_max · dt.
inline bool climbWithinLimit(double dh_m, double limit_m) { return dh_m * dh_m <= limit_m * limit_m; }

}  // namespace tourgen
