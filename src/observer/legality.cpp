// CT'' legality (paper §3.1): the observer's disk is free in the sight layout, and the
// segment from it to the guide touches no blocked cell. Both checks are exact against
// the grid's cell squares (touching counts as blocked), so they are the audit too.
#include <algorithm>
#include <cmath>

#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"

namespace tourgen {

CTSpace makeCTSpace(int steps, const ObserverParams& p) {
  CTSpace ct;
  ct.p = p;
  ct.steps = steps;
  ct.n_l = static_cast<int>(std::floor((p.l_max_m - p.l_min_m) / p.l_step_m + 1e-9)) + 1;
  ct.n_half = static_cast<int>(std::floor(p.alpha_range_rad / p.alpha_step_rad + 1e-9));
  ct.n_alpha = 2 * ct.n_half + 1;
  return ct;
}

Legality::Legality(const OccupancyGrid& sight, const std::vector<TargetState>& target, const CTSpace& ct,
                   const DistanceMap* dm)
    : dm_(dm), g_(sight), clear_(sight), target_(target), ct_(ct), state_(ct.size(), 0) {
  // Directions of every (step, alpha): one sin/cos each instead of one per query.
  dir_.resize(static_cast<std::size_t>(ct.steps) * ct.n_alpha * 2);
  for (int k = 0; k < ct.steps; ++k)
    for (int j = 0; j < ct.n_alpha; ++j) {
      const double a = target[k].heading_rad + M_PI + ct.alphaOf(j);
      dir_[2 * (static_cast<std::size_t>(k) * ct.n_alpha + j)] = std::cos(a);
      dir_[2 * (static_cast<std::size_t>(k) * ct.n_alpha + j) + 1] = std::sin(a);
    }
}

void Legality::observerAt(int k, int i, int j, double& u, double& v) const {
  const TargetState& t = target_[k];
  const double l = ct_.lOf(i);
  const double* d = &dir_[2 * (static_cast<std::size_t>(k) * ct_.n_alpha + j)];
  u = t.u_m + l * d[0];
  v = t.v_m + l * d[1];
}

bool Legality::cameraFree(double u, double v) const {
  const double r = std::max(ct_.p.camera_radius_m, 1e-9);
  const int i = g_.cellU(u), j = g_.cellV(v);
  if (!g_.inside(i, j)) return false;
  // The distance transform bounds the clearance from below (centre distance minus the
  // cell's diagonal): most positions need no exact test.
  const double d = clear_.centreDistance(i, j);
  if (d - g_.cell_m * 1.4142135623730951 >= r) return true;
  if (d + g_.cell_m * 1.4142135623730951 < r) return false;
  return clear_.exactClearance(u, v, r + 0.01) >= r;
}

bool Legality::lineOfSight(double u0, double v0, double u1, double v1) const {
  const OccupancyGrid& g = g_;
  const double c = g.cell_m;
  // Sphere tracing first: the distance transform bounds the clearance of any point from
  // below (centre distance minus the cell's diagonal); a disk that free lets the test
  // jump ahead by its radius. Reaching the far end proves the segment clear; where the
  // disks get small, the exact cell test below decides.
  {
    const double len = std::sqrt((u1 - u0) * (u1 - u0) + (v1 - v0) * (v1 - v0));
    double t = 0;
    for (int iter = 0; iter < 64 && t < len; ++iter) {
      const double f = len > 0 ? t / len : 0;
      const double u = u0 + f * (u1 - u0), v = v0 + f * (v1 - v0);
      const int i = g.cellU(u), j = g.cellV(v);
      if (!g.inside(i, j)) break;
      const double r = clear_.centreDistance(i, j) - c * 1.4142135623730951;
      if (r < 0.5 * c) break;
      t += r * 0.999;
    }
    if (t >= len) return true;
  }
  // Column strips the segment spans (a point on a column line touches both columns).
  const double umin = std::min(u0, u1), umax = std::max(u0, u1);
  const double fu0 = (umin - g.origin_u_m) / c, fu1 = (umax - g.origin_u_m) / c;
  int i0 = static_cast<int>(std::floor(fu0)), i1 = static_cast<int>(std::floor(fu1));
  if (fu0 == std::floor(fu0)) --i0;
  for (int i = i0; i <= i1; ++i) {
    if (i < 0 || i >= g.width) return false;  // leaves the map
    // The part of the segment inside column i: its v-range.
    const double cu0 = std::max(umin, g.origin_u_m + i * c), cu1 = std::min(umax, g.origin_u_m + (i + 1) * c);
    double va, vb;
    if (u1 == u0) {
      va = std::min(v0, v1), vb = std::max(v0, v1);
    } else {
      const double ta = (cu0 - u0) / (u1 - u0), tb = (cu1 - u0) / (u1 - u0);
      const double pa = v0 + std::clamp(ta, 0.0, 1.0) * (v1 - v0), pb = v0 + std::clamp(tb, 0.0, 1.0) * (v1 - v0);
      va = std::min(pa, pb), vb = std::max(pa, pb);
    }
    const double fv0 = (va - g.origin_v_m) / c, fv1 = (vb - g.origin_v_m) / c;
    int j0 = static_cast<int>(std::floor(fv0)), j1 = static_cast<int>(std::floor(fv1));
    if (fv0 == std::floor(fv0)) --j0;
    if (j0 < 0 || j1 >= g.height) return false;
    const uint8_t* col = g.blocked.data();
    for (int j = j0; j <= j1; ++j)
      if (col[static_cast<std::size_t>(j) * g.width + i]) return false;
  }
  return true;
}

std::size_t Legality::computed() const {
  return static_cast<std::size_t>(state_.size() - std::count(state_.begin(), state_.end(), uint8_t{0}));
}

bool Legality::legal(int k, int i, int j, std::size_t* exact_tests) {
  uint8_t& s = state_[ct_.index(k, i, j)];
  if (s) return s == 1;
  double u, v;
  observerAt(k, i, j, u, v);
  const TargetState& t = target_[k];
  bool ok = cameraFree(u, v);
  if (ok && !(dm_ && dm_->certainlyClear(u, v, t.u_m, t.v_m))) {
    ++(exact_tests ? *exact_tests : exact_tests_);
    ok = lineOfSight(u, v, t.u_m, t.v_m);
  }
  s = ok ? 1 : 2;
  return ok;
}

}  // namespace tourgen
