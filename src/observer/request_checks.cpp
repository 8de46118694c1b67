// The request checks both planners make (see request_checks.h).
#include "request_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tourgen/observer/speed_limit.h"

namespace tourgen {

std::string requestNumber(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

std::string observerRequestProblem(const ObserverParams& p, const std::vector<RequestLimit>& extra,
                                   const std::vector<TargetState>& target, const std::vector<ViewPreference>& prefs) {
  std::vector<RequestLimit> limits = {
      {"l_min_m", p.l_min_m, p.l_min_m >= 0 && std::isfinite(p.l_min_m), ">= 0"},
      {"l_max_m", p.l_max_m, p.l_max_m >= p.l_min_m && std::isfinite(p.l_max_m), ">= l_min_m"},
      {"l_step_m", p.l_step_m, p.l_step_m > 0 && std::isfinite(p.l_step_m), "> 0"},
      {"alpha_range_rad", p.alpha_range_rad, p.alpha_range_rad >= 0 && p.alpha_range_rad <= M_PI, "in [0, pi]"},
      {"alpha_step_rad", p.alpha_step_rad, p.alpha_step_rad > 0 && std::isfinite(p.alpha_step_rad), "> 0"},
      {"v_max_mps", p.v_max_mps, p.v_max_mps > 0 && std::isfinite(p.v_max_mps), "> 0"},
      {"dt_s", p.dt_s, p.dt_s > 0 && std::isfinite(p.dt_s), "> 0"},
      {"camera_radius_m", p.camera_radius_m, p.camera_radius_m >= 0 && std::isfinite(p.camera_radius_m), ">= 0"},
      {"start_l_m", p.start_l_m, std::isfinite(p.start_l_m), "finite"},
      {"start_alpha_rad", p.start_alpha_rad, std::isfinite(p.start_alpha_rad), "finite"},
      {"h_min_m", p.h_min_m, p.h_min_m > 0 && std::isfinite(p.h_min_m), "> 0"},
      {"h_max_m", p.h_max_m, p.h_max_m >= p.h_min_m && std::isfinite(p.h_max_m), ">= h_min_m"},
      {"h_step_m", p.h_step_m, p.h_step_m > 0 && std::isfinite(p.h_step_m), "> 0"},
      {"vz_max_mps", p.vz_max_mps, p.vz_max_mps > 0 && std::isfinite(p.vz_max_mps), "> 0"},
      {"start_h_m", p.start_h_m, std::isfinite(p.start_h_m), "finite"},
  };
  limits.insert(limits.end(), extra.begin(), extra.end());
  for (const RequestLimit& l : limits)
    if (!l.ok) return std::string(l.name) + " must be " + l.rule + " (got " + requestNumber(l.value) + ")";
  if (p.f4 != F4Mode::Paper && p.f4 != F4Mode::World) return "unknown f4 mode";
  for (std::size_t k = 0; k < target.size(); ++k)
    if (!std::isfinite(target[k].u_m) || !std::isfinite(target[k].v_m) || !std::isfinite(target[k].heading_rad))
      return "guide state " + std::to_string(k) + " is not finite";
  for (std::size_t n = 0; n < prefs.size(); ++n) {
    const ViewPreference& w = prefs[n];
    if (!std::isfinite(w.l0_m) || !std::isfinite(w.alpha0_rad) || std::isnan(w.from_s) || std::isnan(w.to_s))
      return "preference " + std::to_string(n) + " is not finite";
    if (!std::isfinite(w.h0_m) || !(w.w5 >= 0) || !std::isfinite(w.w5))
      return "preference " + std::to_string(n) + ": h0 must be finite and w5 finite and >= 0";
    for (int q = 0; q < 4; ++q)
      if (!(w.w[q] >= 0) || !std::isfinite(w.w[q]))
        return "preference " + std::to_string(n) + ": w" + std::to_string(q + 1) + " must be finite and >= 0 (got " +
               requestNumber(w.w[q]) + ")";
  }
  return {};
}

std::string axisSizeProblem(const ObserverParams& p, double& n_l, double& n_alpha) {
  double n_h = 1;
  return axisSizeProblem(p, n_l, n_alpha, n_h);
}

std::string axisSizeProblem(const ObserverParams& p, double& n_l, double& n_alpha, double& n_h) {
  n_l = std::floor((p.l_max_m - p.l_min_m) / p.l_step_m + 1e-9) + 1;
  n_alpha = 2 * std::floor(p.alpha_range_rad / p.alpha_step_rad + 1e-9) + 1;
  n_h = p.h_max_m > p.h_min_m ? std::floor((p.h_max_m - p.h_min_m) / p.h_step_m + 1e-9) + 1 : 1;
  if (n_h > kMaxHeightLevelsPlanned)
    return "CT'' would have " + requestNumber(n_h) + " height levels; the planners take at most " +
           std::to_string(kMaxHeightLevelsPlanned);
  if (n_h > 1 && p.h_step_m > p.vz_max_mps * p.dt_s + kStepLimitTolerance_m)
    return "a height level step of " + requestNumber(p.h_step_m) + " m is more than the vertical speed limit allows in a "
           "time step (" + requestNumber(p.vz_max_mps * p.dt_s) + " m): the camera could never change level";
  if (n_h > 1 && p.h_step_m > 2 * p.camera_radius_m + 1e-9)
    return "a height level step of " + requestNumber(p.h_step_m) + " m is more than the camera's diameter (" +
           requestNumber(2 * p.camera_radius_m) + " m): a level change would sweep heights no body test covers";
  if (n_l <= kMaxAxisCells && n_alpha <= kMaxAxisCells && n_l * n_h <= kMaxAxisCells) return {};
  if (n_h == 1)
    return "CT'' would have " + requestNumber(n_l) + " distances and " + requestNumber(n_alpha) +
           " angles; the planners take at most " + std::to_string(kMaxAxisCells) + " each";
  return "CT'' would have " + requestNumber(n_l) + " distances, " + requestNumber(n_alpha) + " angles and " +
         requestNumber(n_h) + " heights; the planners take at most " + std::to_string(kMaxAxisCells) +
         " distances times heights, and as many angles";
}

std::string cameraRadiusProblem(double index_radius_m, double camera_radius_m) {
  const double asked = std::max(camera_radius_m, 1e-9);
  if (std::fabs(index_radius_m - asked) <= 1e-12) return {};
  return "the sight index was built for a camera radius of " + requestNumber(index_radius_m) +
         " m, the request asks for " + requestNumber(asked) + " m";
}

}  // namespace tourgen
