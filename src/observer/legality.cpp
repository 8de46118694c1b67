// CT'' legality (paper §3.1): the observer's disk is free in the sight layout, and the
// segment from it to the guide touches no blocked cell. Both checks are exact against
// the grid's cell squares (touching counts as blocked, so does leaving the map); the
// per-cell camera classes and the distance map only answer what they can prove.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tourgen/base/threads.h"
#include "tourgen/observer/distance_map.h"
#include "tourgen/observer/observer.h"

#include "sight_profiles.h"

namespace tourgen {

CTSpace makeCTSpace(int steps, const ObserverParams& p) {
  CTSpace ct;
  ct.p = p;
  ct.steps = steps;
  ct.n_l = static_cast<int>(std::floor((p.l_max_m - p.l_min_m) / p.l_step_m + 1e-9)) + 1;
  ct.n_half = static_cast<int>(std::floor(p.alpha_range_rad / p.alpha_step_rad + 1e-9));
  ct.n_alpha = 2 * ct.n_half + 1;
  ct.n_h = p.h_max_m > p.h_min_m ? static_cast<int>(std::floor((p.h_max_m - p.h_min_m) / p.h_step_m + 1e-9)) + 1 : 1;
  return ct;
}

SightIndex::SightIndex(const OccupancyGrid& sight, double camera_radius_m, const DistanceMap* dm)
    : g_(sight), r_(std::max(camera_radius_m, 1e-9)), dm_(dm) {
  const auto t0 = std::chrono::steady_clock::now();
  const ClearanceMap clear(sight);
  const int W = g_.width, H = g_.height;
  const double c = g_.cell_m, half_diag = c * std::sqrt(0.5);
  camera_.resize(static_cast<std::size_t>(W) * H);
  inParts(H, workerThreads(4), 64, [&](int, int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < W; ++i) {
        // For any point of the cell: clearance >= centre distance - both half diagonals,
        // and <= centre distance + one (the nearest blocked centre lies in its square);
        // the map's edge is at least the cell's distance in whole cells away.
        const double d = clear.centreDistance(i, j);
        const double edge = std::min({i, W - 1 - i, j, H - 1 - j}) * c;
        const std::size_t cell = static_cast<std::size_t>(j) * W + i;
        if (g_.blocked[cell] || d + half_diag < r_) camera_[cell] = 0;
        else if (std::min(d - 2 * half_diag, edge) >= r_) camera_[cell] = 1;
        else camera_[cell] = 2;
      }
  });
  build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool SightIndex::cameraFree(double u, double v) const {
  if (!g_.inside(g_.cellU(u), g_.cellV(v))) return false;
  return exactClearance(g_, u, v, r_ + 0.01) >= r_;
}

bool SightIndex::bodyFree3d(double u, double v, double h) const {
  const double y = columns_->floor_y_m + h;
  return bodyFree(*columns_, u, -v, r_, y - r_, y + r_);
}

const std::vector<uint64_t>& SightIndex::nearLevels(int reach) const {
  const std::lock_guard<std::mutex> lock(near_mutex_);
  auto found = near_levels_.find(reach);
  if (found != near_levels_.end()) return found->second;
  const HeightColumns& c = *columns_;
  const int W = c.frame.width, H = c.frame.height, words = c.words;
  std::vector<uint64_t> rows(static_cast<std::size_t>(W) * H * words, 0), near(rows.size(), 0);
  // A separable OR: along u within reach, then along v.
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      for (int q = std::max(0, i - reach); q <= std::min(W - 1, i + reach); ++q)
        for (int w = 0; w < words; ++w) rows[(static_cast<std::size_t>(j) * W + i) * words + w] |= c.bits[c.cellWord(q, j) + w];
  for (int j = 0; j < H; ++j)
    for (int q = std::max(0, j - reach); q <= std::min(H - 1, j + reach); ++q)
      for (int i = 0; i < W; ++i)
        for (int w = 0; w < words; ++w)
          near[(static_cast<std::size_t>(j) * W + i) * words + w] |= rows[(static_cast<std::size_t>(q) * W + i) * words + w];
  return near_levels_.emplace(reach, std::move(near)).first->second;
}

bool SightIndex::sight3d(double u, double v, double h, double gu, double gv) const {
  const double floor = columns_->floor_y_m;
  const WorldPoint eye{u, floor + h, -v};
  return sightLineClear(*columns_, eye, {gu, floor + chest_m_, -gv}) &&
         sightLineClear(*columns_, eye, {gu, floor + head_m_, -gv});
}

bool SightIndex::lineOfSight(double u0, double v0, double u1, double v1) const {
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

double SightIndex::freeLength(double u0, double v0, double du, double dv, double max_len) const {
  // Column by column in the order the ray crosses them; in each, the cells its v-range
  // touches in the order it meets them. The first blocked one gives the contact.
  const OccupancyGrid& g = g_;
  const double c = g.cell_m;
  const double U0 = g.origin_u_m, V0 = g.origin_v_m, U1 = U0 + g.width * c, V1 = V0 + g.height * c;
  if (!(u0 > U0 && u0 < U1 && v0 > V0 && v0 < V1)) return 0;
  // Where the ray reaches the map's edge (touching it counts as leaving).
  double t_end = max_len;
  if (du > 0) t_end = std::min(t_end, (U1 - u0) / du);
  if (du < 0) t_end = std::min(t_end, (U0 - u0) / du);
  if (dv > 0) t_end = std::min(t_end, (V1 - v0) / dv);
  if (dv < 0) t_end = std::min(t_end, (V0 - v0) / dv);
  const double inv_c = 1 / c;
  const double fu0 = (u0 - U0) * inv_c, fu1 = (u0 + t_end * du - U0) * inv_c;
  // Columns touched: a point on a column line touches both columns.
  auto columns = [](double a, double b, int& lo, int& hi) {
    lo = static_cast<int>(std::floor(std::min(a, b))), hi = static_cast<int>(std::floor(std::max(a, b)));
    if (std::min(a, b) == std::floor(std::min(a, b))) --lo;
  };
  int ilo, ihi;
  columns(fu0, fu1, ilo, ihi);
  ilo = std::max(ilo, 0), ihi = std::min(ihi, g.width - 1);
  const int istep = du >= 0 ? 1 : -1;
  const int ifirst = du >= 0 ? ilo : ihi, ilast = du >= 0 ? ihi : ilo;
  for (int i = ifirst;; i += istep) {
    // The ray's t-range inside column i (closed), clipped to [0, t_end].
    double ta = 0, tb = t_end;
    if (du != 0) {
      const double ua = U0 + i * c, ub = ua + c;
      double t0 = (ua - u0) / du, t1 = (ub - u0) / du;
      if (t0 > t1) std::swap(t0, t1);
      ta = std::max(ta, t0), tb = std::min(tb, t1);
    }
    if (ta <= tb) {
      const double fva = (v0 + ta * dv - V0) * inv_c, fvb = (v0 + tb * dv - V0) * inv_c;
      int jlo, jhi;
      columns(fva, fvb, jlo, jhi);
      jlo = std::max(jlo, 0), jhi = std::min(jhi, g.height - 1);
      const int jstep = dv >= 0 ? 1 : -1;
      const uint8_t* b = g.blocked.data() + i;
      for (int j = dv >= 0 ? jlo : jhi; dv >= 0 ? j <= jhi : j >= jlo; j += jstep) {
        if (!b[static_cast<std::size_t>(j) * g.width]) continue;
        // First contact with cell (i, j): where v reaches its near edge, not before ta.
        double t = ta;
        if (dv > 0) t = std::max(t, (V0 + j * c - v0) / dv);
        if (dv < 0) t = std::max(t, (V0 + (j + 1) * c - v0) / dv);
        return std::max(0.0, std::min(t, t_end));
      }
    }
    if (i == ilast) break;
  }
  return t_end;
}

Legality::Legality(const SightIndex& sight, const std::vector<TargetState>& target, const CTSpace& ct)
    : s_(sight), target_(target), ct_(ct), inv_cell_(1 / sight.grid().cell_m) {
  // One sin/cos per step and per alpha instead of one per query: the camera's direction
  // from the guide is heading + pi + alpha, the line of sight's is heading + alpha.
  const DistanceMap* dm = sight.distanceMap();
  const double bins = dm ? dm->bins() : 0, per_rad = bins / (2 * M_PI);  // no map: bins unused
  ch_.resize(ct.steps), sh_.resize(ct.steps), bin_h_.resize(ct.steps);
  for (int k = 0; k < ct.steps; ++k) {
    const double h = target[k].heading_rad;
    ch_[k] = std::cos(h), sh_[k] = std::sin(h);
    const double b = dm ? std::fmod(h * per_rad, bins) : 0;
    bin_h_[k] = b < 0 ? b + bins : b;  // [0, bins)
  }
  if (sight.columns()) {
    profiles_ = std::make_unique<SightProfiles>(*sight.columns(), static_cast<std::size_t>(ct.steps) * ct.n_alpha);
    buildBodyMasks();
  }
  if (sight.exactRays() && !sight.columns()) {
    const std::size_t n = static_cast<std::size_t>(ct.steps) * ct.n_alpha;
    ray_.reset(new std::atomic<double>[n]);
    for (std::size_t q = 0; q < n; ++q) ray_[q].store(-1.0, std::memory_order_relaxed);
  }
  ca_.resize(ct.n_alpha), sa_.resize(ct.n_alpha), bin_a_.resize(ct.n_alpha);
  for (int j = 0; j < ct.n_alpha; ++j) {
    const double a = ct.alphaOf(j);
    ca_[j] = std::cos(a), sa_[j] = std::sin(a);
    bin_a_[j] = a * per_rad + bins + 0.5;  // >= 0.5: |alpha| <= pi; + 0.5 rounds
  }
}

Legality::~Legality() = default;

void Legality::buildBodyMasks() {
  const HeightColumns& c = *s_.columns();
  const OccupancyGrid& g = c.frame;
  const double half_move = 0.5 * ct_.p.v_max_mps * ct_.p.dt_s, r = s_.cameraRadius();
  move_radius_m_ = std::sqrt(r * r + half_move * half_move) + 1e-9;
  words_ = c.words;
  // Each level's body [h − r, h + r] as the columns' rule gives it (heightRangeLevels):
  // blocked whatever the cells hold, free, or the levels no cell near the body may hold.
  body_range_.assign(ct_.n_h, HeightRange::Free);
  body_mask_.assign(static_cast<std::size_t>(ct_.n_h) * 2, 0);
  for (int h = 0; h < ct_.n_h; ++h) {
    const double y = c.floor_y_m + ct_.hOf(h);
    body_range_[h] = heightRangeLevels(c, y - r, y + r, &body_mask_[static_cast<std::size_t>(h) * 2]);
  }
  // Per cell: the levels of every cell whose square comes within the move radius of the
  // cell's square (whole cells: the reach covers the radius from any point of the cell).
  near_levels_ = &s_.nearLevels(static_cast<int>(std::ceil(move_radius_m_ / g.cell_m)) + 1);
}

bool Legality::bodyLevels(int k, int i, int j, uint64_t levels[2]) const {
  double u, v;
  observerAt(k, i, j, u, v);
  return levelsNear(*s_.columns(), u, -v, move_radius_m_, levels);
}

bool Legality::bodyFreeAt(const uint64_t levels[2], bool on_grid, int h) const {
  if (!on_grid || body_range_[h] == HeightRange::Blocked) return false;
  if (body_range_[h] == HeightRange::Free) return true;
  const uint64_t* body = &body_mask_[static_cast<std::size_t>(h) * 2];
  for (int w = 0; w < words_; ++w)
    if (levels[w] & body[w]) return false;
  return true;
}

bool Legality::sightAt(int k, int i, int j, int h, std::size_t* exact_tests) const {
  if (!moversAllow(k, i, j, h, false, true)) return false;
  ++*exact_tests;
  const std::size_t q = static_cast<std::size_t>(k) * ct_.n_alpha + j;
  if (sweep_rays_) prepare(k, j, j);
  if (!mask_ready_.empty() && mask_ready_[q]) {
    const int row = h * ct_.n_l + i;
    return (sight_masks_[q * mask_words_ + (row >> 6)] >> (row & 63)) & 1u;
  }
  if (!profiles_->built(q))
    profiles_->build(q, target_[k].u_m, target_[k].v_m, dir_u(k, j), dir_v(k, j), ct_.p.l_max_m + s_.grid().cell_m);
  return profiles_->clearBoth(q, ct_.lOf(i), ct_.hOf(h), s_.chestHeight(), s_.headHeight());
}

bool Legality::bodyAt(int k, int i, int j, int h) const {
  double u, v;
  observerAt(k, i, j, u, v);
  const HeightColumns& c = *s_.columns();
  const OccupancyGrid& g = c.frame;
  const double fu = (u - g.origin_u_m) * inv_cell_, fv = (v - g.origin_v_m) * inv_cell_;
  if (!(fu >= 0 && fv >= 0 && fu < g.width && fv < g.height)) return false;
  const std::size_t cell = static_cast<std::size_t>(static_cast<int>(fv)) * g.width + static_cast<int>(fu);
  // Nothing occupied near the cell at the body's levels (a square reach of whole cells
  // covers the radius from any point of it) and the disk well inside the grid: free without
  // gathering the disk's own cells; otherwise bodyFree's answer, from those cells.
  if (body_range_[h] == HeightRange::Blocked || !moversAllow(k, i, j, h, true, false)) return false;
  const double R = move_radius_m_;
  const bool away_from_edge = u - R > g.origin_u_m && u + R < g.origin_u_m + g.width * g.cell_m &&
                              v - R > g.origin_v_m && v + R < g.origin_v_m + g.height * g.cell_m;
  if (away_from_edge && bodyFreeAt(&(*near_levels_)[cell * words_], true, h)) return true;
  uint64_t levels[2];
  return bodyFreeAt(levels, levelsNear(c, u, -v, R, levels), h);
}

void Legality::prepare(int k, int j0, int j1) const {
  buildRays(k, j0, j1);
  decideRays(k, j0, j1);
}

void Legality::buildRays(int k, int j0, int j1) const {
  if (!profiles_) return;
  if (mask_ready_.empty()) {
    mask_words_ = (ct_.rows() + 63) / 64;
    mask_ready_.assign(static_cast<std::size_t>(ct_.steps) * ct_.n_alpha, 0);
    sight_masks_.assign(mask_ready_.size() * mask_words_, 0);
  }
  for (int j = j0; j <= j1; ++j) {
    const std::size_t q = static_cast<std::size_t>(k) * ct_.n_alpha + j;
    if (!profiles_->built(q))
      profiles_->build(q, target_[k].u_m, target_[k].v_m, dir_u(k, j), dir_v(k, j), ct_.p.l_max_m + s_.grid().cell_m);
  }
}

void Legality::decideRays(int k, int j0, int j1) const {
  if (!profiles_) return;
  for (int j = j0; j <= j1; ++j) {
    const std::size_t q = static_cast<std::size_t>(k) * ct_.n_alpha + j;
    if (mask_ready_[q]) continue;
    profiles_->clearAll(q, ct_.lOf(0), ct_.p.l_step_m, ct_.n_l, ct_.hOf(0), ct_.p.h_step_m, ct_.n_h, s_.chestHeight(),
                        s_.headHeight(), &sight_masks_[q * mask_words_]);
    mask_ready_[q] = 1;
  }
}

namespace {

/// b's frame: along its heading, across it.
void toBody(const MovingBody& b, double u, double v, double& a, double& c) {
  const double du = u - b.u_m, dv = v - b.v_m;
  a = du * b.cos_h + dv * b.sin_h, c = -du * b.sin_h + dv * b.cos_h;
}

}  // namespace

double movingBodyDistance(const MovingBody& b, double u_m, double v_m) {
  if (b.round) return std::max(0.0, std::hypot(u_m - b.u_m, v_m - b.v_m) - b.half_length_m);
  double a, c;
  toBody(b, u_m, v_m, a, c);
  return std::hypot(std::max(0.0, std::fabs(a) - b.half_length_m), std::max(0.0, std::fabs(c) - b.half_width_m));
}

bool segmentHitsMovingBody(double u0, double v0, double y0, double u1, double v1, double y1, const MovingBody& b) {
  double s0 = 0, s1 = 1;  // the part of the segment over the footprint, by its parameter
  if (b.round) {
    // |P(s) − D|² < R² on s in [0, 1]: a quadratic's interval.
    const double du = u1 - u0, dv = v1 - v0, cu = u0 - b.u_m, cv = v0 - b.v_m;
    const double qa = du * du + dv * dv, qb = 2 * (cu * du + cv * dv), qc = cu * cu + cv * cv - b.half_length_m * b.half_length_m;
    if (qa < 1e-18) {
      if (qc >= 0) return false;
    } else {
      const double disc = qb * qb - 4 * qa * qc;
      if (disc <= 0) return false;
      const double root = std::sqrt(disc);
      s0 = std::max(0.0, (-qb - root) / (2 * qa)), s1 = std::min(1.0, (-qb + root) / (2 * qa));
      if (s0 >= s1) return false;
    }
  } else {
    // Slabs along and across the box: the open interval strictly inside both.
    double a0, c0, a1, c1;
    toBody(b, u0, v0, a0, c0);
    toBody(b, u1, v1, a1, c1);
    const double p0[2] = {a0, c0}, p1[2] = {a1, c1}, half[2] = {b.half_length_m, b.half_width_m};
    for (int q = 0; q < 2; ++q) {
      const double d = p1[q] - p0[q];
      if (std::fabs(d) < 1e-15) {
        if (std::fabs(p0[q]) >= half[q]) return false;
        continue;
      }
      double ta = (-half[q] - p0[q]) / d, tb = (half[q] - p0[q]) / d;
      if (ta > tb) std::swap(ta, tb);
      s0 = std::max(s0, ta), s1 = std::min(s1, tb);
      if (s0 >= s1) return false;
    }
  }
  // The height is linear in s: its least value over [s0, s1] is at one end.
  return std::min(y0 + s0 * (y1 - y0), y0 + s1 * (y1 - y0)) < b.top_m;
}

bool Legality::moversAllow(int k, int i, int j, int h, bool body, bool sight) const {
  const MovingObstacles* m = s_.movers();
  if (!m || k < 0 || k >= m->steps()) return true;
  double u, v;
  observerAt(k, i, j, u, v);
  const double y = ct_.hOf(h), r = s_.cameraRadius();
  const double grown = r + 0.5 * ct_.p.v_max_mps * ct_.p.dt_s;
  const TargetState& t = target_[k];
  for (std::size_t q = m->first[static_cast<std::size_t>(k)]; q < m->first[static_cast<std::size_t>(k) + 1]; ++q) {
    const MovingBody& b = m->bodies[q];
    if (body && y - r < b.top_m && movingBodyDistance(b, u, v) < grown) return false;
    if (sight && (segmentHitsMovingBody(u, v, y, t.u_m, t.v_m, s_.chestHeight(), b) ||
                  segmentHitsMovingBody(u, v, y, t.u_m, t.v_m, s_.headHeight(), b)))
      return false;
  }
  return true;
}

bool Legality::evaluate(int k, int i, int j, std::size_t* exact_tests, int h) const {
  // In 3D: the body at its level, then the lines of sight to the guide's chest and head
  // along the (k, j) ray's profile (each a walk of the cells it crosses); both see the movers.
  if (profiles_) return bodyAt(k, i, j, h) && sightAt(k, i, j, h, exact_tests);
  return evaluateStatic(k, i, j, exact_tests) && moversAllow(k, i, j, h, true, true);
}

bool Legality::evaluateStatic(int k, int i, int j, std::size_t* exact_tests) const {
  double u, v;
  observerAt(k, i, j, u, v);
  const OccupancyGrid& g = s_.grid();
  const double fu = (u - g.origin_u_m) * inv_cell_, fv = (v - g.origin_v_m) * inv_cell_;
  if (!(fu >= 0 && fv >= 0 && fu < g.width && fv < g.height)) return false;
  const std::size_t cell = static_cast<std::size_t>(static_cast<int>(fv)) * g.width + static_cast<int>(fu);
  const uint8_t cls = s_.cameraClass(cell);
  if (cls == 0 || (cls == 2 && !s_.cameraFree(u, v))) return false;
  const TargetState& t = target_[k];
  if (const DistanceMap* dm = s_.distanceMap()) {
    // The distance map's bin of the direction from the camera to the guide.
    int bin = static_cast<int>(bin_h_[k] + bin_a_[j]);  // in [0, 3 bins)
    if (bin >= dm->bins()) bin -= dm->bins();
    if (bin >= dm->bins()) bin -= dm->bins();
    if (dm->freeUnits(cell, bin) * dm->unitMetres() >= ct_.lOf(i)) return true;
  }
  if (!ray_) {
    ++*exact_tests;
    return s_.lineOfSight(u, v, t.u_m, t.v_m);
  }
  // With the distance map or exact rays: one exact ray from the guide per (step, alpha)
  // serves every l (the camera lies on it), cached; a tiny margin keeps rounding on the safe side.
  std::atomic<double>& r = ray_[static_cast<std::size_t>(k) * ct_.n_alpha + j];
  double free = r.load(std::memory_order_relaxed);
  if (free < 0) {
    ++*exact_tests;
    free = s_.freeLength(t.u_m, t.v_m, dir_u(k, j), dir_v(k, j), ct_.p.l_max_m + g.cell_m);
    r.store(free, std::memory_order_relaxed);
  }
  return ct_.lOf(i) <= free - 1e-9;
}

}  // namespace tourgen
