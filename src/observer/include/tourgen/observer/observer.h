#pragma once
// The intelligent observer (paper §3–4): a camera that keeps the guide in view, planned in
// the configuration-time space CT''(t, l, α). The observer stands at
//   guide + l · (cos(θ + π + α), sin(θ + π + α))      (map frame, θ = guide heading)
// and is legal when its disk is free in the sight layout, inside the map, and the
// segment from it to the guide is clear in the sight layout. Moves go from slice k to
// k + 1 with |Δl index|, |Δα index| <= 1 and a world-space speed <= v_max.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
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

/// The largest CT'' the planners take (best-first packs an index into 32 bits).
constexpr std::size_t kMaxCTCells = (std::size_t{1} << 32) - 1;

/// What the planners ask of the sight layout, built once per layout and camera radius:
/// per cell, whether the camera's disk is certainly free, certainly not, or needs the
/// exact test (from the distance transform, the map's edge counted as a wall); the exact
/// tests themselves; and, optionally, the distance map for lines of sight.
class SightIndex {
 public:
  SightIndex(const OccupancyGrid& sight, double camera_radius_m, const DistanceMap* dm = nullptr);
  const OccupancyGrid& grid() const { return g_; }
  const DistanceMap* distanceMap() const { return dm_; }
  double cameraRadius() const { return r_; }
  double buildSeconds() const { return build_s_; }
  /// Exact: the camera's disk at (u, v) touches no blocked cell and stays inside the map.
  bool cameraFree(double u, double v) const;
  /// Exact: the segment touches no blocked cell square and stays inside the map (the
  /// direct segment-against-grid test, no distance map).
  bool lineOfSight(double u0, double v0, double u1, double v1) const;
  /// Exact: how far the ray from (u, v) along the unit vector (du, dv) stays clear of
  /// every blocked cell square and inside the map, up to max_len [m] (0 when the start
  /// is outside the map). A segment from (u, v) along it is clear iff shorter than this.
  double freeLength(double u_m, double v_m, double du, double dv, double max_len_m) const;
  /// Per cell (j * width + i): 0 the disk is certainly blocked, 1 certainly free, 2 ask
  /// cameraFree.
  uint8_t cameraClass(std::size_t cell) const { return camera_[cell]; }

 private:
  const OccupancyGrid& g_;
  double r_;
  const DistanceMap* dm_;
  ClearanceMap clear_;
  std::vector<uint8_t> camera_;
  double build_s_ = 0;
};

/// Legality of CT'' cells (exact: camera disk against the blocked cells' squares; line
/// of sight against every cell it touches; the distance map only settles segments it
/// certifies, so the answer is the same with or without it).
class Legality {
 public:
  Legality(const SightIndex& sight, const std::vector<TargetState>& target, const CTSpace& ct);
  /// Computes the cell's legality; exact_tests counts the exact tests the distance map
  /// could not spare (segment tests without it; with it, exact rays cast from the guide,
  /// one per (step, alpha) at most). Threads pass their own counter.
  bool evaluate(int k, int i, int j, std::size_t* exact_tests) const;
  bool legal(int k, int i, int j) const {
    std::size_t exact = 0;
    return evaluate(k, i, j, &exact);
  }
  void observerAt(int k, int i, int j, double& u, double& v) const {
    const double l = ct_.lOf(i);
    u = target_[k].u_m + l * dir_u(k, j);
    v = target_[k].v_m + l * dir_v(k, j);
  }
  /// The unit vector from the guide to the camera at (k, alpha index j).
  double dir_u(int k, int j) const { return -(ch_[k] * ca_[j] - sh_[k] * sa_[j]); }
  double dir_v(int k, int j) const { return -(sh_[k] * ca_[j] + ch_[k] * sa_[j]); }
  const SightIndex& sight() const { return s_; }

 private:
  const SightIndex& s_;
  const std::vector<TargetState>& target_;
  const CTSpace& ct_;
  double inv_cell_;
  std::vector<double> ch_, sh_, ca_, sa_;  // cos, sin of the guide's heading per step; of alpha per index
  std::vector<double> bin_h_, bin_a_;      // the line of sight's direction in distance-map bins
  // With a distance map: the exact free length of the ray from the guide per (step,
  // alpha), -1 until needed (atomic: threads may fill the same entry with the same value).
  std::unique_ptr<std::atomic<double>[]> ray_;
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

/// The paper's best-first search (§3.2, equation (1)): f = w1 f1 + w2 f2 + w3 f3 + w4 f4
/// with f1 = t_e - t in time steps, as the paper writes it, and f2..f4 normalised to [0, 1].
CameraPlan planBestFirst(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                         const std::vector<ViewPreference>& prefs);
CameraPlan planOptimal(const SightIndex& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                       const std::vector<ViewPreference>& prefs);
/// The same, building the SightIndex for the call.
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
/// framing_rad: the β aimed at (the guide sits that far right of the frame's centre)
/// [Limit: |framing| <= max_beta].
void smoothViewAngles(CameraPlan& plan, const std::vector<TargetState>& target, double max_beta_rad,
                      double smoothing = 0.35, double framing_rad = 0);

/// Where a camera at (cam_u, cam_v) with view angle β looks, in the map plane: along the
/// direction to the guide turned by β, as far away as the guide (at least min_distance_m).
/// camera.csv, the frames and the VRML/X3D export all aim this way.
void lookPoint(double cam_u, double cam_v, double guide_u, double guide_v, double beta_rad, double& u, double& v,
               double min_distance_m = 0);

/// Exact audit of a plan: every step legal, every move within v_max. Counts violations.
void auditCameraPlan(const OccupancyGrid& sight, const std::vector<TargetState>& target, const ObserverParams& p,
                     CameraPlan& plan);

}  // namespace tourgen
