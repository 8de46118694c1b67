// Connected components of free cells (4-neighbourhood), on the rows' runs of free cells
// (runs.h): the work and the result grow with the runs, not the cells.
#include <algorithm>

#include "tourgen/layout/runs.h"
#include "tourgen/layout/free_space.h"

namespace tourgen {

FreeSpace analyseFreeSpace(const OccupancyGrid& g) {
  FreeSpace fs;
  RowRuns runs = rowRuns(g, false);
  int count = 0;
  const std::vector<int32_t> raw = runComponents(runs, count);
  // Cells per component; the sample is its first cell in row-major order.
  std::vector<FreeComponent> comps(static_cast<std::size_t>(count), FreeComponent{0, 0, 0.0, -1, -1});
  for (int j = 0; j < g.height; ++j)
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r) {
      FreeComponent& c = comps[static_cast<std::size_t>(raw[r])];
      if (c.sample_i < 0) c.sample_i = runs.begin[r], c.sample_j = j;
      c.cells += static_cast<std::size_t>(runs.end[r] - runs.begin[r]);
    }
  for (FreeComponent& c : comps) c.area_m2 = static_cast<double>(c.cells) * g.cell_m * g.cell_m;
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
  fs.run_label.resize(raw.size());
  for (std::size_t r = 0; r < raw.size(); ++r) fs.run_label[r] = new_id[static_cast<std::size_t>(raw[r])];
  fs.runs = std::move(runs);
  return fs;
}

PointQuery queryPoint(const OccupancyGrid& g, const FreeSpace& fs, double u_m, double v_m) {
  PointQuery q;
  const int i = g.cellU(u_m), j = g.cellV(v_m);
  if (!g.inside(i, j)) return q;
  q.inside_map = true;
  const int32_t label = fs.labelAt(i, j);
  q.free = label >= 0;
  q.component = label;
  return q;
}

}  // namespace tourgen
