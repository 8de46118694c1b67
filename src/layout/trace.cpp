// Outlines of the blocked cells: every cell side between a blocked and a free (or
// outside) cell becomes a directed edge with the blocked cell on its left; the edges
// are linked into loops, turning left first where two blocked cells touch only at a
// corner, so each loop bounds one 4-connected region. A region's outer loop runs
// counter-clockwise, its holes clockwise (signed area decides which is which).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "tourgen/layout/runs.h"
#include "tourgen/layout/polygons.h"

namespace tourgen {
namespace {

// Directions: 0 = +u, 1 = +v, 2 = -u, 3 = -v (counter-clockwise order).
constexpr int kDu[4] = {1, 0, -1, 0};
constexpr int kDv[4] = {0, 1, 0, -1};

struct Loop {
  std::vector<std::pair<int, int>> corners;  // grid corners (i, j), collinear runs merged
  long long twice_area = 0;
  int left_i = 0, left_j = 0;  // a blocked cell on the loop's left
};

}  // namespace

std::vector<MapPolygon> traceBlockedRegions(const OccupancyGrid& g) {
  const int W = g.width, H = g.height;
  const int CW = W + 1;  // corners per row
  // Outgoing edges per corner, as a bit set of directions (at most two are set), from the
  // rows' runs of blocked cells: a run's two ends give its vertical sides, the stretches of
  // it not covered by a run of the row below (above) its bottom (top) sides.
  const RowRuns runs = rowRuns(g, true);
  std::vector<uint8_t> out(static_cast<std::size_t>(CW) * (H + 1), 0);
  auto corner = [&](int i, int j) { return static_cast<std::size_t>(j) * CW + i; };
  // Cells of [a, b) in row j not covered by the runs of row `other`: f(i) for each.
  auto uncovered = [&](int a, int b, int other, auto f) {
    if (other < 0 || other >= H) {
      for (int i = a; i < b; ++i) f(i);
      return;
    }
    std::size_t r = runs.row_first[other];
    const std::size_t r_end = runs.row_first[other + 1];
    while (r < r_end && runs.end[r] <= a) ++r;
    for (int i = a; i < b;) {
      if (r < r_end && runs.begin[r] <= i) {  // covered up to this run's end
        i = runs.end[r++];
        continue;
      }
      const int stop = r < r_end ? std::min(b, static_cast<int>(runs.begin[r])) : b;
      for (; i < stop; ++i) f(i);
    }
  };
  for (int j = 0; j < H; ++j)
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r) {
      const int a = runs.begin[r], b = runs.end[r];
      uncovered(a, b, j - 1, [&](int i) { out[corner(i, j)] |= 1 << 0; });          // bottom side, +u
      out[corner(b, j)] |= 1 << 1;                                                  // right side, +v
      uncovered(a, b, j + 1, [&](int i) { out[corner(i + 1, j + 1)] |= 1 << 2; });  // top side, -u
      out[corner(a, j + 1)] |= 1 << 3;                                              // left side, -v
    }

  // Blocked-region labels (4-connected) per run, to group loops into polygons.
  int regions = 0;
  const std::vector<int32_t> region = runComponents(runs, regions);

  // Which outgoing edge follows an incoming one is fixed by the corner's original edges
  // (left turn first); a loop is closed when that edge has been walked already.
  const std::vector<uint8_t> orig = out;
  std::vector<Loop> loops;
  for (int j0 = 0; j0 <= H; ++j0)
    for (int i0 = 0; i0 <= W; ++i0) {
      if (!(i0 & 7) && i0 + 8 <= CW) {  // most corners have no edge: eight at a time
        uint64_t w;
        std::memcpy(&w, &out[corner(i0, j0)], 8);
        if (!w) {
          i0 += 7;
          continue;
        }
      }
      while (out[corner(i0, j0)]) {
        Loop loop;
        int i = i0, j = j0, dir = -1;
        for (;;) {
          const std::size_t c = corner(i, j);
          int next = -1;
          if (dir < 0) {
            for (int d = 0; d < 4 && next < 0; ++d)
              if (out[c] & (1 << d)) next = d;
          } else {
            for (int turn : {1, 0, 3}) {  // left, straight, right
              const int d = (dir + turn) % 4;
              if (orig[c] & (1 << d)) {
                next = d;
                break;
              }
            }
          }
          if (next < 0 || !(out[c] & (1 << next))) break;  // back where the loop began
          out[c] &= static_cast<uint8_t>(~(1 << next));
          if (next != dir) loop.corners.push_back({i, j});
          if (dir < 0) {  // the blocked cell on the left of the first edge
            loop.left_i = (next == 1 || next == 2) ? i - 1 : i;
            loop.left_j = (next == 2 || next == 3) ? j - 1 : j;
          }
          const int ni = i + kDu[next], nj = j + kDv[next];
          loop.twice_area += static_cast<long long>(i) * nj - static_cast<long long>(ni) * j;
          i = ni, j = nj, dir = next;
        }
        // The start corner is no corner when the loop enters it going straight on.
        if (loop.corners.size() >= 3) {
          const auto& a = loop.corners.back();
          const auto& b = loop.corners.front();
          const auto& c = loop.corners[1];
          const bool collinear = (a.first == b.first && b.first == c.first) ||
                                 (a.second == b.second && b.second == c.second);
          if (collinear) loop.corners.erase(loop.corners.begin());
        }
        loops.push_back(std::move(loop));
      }
    }

  std::vector<MapPolygon> polys(static_cast<std::size_t>(regions));
  auto toMap = [&](const std::pair<int, int>& c) {
    return MapPoint{g.origin_u_m + c.first * g.cell_m, g.origin_v_m + c.second * g.cell_m};
  };
  for (const Loop& loop : loops) {
    const int r = region[static_cast<std::size_t>(runs.find(loop.left_i, loop.left_j))];
    std::vector<MapPoint> pts;
    pts.reserve(loop.corners.size());
    for (const auto& c : loop.corners) pts.push_back(toMap(c));
    if (loop.twice_area > 0) polys[r].outer = std::move(pts);
    else polys[r].holes.push_back(std::move(pts));
  }
  return polys;
}

}  // namespace tourgen
