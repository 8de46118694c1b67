// The distance map of the paper's §4.2, built two ways (distance_map.h): a rotated sweep of
// free runs (ours), and the paper's C-obstacles of a segment robot (Lozano-Pérez, "Spatial
// planning: a configuration space approach", 1983), grown to be conservative per cell and bin.
#include "tourgen/observer/distance_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "tourgen/base/threads.h"

namespace tourgen {

DistanceMap::DistanceMap(const OccupancyGrid& g, int bins, double max_range_m, Build how)
    : g_(g), bins_(std::max(8, bins)) {
  const auto t0 = std::chrono::steady_clock::now();
  const double range_m = std::max(max_range_m, g.cell_m);
  unit_m_ = range_m / 255;
  plane_ = static_cast<std::size_t>(g.width) * g.height;
  dm_.assign(static_cast<std::size_t>(g.width) * g.height * bins_, 0);
  if (how == Build::CObstacles) buildCObstacles(range_m);
  else buildSweep(range_m);
  build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

/// What one orientation's queries need, as plain values (the hot loop stores bytes,
/// which may alias anything reached through references).
struct StripQuery {
  const uint8_t* blocked;
  int W, H, NY, k_max;
  double c, rho, cs, sn, x0, y0, inv_sin, inv_unit, range_m, eps;
};

/// One raster column's free runs from its neighbour's: 0 where blocked, one more elsewhere.
void extendRuns(const uint8_t* __restrict blocked, const uint16_t* __restrict from, uint16_t* __restrict to, int n) {
  for (int y = 0; y < n; ++y) {
    const uint16_t r = static_cast<uint16_t>(from[y] + (from[y] < 65535));
    to[y] = blocked[y] ? 0 : r;
  }
}

/// Every free cell's distance along +x' (runs counted forwards, into out_f) and, when
/// out_b is given, along -x' (runs counted backwards): the longest strip, K raster rows
/// either side of the cell's row, that is free for its whole length and at least as wide
/// as the bin's rays spread over it. Both directions in one pass (two independent chains).
template <bool kBoth>
void stripQueries(const StripQuery q, const uint16_t* __restrict run_f, const uint16_t* __restrict run_b,
                  uint8_t* __restrict out_f, uint8_t* __restrict out_b) {
  const double ext = 0.5 * q.c * (std::fabs(q.cs) + std::fabs(q.sn));  // the square's half extent in x' and y'
  const double inv_rho = 1 / q.rho, rho = q.rho;
  for (int j = 0; j < q.H; ++j) {
    // The centre of cell (0, j) in the raster's frame; then one cell step along u.
    double x = 0.5 * q.c * q.cs + (j + 0.5) * q.c * q.sn - q.x0, y = -0.5 * q.c * q.sn + (j + 0.5) * q.c * q.cs - q.y0;
    const std::size_t row = static_cast<std::size_t>(j) * q.W;
    for (int i = 0; i < q.W; ++i, x += q.c * q.cs, y -= q.c * q.sn) {
      if (q.blocked[row + i]) continue;
      const int Yp = static_cast<int>(y * inv_rho);  // x, y > 0: truncation is floor
      const double fy = y - Yp * rho;
      // Rows Yp-K .. Yp+K hold every point within K rho + edge of the centre laterally
      // (edge <= 0, so K = 0 never helps).
      const double edge = std::min(fy, rho - fy) - ext;
      const int Xf = static_cast<int>((x - ext) * inv_rho), Xb = static_cast<int>((x + ext) * inv_rho);
      // A free run n covers x' up to (Xf + n) rho forwards, down to (Xb - n + 1) rho backwards.
      const double off_f = x + ext - Xf * rho, off_b = (Xb + 1) * rho - x + ext;
      const uint16_t* rf = run_f + static_cast<std::size_t>(Xf) * q.NY + Yp;
      const uint16_t* rb = run_b + static_cast<std::size_t>(Xb) * q.NY + Yp;
      double best_f = 0, best_b = 0;
      int nf = rf[0], nb = kBoth ? rb[0] : 0;
      for (int K = 1; K <= q.k_max; ++K) {
        const double width = (K * rho + edge) * q.inv_sin;
        nf = std::min<int>(nf, std::min(rf[-K], rf[K]));
        best_f = std::max(best_f, std::min(width, nf * rho - off_f));
        if (kBoth) {
          nb = std::min<int>(nb, std::min(rb[-K], rb[K]));
          best_b = std::max(best_b, std::min(width, nb * rho - off_b));
        }
        // Once the runs are shorter than the strips are wide, wider strips cannot help.
        if (nf * rho - off_f <= width && (!kBoth || nb * rho - off_b <= width)) break;
      }
      const double uf = std::min(best_f - q.eps, q.range_m) * q.inv_unit;
      out_f[row + i] = uf > 0 ? static_cast<uint8_t>(std::min(255.0, uf)) : 0;
      if (kBoth) {
        const double ub = std::min(best_b - q.eps, q.range_m) * q.inv_unit;
        out_b[row + i] = ub > 0 ? static_cast<uint8_t>(std::min(255.0, ub)) : 0;
      }
    }
  }
}

/// A rectangle of grid cells, inclusive.
struct CellBox {
  int i0, i1, j0, j1;
};

/// The blocked cells with a free 4-neighbour, as rectangles: horizontal runs, and single
/// cells stacked into vertical runs.
std::vector<CellBox> borderBoxes(const OccupancyGrid& g) {
  const int W = g.width, H = g.height;
  std::vector<CellBox> boxes;
  auto border = [&](int i, int j) {
    return g.isBlocked(i, j) && ((i > 0 && !g.isBlocked(i - 1, j)) || (i + 1 < W && !g.isBlocked(i + 1, j)) ||
                                 (j > 0 && !g.isBlocked(i, j - 1)) || (j + 1 < H && !g.isBlocked(i, j + 1)));
  };
  std::vector<int> column_open(W, -1);  // index into boxes of a single-cell run ending at row j - 1
  for (int j = 0; j < H; ++j) {
    std::vector<int> next_open(W, -1);
    for (int i = 0; i < W;) {
      if (!border(i, j)) {
        ++i;
        continue;
      }
      int e = i;
      while (e + 1 < W && border(e + 1, j)) ++e;
      if (e == i && column_open[i] >= 0) {
        boxes[column_open[i]].j1 = j;
        next_open[i] = column_open[i];
      } else {
        boxes.push_back({i, e, j, j});
        if (e == i) next_open[i] = static_cast<int>(boxes.size()) - 1;
      }
      i = e + 1;
    }
    column_open.swap(next_open);
  }
  return boxes;
}

/// One orientation's rotated raster: x' = u cs + v sn, y' = -u sn + v cs (grid-relative u, v);
/// cell (X, Y) spans [x0 + X rho, x0 + (X + 1) rho] x [y0 + Y rho, y0 + (Y + 1) rho], stored
/// column by column (blk[X * NY + Y], 1: blocked).
struct Raster {
  double cs, sn, x0, y0, rho, inv_rho;
  int NX, NY;
};

/// Blocks the raster cells not wholly inside the map rectangle [0, Wm] x [0, Hm] (shrunk by
/// eps): per column, the y' interval where both of the column's edge lines lie inside it.
void blockOutsideMap(const Raster& r, double Wm, double Hm, double eps, std::vector<uint8_t>& blk) {
  const double cs = r.cs, sn = r.sn, x0 = r.x0, y0 = r.y0, rho = r.rho, inv_rho = r.inv_rho;
  const int NX = r.NX, NY = r.NY;
  auto insideOnLine = [&](double x, double& a, double& b) {
    // u = x cs - y sn in (0, Wm), v = x sn + y cs in (0, Hm): linear in y.
    a = -1e300, b = 1e300;
    auto clip = [&](double coef, double off, double lo, double hi) {
      if (std::fabs(coef) < 1e-12) {
        if (!(off > lo && off < hi)) a = 1e300, b = -1e300;
        return;
      }
      double t0 = (lo - off) / coef, t1 = (hi - off) / coef;
      if (t0 > t1) std::swap(t0, t1);
      a = std::max(a, t0), b = std::min(b, t1);
    };
    clip(-sn, x * cs, eps, Wm - eps);
    clip(cs, x * sn, eps, Hm - eps);
  };
  for (int X = 0; X < NX; ++X) {
    double a1, b1, a2, b2;
    insideOnLine(x0 + X * rho, a1, b1);
    insideOnLine(x0 + (X + 1) * rho, a2, b2);
    const double a = std::max(a1, a2), b = std::min(b1, b2);
    // Inside: y0 + Y rho > a and y0 + (Y + 1) rho < b (a, b clamped before rounding).
    uint8_t* col = &blk[static_cast<std::size_t>(X) * NY];
    if (!(a < b)) {
      std::fill(col, col + NY, 1);
      continue;
    }
    const double fa = std::clamp((a - y0) * inv_rho, -1.0, NY + 1.0), fb = std::clamp((b - y0) * inv_rho, -1.0, NY + 1.0);
    const int Ya = std::max(0, static_cast<int>(std::floor(fa)) + 1);
    const int Yb = std::min(NY - 1, static_cast<int>(std::ceil(fb - 1)) - 1);
    if (Ya > Yb) {
      std::fill(col, col + NY, 1);
    } else {
      std::fill(col, col + Ya, 1);
      std::fill(col + Yb + 1, col + NY, 1);
    }
  }
}

/// Blocks the raster cells the border boxes, grown by eps, may touch, column by column: the
/// rotated box's y' extent over the column's band (exact for a convex polygon: the extremes
/// lie at vertices inside the band or where edges cross its lines). c: the grid's cell [m].
void blockBoxes(const Raster& r, const std::vector<CellBox>& boxes, double c, double eps, std::vector<uint8_t>& blk) {
  const double cs = r.cs, sn = r.sn, x0 = r.x0, y0 = r.y0, rho = r.rho, inv_rho = r.inv_rho;
  const int NX = r.NX, NY = r.NY;
  for (const CellBox& bx : boxes) {
    const double u0 = bx.i0 * c - eps, u1 = (bx.i1 + 1) * c + eps, v0 = bx.j0 * c - eps, v1 = (bx.j1 + 1) * c + eps;
    const double px[4] = {u0 * cs + v0 * sn, u1 * cs + v0 * sn, u1 * cs + v1 * sn, u0 * cs + v1 * sn};
    const double py[4] = {-u0 * sn + v0 * cs, -u1 * sn + v0 * cs, -u1 * sn + v1 * cs, -u0 * sn + v1 * cs};
    const double qx0 = std::min({px[0], px[1], px[2], px[3]}), qx1 = std::max({px[0], px[1], px[2], px[3]});
    const int X0 = std::max(0, static_cast<int>(std::floor((qx0 - x0) * inv_rho)));
    const int X1 = std::min(NX - 1, static_cast<int>(std::floor((qx1 - x0) * inv_rho)));
    for (int X = X0; X <= X1; ++X) {
      const double xa = x0 + X * rho, xb = xa + rho;
      double ya = 1e300, yb = -1e300;
      for (int k = 0; k < 4; ++k) {
        const int n = (k + 1) & 3;
        if (px[k] >= xa && px[k] <= xb) ya = std::min(ya, py[k]), yb = std::max(yb, py[k]);
        for (double xl : {xa, xb})
          if ((px[k] - xl) * (px[n] - xl) < 0) {
            const double y = py[k] + (xl - px[k]) / (px[n] - px[k]) * (py[n] - py[k]);
            ya = std::min(ya, y), yb = std::max(yb, y);
          }
      }
      if (ya > yb) continue;
      const int Y0 = std::max(0, static_cast<int>(std::floor((ya - y0) * inv_rho)));
      const int Y1 = std::min(NY - 1, static_cast<int>(std::floor((yb - y0) * inv_rho)));
      uint8_t* col = &blk[static_cast<std::size_t>(X) * NY];
      std::fill(col + Y0, col + Y1 + 1, 1);
    }
  }
}

}  // namespace

void DistanceMap::buildSweep(double range_m) {
  // One rotated raster per orientation phi (bins b and b + bins/2 share it when bins is
  // even). In the rotated frame x' = u cos(phi) + v sin(phi), y' = -u sin(phi) + v cos(phi)
  // every ray of the bin runs along x' inside a strip that widens by sin(half bin) per
  // metre, so the free runs along the raster's x' lines, swept once per line and
  // direction, bound the free length of a whole strip. A raster cell is blocked when it
  // might touch a blocked cell square or reach outside the map (both closed, with a small
  // margin). The raster is stored column by column (one x' column = NY cells in y'), so
  // the sweeps run over contiguous columns and a strip's rows are neighbours in memory.
  const OccupancyGrid& g = g_;
  const int W = g.width, H = g.height;
  const double c = g.cell_m, rho = c;  // raster spacing
  const double sin_half = std::sin(M_PI / bins_);
  const double eps = 1e-6 * c;
  const double inv_rho = 1 / rho, inv_sin = 1 / sin_half, inv_unit = 1 / unit_m_;
  const std::size_t plane = static_cast<std::size_t>(W) * H;
  // Strips never need more than k_max rows either side: K rows give a half-width of at
  // least K rho - c / sqrt(2), which is then enough for the whole range.
  const int k_max = static_cast<int>(std::ceil((range_m * sin_half + c * std::sqrt(0.5)) * inv_rho));
  // Only blocked cells with a free 4-neighbour can be the first ones a segment from a
  // free cell touches (it enters the blocked set through an edge or a corner shared with
  // a free cell), so only those are rasterised.
  const std::vector<CellBox> boxes = borderBoxes(g);
  struct Orientation {
    int fwd, back;  // bins along +x' and -x' (back -1: none)
  };
  std::vector<Orientation> orientations;
  if (bins_ % 2 == 0)
    for (int b = 0; b < bins_ / 2; ++b) orientations.push_back({b, b + bins_ / 2});
  else
    for (int b = 0; b < bins_; ++b) orientations.push_back({b, -1});
  const double Wm = W * c, Hm = H * c;

  auto work = [&](std::size_t o0, std::size_t o1) {
    std::vector<uint8_t> blk;
    std::vector<uint16_t> run_f, run_b;  // free cells from X on, forwards / backwards
    for (std::size_t o = o0; o < o1; ++o) {
      const double phi = 2 * M_PI * orientations[o].fwd / bins_;
      const double cs = std::cos(phi), sn = std::sin(phi);
      // The map rectangle [0, Wm] x [0, Hm] (grid-relative) in the rotated frame, with a
      // blocked frame of k_max + 1 cells round it.
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (double u : {0.0, Wm})
        for (double v : {0.0, Hm}) {
          const double x = u * cs + v * sn, y = -u * sn + v * cs;
          xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
      const double x0 = xmin - rho, y0 = ymin - (k_max + 1) * rho;
      const int NX = static_cast<int>(std::ceil((xmax - x0) * inv_rho)) + 2;
      const int NY = static_cast<int>(std::ceil((ymax - y0) * inv_rho)) + k_max + 2;
      const std::size_t cells = static_cast<std::size_t>(NX) * NY;
      blk.assign(cells, 0);
      const Raster raster{cs, sn, x0, y0, rho, inv_rho, NX, NY};
      blockOutsideMap(raster, Wm, Hm, eps, blk);
      blockBoxes(raster, boxes, c, eps, blk);
      // Free runs along x', both ways, a whole column at a time (the raster's first and
      // last columns are outside the map, so blocked).
      if (run_f.size() < cells) run_f.resize(cells), run_b.resize(cells);
      std::fill(run_f.begin() + static_cast<std::ptrdiff_t>(NX - 1) * NY, run_f.begin() + static_cast<std::ptrdiff_t>(cells), 0);
      std::fill(run_b.begin(), run_b.begin() + NY, 0);
      for (int X = NX - 2; X >= 0; --X)
        extendRuns(&blk[static_cast<std::size_t>(X) * NY], &run_f[static_cast<std::size_t>(X + 1) * NY],
                   &run_f[static_cast<std::size_t>(X) * NY], NY);
      for (int X = 1; X < NX; ++X)
        extendRuns(&blk[static_cast<std::size_t>(X) * NY], &run_b[static_cast<std::size_t>(X - 1) * NY],
                   &run_b[static_cast<std::size_t>(X) * NY], NY);
      // Every free cell, both ways: the longest strip (k rows either side) that is free
      // for its whole length and wide enough for the bin's rays over that length.
      StripQuery q;
      q.blocked = g.blocked.data(), q.W = W, q.H = H, q.NY = NY, q.k_max = k_max;
      q.c = c, q.rho = rho, q.cs = cs, q.sn = sn, q.x0 = x0, q.y0 = y0;
      q.inv_sin = inv_sin, q.inv_unit = inv_unit, q.range_m = range_m, q.eps = eps;
      if (orientations[o].back >= 0)
        stripQueries<true>(q, run_f.data(), run_b.data(), dm_.data() + orientations[o].fwd * plane, dm_.data() + orientations[o].back * plane);
      else
        stripQueries<false>(q, run_f.data(), run_b.data(), dm_.data() + orientations[o].fwd * plane, nullptr);
    }
  };
  const int threads = workerThreads(4);
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, orientations.size() * w / threads, orientations.size() * (w + 1) / threads);
  work(0, orientations.size() / threads);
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
  const int levels = static_cast<int>(std::floor(max_range_m / c));
  const std::size_t plane = static_cast<std::size_t>(W) * H;
  auto stored = [&](int level) {  // the free length L - cell in the map's units
    return static_cast<uint8_t>(std::clamp(std::floor(((level - 1) * c + 1e-9) / unit_m_), 0.0, 255.0));
  };
  // Convex parts: rectangles of blocked cells. Each row's runs of blocked cells; a run with
  // exactly the columns of a rectangle still open from the row above extends it, every
  // other run opens a new one, and open rectangles no run extended are closed.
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
  for (int b = 0; b < bins_; ++b)
    for (std::size_t cell = 0; cell < plane; ++cell)
      dm_[b * plane + cell] = g.blocked[cell] ? uint8_t{0} : stored(levels + 1);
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
              uint8_t& d = dm_[b * plane + static_cast<std::size_t>(j) * W + i];
              d = std::min<uint8_t>(d, stored(level));
            }
          }
        }
      }
    }
  };
  const int threads = workerThreads(4);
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
  return freeUnits(static_cast<std::size_t>(j) * g_.width + i, b) * unit_m_;
}

}  // namespace tourgen
