#include "tourgen/observer/distance_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace tourgen {

DistanceMap::DistanceMap(const OccupancyGrid& g, int bins, double max_range_m, Build how)
    : g_(g), bins_(std::max(8, bins)) {
  const auto t0 = std::chrono::steady_clock::now();
  dm_.assign(static_cast<std::size_t>(g.width) * g.height * bins_, 0);
  if (how == Build::CObstacles) buildCObstacles(max_range_m);
  else buildSphereTracing(max_range_m);
  build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void DistanceMap::buildSphereTracing(double max_range_m) {
  const OccupancyGrid& g = g_;
  const ClearanceMap cm(g);
  const double c = g.cell_m;
  const double half = M_PI / bins_;  // half the bin's width
  const double widen = std::tan(half), base = c / std::sqrt(2.0);
  const double range = std::min(max_range_m, 255.0 * c);
  const double eps = 1e-3 * c;
  // A lower bound of the clearance of any point of the map: the distance transform of
  // its cell's centre, minus the cell's diagonal (the exact value can only be larger).
  // The map's edge counts as an obstacle (the exact test fails a segment that leaves it).
  const double u_lo = g.origin_u_m, u_hi = g.origin_u_m + g.width * c;
  const double v_lo = g.origin_v_m, v_hi = g.origin_v_m + g.height * c;
  auto clearanceLow = [&](double u, double v) {
    const int i = g.cellU(u), j = g.cellV(v);
    if (!g.inside(i, j)) return 0.0;
    const double edge = std::min({u - u_lo, u_hi - u, v - v_lo, v_hi - v});
    return std::max(0.0, std::min(edge, cm.centreDistance(i, j) - c * std::sqrt(2.0)));
  };
  std::vector<double> cs(bins_), sn(bins_);
  for (int b = 0; b < bins_; ++b) cs[b] = std::cos(2 * M_PI * b / bins_), sn[b] = std::sin(2 * M_PI * b / bins_);
  auto rows = [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < g.width; ++i) {
        if (g.isBlocked(i, j)) continue;
        const double u0 = g.centreU(i), v0 = g.centreV(j);
        uint8_t* out = dm_.data() + (static_cast<std::size_t>(j) * g.width + i) * bins_;
        for (int b = 0; b < bins_; ++b) {
          double t = 0;
          for (int iter = 0; iter < 4096 && t < range; ++iter) {
            const double gap = clearanceLow(u0 + t * cs[b], v0 + t * sn[b]) - (base + t * widen) - eps;
            if (gap <= 0) break;
            t += std::max(gap / (1 + widen), 0.0);
            if (gap < 0.25 * c) break;  // close enough: stop rather than creep
          }
          // The invariant holds up to t; keep whole cells below it.
          out[b] = static_cast<uint8_t>(std::clamp(std::floor(std::min(t, range) / c), 0.0, 255.0));
        }
      }
  };
  const int threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w)
    pool.emplace_back(rows, g.height * w / threads, g.height * (w + 1) / threads);
  for (std::thread& th : pool) th.join();
}

namespace {

struct Pt {
  double x, y;
};

double cross(Pt o, Pt a, Pt b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

/// Convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Pt> hull(std::vector<Pt> p) {
  std::sort(p.begin(), p.end(), [](Pt a, Pt b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<Pt> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

}  // namespace

void DistanceMap::buildCObstacles(double max_range_m) {
  const OccupancyGrid& g = g_;
  const int W = g.width, H = g.height;
  const double c = g.cell_m;
  const int levels = static_cast<int>(std::min(255.0, std::floor(max_range_m / c)));
  // Convex parts: maximal rectangles of blocked cells (runs per row, merged downwards).
  struct Rect {
    int i0, i1, j0, j1;  // inclusive cells
  };
  std::vector<Rect> parts;
  {
    std::vector<Rect> open;
    for (int j = 0; j <= H; ++j) {
      std::vector<Rect> runs;
      for (int i = 0; j < H && i < W;) {
        if (!g.isBlocked(i, j)) {
          ++i;
          continue;
        }
        int e = i;
        while (e + 1 < W && g.isBlocked(e + 1, j)) ++e;
        runs.push_back({i, e, j, j});
        i = e + 1;
      }
      std::vector<Rect> next;
      for (Rect r : runs) {
        auto it = std::find_if(open.begin(), open.end(), [&](const Rect& o) { return o.i0 == r.i0 && o.i1 == r.i1; });
        if (it != open.end()) {
          r.j0 = it->j0;
          open.erase(it);
        }
        next.push_back(r);
      }
      for (const Rect& o : open) parts.push_back(o);
      open = next;
    }
  }
  // The map's edge is an obstacle too: a frame of cells just outside the grid.
  parts.push_back({-1, W, -1, -1});
  parts.push_back({-1, W, H, H});
  parts.push_back({-1, -1, 0, H - 1});
  parts.push_back({W, W, 0, H - 1});
  // Start with the full range everywhere, 0 in the obstacles.
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      uint8_t* out = dm_.data() + (static_cast<std::size_t>(j) * W + i) * bins_;
      std::fill(out, out + bins_, g.isBlocked(i, j) ? uint8_t{0} : static_cast<uint8_t>(levels));
    }
  const double half = M_PI / bins_;
  auto work = [&](int b0, int b1) {
    for (int b = b0; b < b1; ++b) {
      const double phi = 2 * M_PI * b / bins_;
      // The reflected sector {-t e(psi)} lies in the triangle 0, -R e(phi -+ half), R = L / cos(half).
      const double ex0 = -std::cos(phi - half) / std::cos(half), ey0 = -std::sin(phi - half) / std::cos(half);
      const double ex1 = -std::cos(phi + half) / std::cos(half), ey1 = -std::sin(phi + half) / std::cos(half);
      for (int level = levels; level >= 1; --level) {
        const double L = level * c;
        for (const Rect& r : parts) {
          // The part grown by the cell square (start points anywhere in the cell).
          const double x0 = g.origin_u_m + r.i0 * c - 0.5 * c, x1 = g.origin_u_m + (r.i1 + 1) * c + 0.5 * c;
          const double y0 = g.origin_v_m + r.j0 * c - 0.5 * c, y1 = g.origin_v_m + (r.j1 + 1) * c + 0.5 * c;
          std::vector<Pt> pts;
          for (Pt corner : {Pt{x0, y0}, Pt{x1, y0}, Pt{x1, y1}, Pt{x0, y1}})
            for (Pt t : {Pt{0, 0}, Pt{L * ex0, L * ey0}, Pt{L * ex1, L * ey1}})
              pts.push_back({corner.x + t.x, corner.y + t.y});
          const std::vector<Pt> poly = hull(pts);
          // Cells whose centre lies in the C-obstacle get the free length L - cell.
          double py0 = 1e300, py1 = -1e300;
          for (const Pt& p : poly) py0 = std::min(py0, p.y), py1 = std::max(py1, p.y);
          const int j0 = std::max(0, static_cast<int>(std::ceil((py0 - g.origin_v_m) / c - 0.5)));
          const int j1 = std::min(H - 1, static_cast<int>(std::floor((py1 - g.origin_v_m) / c - 0.5)));
          for (int j = j0; j <= j1; ++j) {
            const double y = g.centreV(j);
            double xa = 1e300, xb = -1e300;
            for (std::size_t k = 0, n = poly.size(); k < n; ++k) {
              const Pt& a = poly[k];
              const Pt& e = poly[(k + 1) % n];
              if ((a.y <= y && e.y >= y) || (e.y <= y && a.y >= y)) {
                if (a.y == e.y) {
                  xa = std::min({xa, a.x, e.x}), xb = std::max({xb, a.x, e.x});
                } else {
                  const double x = a.x + (y - a.y) / (e.y - a.y) * (e.x - a.x);
                  xa = std::min(xa, x), xb = std::max(xb, x);
                }
              }
            }
            if (xa > xb) continue;
            const int i0 = std::max(0, static_cast<int>(std::ceil((xa - g.origin_u_m) / c - 0.5)));
            const int i1 = std::min(W - 1, static_cast<int>(std::floor((xb - g.origin_u_m) / c - 0.5)));
            for (int i = i0; i <= i1; ++i) {
              uint8_t& d = dm_[(static_cast<std::size_t>(j) * W + i) * bins_ + b];
              d = std::min<uint8_t>(d, static_cast<uint8_t>(level - 1));
            }
          }
        }
      }
    }
  };
  const int threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w) pool.emplace_back(work, bins_ * w / threads, bins_ * (w + 1) / threads);
  for (std::thread& th : pool) th.join();
}

double DistanceMap::freeDistance(double u, double v, double angle) const {
  const int i = g_.cellU(u), j = g_.cellV(v);
  if (!g_.inside(i, j)) return 0;
  double a = std::fmod(angle, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  const int b = static_cast<int>(std::lround(a / (2 * M_PI) * bins_)) % bins_;
  return dm_[(static_cast<std::size_t>(j) * g_.width + i) * bins_ + b] * g_.cell_m;
}

bool DistanceMap::certainlyClear(double u0, double v0, double u1, double v1) const {
  const double len = std::hypot(u1 - u0, v1 - v0);
  return len <= freeDistance(u0, v0, std::atan2(v1 - v0, u1 - u0));
}

}  // namespace tourgen
