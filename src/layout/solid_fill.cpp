// Interiors of closed objects. Rasterising surfaces blocks the outline of a solid
// column but not its inside, which would leave a free pocket within it. A free pocket
// (a 4-connected free region not touching the grid's border) is filled when, at the
// band's middle height, rays from one of its cells in all four map directions each
// cross the surface of one and the same object an odd number of times — the cell
// lies inside that object's solid (even-odd rule). A closed room has even counts for
// every wall object and stays free; an open (not watertight) object seldom gives four
// odd counts. Crossings use the half-open rule, so a ray through a vertex counts once.
#include <algorithm>
#include <map>
#include <unordered_map>

#include "tourgen/layout/free_space.h"
#include "tourgen/layout/layout.h"

namespace tourgen {
namespace {

struct Segment {  // a triangle's cross-section at the slicing height, on the map
  double u0, v0, u1, v1;
  uint32_t object;
};

std::vector<Segment> crossSection(const Scene& scene, double y) {
  std::vector<Segment> out;
  for (std::size_t t = 0; t < scene.triangleCount(); ++t) {
    const float* q = &scene.positions[9 * t];
    double pu[2], pv[2];
    int n = 0;
    for (int k = 0; k < 3 && n < 2; ++k) {
      const float* a = q + 3 * k;
      const float* b = q + 3 * ((k + 1) % 3);
      if ((a[1] <= y) == (b[1] <= y)) continue;  // half-open: the edge crosses y once
      const double s = (y - a[1]) / (b[1] - a[1]);
      pu[n] = mapU(a[0] + s * (b[0] - a[0]));
      pv[n] = mapV(a[2] + s * (b[2] - a[2]));
      ++n;
    }
    if (n == 2) out.push_back({pu[0], pv[0], pu[1], pv[1], scene.object_ids[t]});
  }
  return out;
}

}  // namespace

std::size_t fillSolidInteriors(const Scene& scene, double y_mid, OccupancyGrid& grid) {
  const FreeSpace fs = analyseFreeSpace(grid);
  // Pockets: components without a cell on the border.
  std::vector<bool> touches_border(fs.components.size(), false);
  const RowRuns& runs = fs.runs;
  for (int j = 0; j < grid.height; ++j)
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r)
      if (j == 0 || j == grid.height - 1 || runs.begin[r] == 0 || runs.end[r] == grid.width)
        touches_border[static_cast<std::size_t>(fs.run_label[r])] = true;
  std::vector<const FreeComponent*> pockets;
  for (const FreeComponent& c : fs.components)
    if (!touches_border[c.id]) pockets.push_back(&c);
  if (pockets.empty()) return 0;

  // Crossings of the slice's segments with the centre lines of the rows and columns
  // that hold a pocket's sample cell, bucketed by row / column: O(segments x rows spanned).
  const std::vector<Segment> segs = crossSection(scene, y_mid);
  struct Crossing {
    double at;  // u on a row line, v on a column line
    uint32_t object;
  };
  std::vector<int> row_slot(grid.height, -1), col_slot(grid.width, -1);
  std::vector<std::vector<Crossing>> rows, cols;
  for (const FreeComponent* c : pockets) {
    if (row_slot[c->sample_j] < 0) row_slot[c->sample_j] = static_cast<int>(rows.size()), rows.emplace_back();
    if (col_slot[c->sample_i] < 0) col_slot[c->sample_i] = static_cast<int>(cols.size()), cols.emplace_back();
  }
  for (const Segment& s : segs) {
    const int j0 = std::max(0, grid.cellV(std::min(s.v0, s.v1))), j1 = std::min(grid.height - 1, grid.cellV(std::max(s.v0, s.v1)));
    for (int j = j0; j <= j1; ++j) {
      const double v = grid.centreV(j);
      if (row_slot[j] < 0 || (s.v0 <= v) == (s.v1 <= v)) continue;  // half-open: crosses once
      rows[row_slot[j]].push_back({s.u0 + (v - s.v0) / (s.v1 - s.v0) * (s.u1 - s.u0), s.object});
    }
    const int i0 = std::max(0, grid.cellU(std::min(s.u0, s.u1))), i1 = std::min(grid.width - 1, grid.cellU(std::max(s.u0, s.u1)));
    for (int i = i0; i <= i1; ++i) {
      const double u = grid.centreU(i);
      if (col_slot[i] < 0 || (s.u0 <= u) == (s.u1 <= u)) continue;
      cols[col_slot[i]].push_back({s.v0 + (u - s.u0) / (s.u1 - s.u0) * (s.v1 - s.v0), s.object});
    }
  }
  std::size_t filled = 0;
  std::vector<uint8_t> fill(fs.components.size(), 0);
  std::unordered_map<uint32_t, uint8_t> parity;  // object -> one bit per ray direction
  for (const FreeComponent* c : pockets) {
    const double u = grid.centreU(c->sample_i), v = grid.centreV(c->sample_j);
    parity.clear();
    for (const Crossing& x : rows[row_slot[c->sample_j]]) parity[x.object] ^= x.at > u ? 1 : 2;
    for (const Crossing& x : cols[col_slot[c->sample_i]]) parity[x.object] ^= x.at > v ? 4 : 8;
    for (const auto& [object, bits] : parity) {
      if (bits == 15) {
        fill[c->id] = 1;
        break;
      }
    }
  }
  for (int j = 0; j < grid.height; ++j)
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r) {
      if (!fill[static_cast<std::size_t>(fs.run_label[r])]) continue;
      uint8_t* row = grid.blocked.data() + static_cast<std::size_t>(j) * grid.width;
      std::fill(row + runs.begin[r], row + runs.end[r], uint8_t{1});
      filled += static_cast<std::size_t>(runs.end[r] - runs.begin[r]);
    }
  return filled;
}

}  // namespace tourgen
