#pragma once
// The intelligent observer (paper §3–4): a camera that keeps the guide in view, planned in
// the configuration-time space CT''(t, l, α). The observer stands at
//   guide + l · (cos(θ + π + α), sin(θ + π + α))      (map frame, θ = guide heading)
// and is legal when its disk is free in the sight layout, inside the map, and the
// segment from it to the guide is clear in the sight layout. Moves go from slice k to
// k + 1 with |Δl index|, |Δα index| <= 1 and a world-space speed <= v_max.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "tourgen/guide/clearance.h"
#include "tourgen/layout/grid.h"

namespace tourgen {

class DistanceMap;

struct TargetState {
  double u_m, v_m, heading_rad;
};

struct ObserverParams {
  double l_min_m = 1.0, l_max_m = 6.0, l_step_m = 0.1;
  double alpha_range_rad = 1.91986;  ///< ±110°
  double alpha_step_rad = 0.0523599; ///< 3°
  double v_max_mps = 2.0;
  double dt_s = 0.1;
  double camera_radius_m = 0.2;
  double start_l_m = 3.0, start_alpha_rad = 0.0;
};

/// A viewing-preference set P = (l0, α0, w1..w4) in force for t in [from, to) (§3.2).
struct ViewPreference {
  double from_s = 0, to_s = 1e300;
  double l0_m = 3.0, alpha0_rad = 0.0;
  double w[4] = {1, 1, 1, 1};
};

/// CT'' as a dense grid: index k·NL·NA + i·NA + j (DESIGN.md). The α grid is centred
/// on 0 (straight behind): α_j = (j − n_half)·step for |α| <= range, so with 3° steps
/// a range of ±110° holds ±108°.
struct CTSpace {
  int steps = 0, n_l = 0, n_alpha = 0, n_half = 0;
  ObserverParams p;
  double lOf(int i) const { return p.l_min_m + i * p.l_step_m; }
  double alphaOf(int j) const { return (j - n_half) * p.alpha_step_rad; }
  int alphaIndex(double alpha) const {
    const int j = n_half + static_cast<int>(std::lround(alpha / p.alpha_step_rad));
    return j < 0 ? 0 : (j >= n_alpha ? n_alpha - 1 : j);
  }
  std::size_t index(int k, int i, int j) const {
    return (static_cast<std::size_t>(k) * n_l + i) * n_alpha + j;
  }
  std::size_t size() const { return static_cast<std::size_t>(steps) * n_l * n_alpha; }
};

CTSpace makeCTSpace(int steps, const ObserverParams& p);

/// Legality of CT'' cells, each computed once (exact: camera disk against the blocked
/// cells' squares; line of sight against every cell it touches).
class Legality {
 public:
  /// dm: when given, a segment it certifies clear needs no exact test (the result is
  /// the same: DM is conservative and the exact test decides the rest).
  Legality(const OccupancyGrid& sight, const std::vector<TargetState>& target, const CTSpace& ct,
           const DistanceMap* dm = nullptr);
  /// exact_tests: where to count the exact segment tests (nullptr: this object's own
  /// count; threads pass their own, so no counter is shared).
  bool legal(int k, int i, int j, std::size_t* exact_tests = nullptr);
  void observerAt(int k, int i, int j, double& u, double& v) const;
  /// The exact checks, also used by the audits.
  bool cameraFree(double u, double v) const;
  bool lineOfSight(double u0, double v0, double u1, double v1) const;
  /// legal() is thread-safe for distinct CT'' cells (each cell's state has one writer).
  std::size_t computed() const;
  std::size_t exactTests() const { return exact_tests_; }
  void addExactTests(std::size_t n) { exact_tests_ += n; }

 private:
  const DistanceMap* dm_;
  std::size_t exact_tests_ = 0;
  const OccupancyGrid& g_;
  ClearanceMap clear_;
  const std::vector<TargetState>& target_;
  const CTSpace& ct_;
  std::vector<uint8_t> state_;  // 0 unknown, 1 legal, 2 illegal
  std::vector<double> dir_;     // cos, sin of heading + pi + alpha per (step, alpha)

};

enum class PlannerKind { BestFirst, Optimal, Reactive };

struct CameraStep {
  int i = 0, j = 0;   ///< CT'' indices (reactive: the nearest ones)
  double l_m = 0, alpha_rad = 0;
  double u_m = 0, v_m = 0;
  double beta_rad = 0;  ///< view angle: the look direction minus the direction to the guide
  bool legal = true;  ///< reactive only may be false
};

struct CostTerms {
  double f1 = 0, f2 = 0, f3 = 0, f4 = 0;  ///< summed normalised terms (weighted by w)
  double total = 0;                        ///< summed step cost w2 f2 + w3 f3 + w4 f4
};

struct CameraPlan {
  bool found = false;
  PlannerKind kind = PlannerKind::BestFirst;
  std::vector<CameraStep> steps;   ///< one per time step when found
  std::size_t cells_visited = 0;   ///< expanded (best-first) or evaluated (optimal)
  std::size_t legality_checks = 0;
  std::size_t exact_los_tests = 0;  ///< segment tests the distance map could not settle
  CostTerms cost;
  int occluded_steps = 0, vmax_violations = 0;  ///< reactive; 0 for the others (audited)
  int fail_step = -1;              ///< first slice no reachable legal configuration sees
  double plan_s = 0;
};

/// The paper's best-first search (§3.2, equation (1)).
CameraPlan planBestFirst(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs, const DistanceMap* dm = nullptr);
/// Dynamic programming over the same CT'': the least summed step cost, or no path at all.
CameraPlan planOptimal(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs, const DistanceMap* dm = nullptr);
/// A game engine's follow camera: hold (l0, α0), pull forward along the line of sight
/// when it is blocked; no look-ahead, no v_max.
CameraPlan planReactive(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                        const std::vector<ViewPreference>& prefs);

/// The preference in force at time t (the last window containing t; defaults otherwise).
ViewPreference preferenceAt(const std::vector<ViewPreference>& prefs, double t_s, const ObserverParams& p);

/// Step cost of equation (1) without f1: w2 f2 + w3 f3 + w4 f4, normalised terms.
double stepCost(const ViewPreference& pref, const ObserverParams& p, double l, double alpha, double moved_m);

/// The view angle β (paper §3.1 post-processing): the camera looks at the guide
/// (β = 0) through a low-pass on its view direction, so small swings of the line of
/// sight do not shake the picture; β never exceeds `max_beta_rad` (keep it inside half
/// the horizontal field of view, so the guide never leaves the frame).
/// smoothing: the share of the remaining turn taken each step [Limit: (0, 1]].
void smoothViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double max_beta_rad,
                      double smoothing = 0.35);

/// Exact audit of a plan: every step legal, every move within v_max. Counts violations.
void auditCameraPlan(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan);

}  // namespace tourgen
