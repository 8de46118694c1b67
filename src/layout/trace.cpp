// Outlines of the blocked cells: every cell side between a blocked and a free (or
// outside) cell becomes a directed edge with the blocked cell on its left; the edges
// are linked into loops, turning left first where two blocked cells touch only at a
// corner, so each loop bounds one 4-connected region. A region's outer loop runs
// counter-clockwise, its holes clockwise (signed area decides which is which).
#include <algorithm>
#include <cstdint>
#include <vector>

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
  auto blocked = [&](int i, int j) { return g.inside(i, j) && g.isBlocked(i, j); };
  const int CW = W + 1;  // corners per row
  // Outgoing edges per corner, as a bit set of directions (at most two are set).
  std::vector<uint8_t> out(static_cast<std::size_t>(CW) * (H + 1), 0);
  auto corner = [&](int i, int j) { return static_cast<std::size_t>(j) * CW + i; };
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      if (!g.isBlocked(i, j)) continue;
      if (!blocked(i, j - 1)) out[corner(i, j)] |= 1 << 0;          // bottom side, +u
      if (!blocked(i + 1, j)) out[corner(i + 1, j)] |= 1 << 1;      // right side, +v
      if (!blocked(i, j + 1)) out[corner(i + 1, j + 1)] |= 1 << 2;  // top side, -u
      if (!blocked(i - 1, j)) out[corner(i, j + 1)] |= 1 << 3;      // left side, -v
    }

  // Blocked-region labels (4-connected), to group loops into polygons.
  std::vector<int32_t> region(static_cast<std::size_t>(W) * H, -1);
  int regions = 0;
  std::vector<std::pair<int, int>> stack;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      if (!g.isBlocked(i, j) || region[static_cast<std::size_t>(j) * W + i] >= 0) continue;
      region[static_cast<std::size_t>(j) * W + i] = regions;
      stack.push_back({i, j});
      while (!stack.empty()) {
        auto [ci, cj] = stack.back();
        stack.pop_back();
        for (int d = 0; d < 4; ++d) {
          const int ni = ci + kDu[d], nj = cj + kDv[d];
          if (!blocked(ni, nj) || region[static_cast<std::size_t>(nj) * W + ni] >= 0) continue;
          region[static_cast<std::size_t>(nj) * W + ni] = regions;
          stack.push_back({ni, nj});
        }
      }
      ++regions;
    }

  // Which outgoing edge follows an incoming one is fixed by the corner's original edges
  // (left turn first); a loop is closed when that edge has been walked already.
  const std::vector<uint8_t> orig = out;
  std::vector<Loop> loops;
  for (int j0 = 0; j0 <= H; ++j0)
    for (int i0 = 0; i0 <= W; ++i0) {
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
    const int r = region[static_cast<std::size_t>(loop.left_j) * W + loop.left_i];
    std::vector<MapPoint> pts;
    pts.reserve(loop.corners.size());
    for (const auto& c : loop.corners) pts.push_back(toMap(c));
    if (loop.twice_area > 0) polys[r].outer = std::move(pts);
    else polys[r].holes.push_back(std::move(pts));
  }
  return polys;
}

}  // namespace tourgen
