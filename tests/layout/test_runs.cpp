// The run-based free-space analysis and outline tracing (layout/runs.h, issue 21) against
// the cell-by-cell versions they replaced, kept here as the reference: flood fills over
// every cell and edges set cell by cell. Random grids of several densities and shapes,
// and the demo factory's layouts, must give the same components, labels and polygons.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "tourgen/layout/free_space.h"
#include "tourgen/layout/layout.h"
#include "tourgen/layout/polygons.h"
#include "tourgen/layout/runs.h"
#include "tourgen/scene/load.h"
#include "test_paths.h"

namespace tourgen {
namespace {

// --- the reference: cell by cell ------------------------------------------------------

/// The components, and the label per cell (-1 blocked) in `labels`.
FreeSpace referenceFreeSpace(const OccupancyGrid& g, std::vector<int32_t>& labels) {
  FreeSpace fs;
  const std::size_t n = static_cast<std::size_t>(g.width) * g.height;
  std::vector<int32_t> raw(n, -1);
  std::vector<FreeComponent> comps;
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < n; ++start) {
    if (g.blocked[start] || raw[start] >= 0) continue;
    const int32_t id = static_cast<int32_t>(comps.size());
    FreeComponent c{id, 0, 0.0, static_cast<int>(start % g.width), static_cast<int>(start / g.width)};
    raw[start] = id;
    stack.push_back(start);
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      ++c.cells;
      const int i = static_cast<int>(k % g.width), j = static_cast<int>(k / g.width);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int ni = i + di[d], nj = j + dj[d];
        if (!g.inside(ni, nj)) continue;
        const std::size_t nk = static_cast<std::size_t>(nj) * g.width + ni;
        if (g.blocked[nk] || raw[nk] >= 0) continue;
        raw[nk] = id;
        stack.push_back(nk);
      }
    }
    c.area_m2 = static_cast<double>(c.cells) * g.cell_m * g.cell_m;
    comps.push_back(c);
  }
  std::vector<int> order(comps.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return comps[a].cells > comps[b].cells; });
  std::vector<int32_t> new_id(comps.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    new_id[order[r]] = static_cast<int32_t>(r);
    FreeComponent c = comps[order[r]];
    c.id = static_cast<int>(r);
    fs.components.push_back(c);
  }
  labels.resize(n);
  for (std::size_t k = 0; k < n; ++k) labels[k] = raw[k] < 0 ? -1 : new_id[raw[k]];
  return fs;
}

std::vector<MapPolygon> referenceTrace(const OccupancyGrid& g) {
  const int W = g.width, H = g.height;
  constexpr int kDu[4] = {1, 0, -1, 0}, kDv[4] = {0, 1, 0, -1};
  auto blocked = [&](int i, int j) { return g.inside(i, j) && g.isBlocked(i, j); };
  const int CW = W + 1;
  std::vector<uint8_t> out(static_cast<std::size_t>(CW) * (H + 1), 0);
  auto corner = [&](int i, int j) { return static_cast<std::size_t>(j) * CW + i; };
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      if (!g.isBlocked(i, j)) continue;
      if (!blocked(i, j - 1)) out[corner(i, j)] |= 1 << 0;
      if (!blocked(i + 1, j)) out[corner(i + 1, j)] |= 1 << 1;
      if (!blocked(i, j + 1)) out[corner(i + 1, j + 1)] |= 1 << 2;
      if (!blocked(i - 1, j)) out[corner(i, j + 1)] |= 1 << 3;
    }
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
  struct Loop {
    std::vector<std::pair<int, int>> corners;
    long long twice_area = 0;
    int left_i = 0, left_j = 0;
  };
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
            for (int turn : {1, 0, 3}) {
              const int d = (dir + turn) % 4;
              if (orig[c] & (1 << d)) {
                next = d;
                break;
              }
            }
          }
          if (next < 0 || !(out[c] & (1 << next))) break;
          out[c] &= static_cast<uint8_t>(~(1 << next));
          if (next != dir) loop.corners.push_back({i, j});
          if (dir < 0) {
            loop.left_i = (next == 1 || next == 2) ? i - 1 : i;
            loop.left_j = (next == 2 || next == 3) ? j - 1 : j;
          }
          const int ni = i + kDu[next], nj = j + kDv[next];
          loop.twice_area += static_cast<long long>(i) * nj - static_cast<long long>(ni) * j;
          i = ni, j = nj, dir = next;
        }
        if (loop.corners.size() >= 3) {
          const auto& a = loop.corners.back();
          const auto& b = loop.corners.front();
          const auto& c = loop.corners[1];
          if ((a.first == b.first && b.first == c.first) || (a.second == b.second && b.second == c.second))
            loop.corners.erase(loop.corners.begin());
        }
        loops.push_back(std::move(loop));
      }
    }
  std::vector<MapPolygon> polys(static_cast<std::size_t>(regions));
  for (const Loop& loop : loops) {
    const int r = region[static_cast<std::size_t>(loop.left_j) * W + loop.left_i];
    std::vector<MapPoint> pts;
    for (const auto& c : loop.corners) pts.push_back({g.origin_u_m + c.first * g.cell_m, g.origin_v_m + c.second * g.cell_m});
    if (loop.twice_area > 0) polys[r].outer = std::move(pts);
    else polys[r].holes.push_back(std::move(pts));
  }
  return polys;
}

// --- comparisons ----------------------------------------------------------------------

void expectSameFreeSpace(const OccupancyGrid& g, const std::string& what) {
  std::vector<int32_t> want_label;
  const FreeSpace got = analyseFreeSpace(g), want = referenceFreeSpace(g, want_label);
  ASSERT_EQ(got.components.size(), want.components.size()) << what;
  for (std::size_t k = 0; k < want.components.size(); ++k) {
    const FreeComponent &a = got.components[k], &b = want.components[k];
    EXPECT_EQ(a.id, b.id) << what << " component " << k;
    EXPECT_EQ(a.cells, b.cells) << what << " component " << k;
    EXPECT_EQ(a.area_m2, b.area_m2) << what << " component " << k;
    EXPECT_EQ(a.sample_i, b.sample_i) << what << " component " << k;
    EXPECT_EQ(a.sample_j, b.sample_j) << what << " component " << k;
  }
  std::size_t differ = 0;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) differ += got.labelAt(i, j) != want_label[static_cast<std::size_t>(j) * g.width + i];
  EXPECT_EQ(differ, 0u) << what << ": cells labelled differently";
  EXPECT_EQ(got.labelAt(-1, 0), -1);
  EXPECT_EQ(got.labelAt(0, g.height), -1);
}

void expectSameOutlines(const OccupancyGrid& g, const std::string& what) {
  const std::vector<MapPolygon> got = traceBlockedRegions(g), want = referenceTrace(g);
  ASSERT_EQ(got.size(), want.size()) << what;
  auto same = [](const std::vector<MapPoint>& a, const std::vector<MapPoint>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (a[k].u_m != b[k].u_m || a[k].v_m != b[k].v_m) return false;
    return true;
  };
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_TRUE(same(got[k].outer, want[k].outer)) << what << " polygon " << k << ": outer ring differs";
    ASSERT_EQ(got[k].holes.size(), want[k].holes.size()) << what << " polygon " << k;
    for (std::size_t h = 0; h < want[k].holes.size(); ++h)
      EXPECT_TRUE(same(got[k].holes[h], want[k].holes[h])) << what << " polygon " << k << " hole " << h;
  }
}

OccupancyGrid randomGrid(std::mt19937& rng, int w, int h, double density, int blob) {
  OccupancyGrid g;
  g.width = w, g.height = h, g.cell_m = 0.1, g.origin_u_m = -1.5, g.origin_v_m = 2.25;
  g.blocked.assign(static_cast<std::size_t>(w) * h, 0);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> side(1, blob);
  // Rectangles (boxes, rooms) and single cells (noise, diagonal touches), values 1 and 255.
  const int n = static_cast<int>(density * w * h / std::max(1.0, blob * blob / 4.0));
  for (int k = 0; k < n; ++k) {
    const int i0 = static_cast<int>(u(rng) * w), j0 = static_cast<int>(u(rng) * h);
    const int bw = side(rng), bh = side(rng);
    const uint8_t value = u(rng) < 0.5 ? 1 : 255;
    for (int j = j0; j < std::min(h, j0 + bh); ++j)
      for (int i = i0; i < std::min(w, i0 + bw); ++i) g.blocked[static_cast<std::size_t>(j) * w + i] = value;
  }
  return g;
}

TEST(Runs, RandomGridsGiveTheSameComponentsAndOutlinesAsCellByCell) {
  std::mt19937 rng(20261224);
  const int shapes[][2] = {{1, 1}, {1, 37}, {37, 1}, {7, 8}, {64, 64}, {65, 129}, {300, 200}, {1000, 700}};
  for (const auto& s : shapes)
    for (double density : {0.0, 0.05, 0.3, 0.6, 1.5})
      for (int blob : {1, 3, 12}) {
        const OccupancyGrid g = randomGrid(rng, s[0], s[1], density, blob);
        const std::string what = std::to_string(s[0]) + "x" + std::to_string(s[1]) + " density " +
                                 std::to_string(density) + " blob " + std::to_string(blob);
        expectSameFreeSpace(g, what);
        expectSameOutlines(g, what);
        OccupancyGrid inverse = g;  // the free cells' outlines too
        for (uint8_t& b : inverse.blocked) b = !b;
        expectSameFreeSpace(inverse, what + " inverted");
        expectSameOutlines(inverse, what + " inverted");
      }
}

TEST(Runs, ACheckerboardAndRingsOfEveryWidth) {
  // Diagonal touches everywhere (the left-turn rule), and nested rings (holes in holes).
  OccupancyGrid g;
  g.width = 41, g.height = 33, g.cell_m = 0.25;
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[static_cast<std::size_t>(j) * g.width + i] = (i + j) % 2;
  expectSameFreeSpace(g, "checkerboard");
  expectSameOutlines(g, "checkerboard");
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const int ring = std::min({i, j, g.width - 1 - i, g.height - 1 - j});
      g.blocked[static_cast<std::size_t>(j) * g.width + i] = ring % 3 != 1;
    }
  expectSameFreeSpace(g, "rings");
  expectSameOutlines(g, "rings");
}

TEST(Runs, FindNamesTheRunHoldingACell) {
  OccupancyGrid g;
  g.width = 10, g.height = 2;
  g.blocked = {0, 1, 1, 0, 0, 1, 0, 1, 1, 1, /**/ 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const RowRuns r = rowRuns(g, true);
  ASSERT_EQ(r.count(), 4u);
  EXPECT_EQ(r.find(0, 0), -1);
  EXPECT_EQ(r.find(1, 0), 0);
  EXPECT_EQ(r.find(2, 0), 0);
  EXPECT_EQ(r.find(3, 0), -1);
  EXPECT_EQ(r.find(5, 0), 1);
  EXPECT_EQ(r.find(9, 0), 2);
  EXPECT_EQ(r.find(0, 1), 3);
  EXPECT_EQ(r.find(1, 1), -1);
  EXPECT_EQ(r.find(10, 0), -1);
  EXPECT_EQ(r.find(0, 2), -1);
  int count = 0;
  const std::vector<int32_t> c = runComponents(r, count);
  EXPECT_EQ(count, 4);  // (0, 1) touches no run of row 0
  EXPECT_EQ(c, (std::vector<int32_t>{0, 1, 2, 3}));
  g.blocked[11] = 1;  // now (0..1, 1) touches (1..2, 0): one component, numbered by its first run
  const RowRuns r2 = rowRuns(g, true);
  EXPECT_EQ(runComponents(r2, count), (std::vector<int32_t>{0, 1, 2, 0}));
  EXPECT_EQ(count, 3);
}

TEST(Runs, TheDemoFactoryLayoutsAreTracedAsCellByCell) {
  Diagnostics diag;
  const std::optional<Scene> scene = loadScene(test::sourcePath("models/factory.wrl"), LoadOptions{}, diag);
  ASSERT_TRUE(scene);
  const std::optional<Layout> L = buildLayout(*scene, LayoutOptions{}, diag);
  ASSERT_TRUE(L);
  for (const OccupancyGrid* g : {&L->walk_grid, &L->sight_grid}) {
    expectSameFreeSpace(*g, "factory");
    expectSameOutlines(*g, "factory");
  }
}

}  // namespace
}  // namespace tourgen
