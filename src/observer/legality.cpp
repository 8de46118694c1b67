// CT'' legality (paper §3.1): the observer's disk is free in the sight layout, and the
// segment from it to the guide touches no blocked cell. Both checks are exact against
// the grid's cell squares (touching counts as blocked), so they are the audit too.
#include <algorithm>
#include <cmath>

#include "tourgen/observer/observer.h"

namespace tourgen {

CTSpace makeCTSpace(int steps, const ObserverParams& p) {
  CTSpace ct;
  ct.p = p;
  ct.steps = steps;
  ct.n_l = static_cast<int>(std::floor((p.l_max_m - p.l_min_m) / p.l_step_m + 1e-9)) + 1;
  ct.n_alpha = static_cast<int>(std::floor(2 * p.alpha_range_rad / p.alpha_step_rad + 1e-9)) + 1;
  return ct;
}

Legality::Legality(const OccupancyGrid& sight, const std::vector<TargetState>& target, const CTSpace& ct)
    : g_(sight), clear_(sight), target_(target), ct_(ct), state_(ct.size(), 0) {}

void Legality::observerAt(int k, int i, int j, double& u, double& v) const {
  const TargetState& t = target_[k];
  const double a = t.heading_rad + M_PI + ct_.alphaOf(j), l = ct_.lOf(i);
  u = t.u_m + l * std::cos(a);
  v = t.v_m + l * std::sin(a);
}

bool Legality::cameraFree(double u, double v) const {
  const double r = ct_.p.camera_radius_m;
  return clear_.exactClearance(u, v, r + 0.01) >= std::max(r, 1e-9);
}

bool Legality::lineOfSight(double u0, double v0, double u1, double v1) const {
  const OccupancyGrid& g = g_;
  const double c = g.cell_m;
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

bool Legality::legal(int k, int i, int j) {
  uint8_t& s = state_[ct_.index(k, i, j)];
  if (s) return s == 1;
  ++computed_;
  double u, v;
  observerAt(k, i, j, u, v);
  const TargetState& t = target_[k];
  const bool ok = cameraFree(u, v) && lineOfSight(u, v, t.u_m, t.v_m);
  s = ok ? 1 : 2;
  return ok;
}

}  // namespace tourgen
