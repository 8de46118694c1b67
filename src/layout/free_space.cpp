// Connected components of free cells (4-neighbourhood), by an explicit-stack flood fill.
#include <algorithm>

#include "tourgen/layout/free_space.h"

namespace tourgen {

FreeSpace analyseFreeSpace(const OccupancyGrid& g) {
  FreeSpace fs;
  const std::size_t n = static_cast<std::size_t>(g.width) * g.height;
  fs.label.assign(n, -1);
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
  // Renumber: largest first (ties by first cell, so the order is deterministic).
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
  for (std::size_t k = 0; k < n; ++k) fs.label[k] = raw[k] < 0 ? -1 : new_id[raw[k]];
  return fs;
}

PointQuery queryPoint(const OccupancyGrid& g, const FreeSpace& fs, double u_m, double v_m) {
  PointQuery q;
  const int i = g.cellU(u_m), j = g.cellV(v_m);
  if (!g.inside(i, j)) return q;
  q.inside_map = true;
  const int32_t label = fs.label[static_cast<std::size_t>(j) * g.width + i];
  q.free = label >= 0;
  q.component = label;
  return q;
}

}  // namespace tourgen
