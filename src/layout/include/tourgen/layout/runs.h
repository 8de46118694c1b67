#pragma once
// Runs of a layout: each row's maximal stretches of cells that
// are blocked (or free), and their 4-connected components. A 700 m plant at 0.1 m cells has
// 49 M cells but a few hundred thousand runs, so the free-space analysis and the outline
// tracing work on runs, not cells (the classic run-based two-pass labelling).
#include <cstdint>
#include <vector>

#include "tourgen/layout/grid.h"

namespace tourgen {

struct RowRuns {
  int width = 0, height = 0;
  std::vector<int32_t> begin, end;   ///< run r covers cells [begin[r], end[r]) of its row
  std::vector<std::size_t> row_first;  ///< runs of row j: [row_first[j], row_first[j + 1])
  std::size_t count() const { return begin.size(); }
  /// The run of row j holding cell i, or -1 when none does.
  long find(int i, int j) const;
};

/// The runs of cells whose blocked byte is nonzero (`of_blocked`) or zero, row by row
/// (rows split over up to 4 threads; the result does not depend on how many).
RowRuns rowRuns(const OccupancyGrid& grid, bool of_blocked);

/// 4-connected components of the runs (two runs touch when they overlap in neighbouring
/// rows): a label per run, numbered in the order of each component's first run (= its
/// first cell in row-major order). Returns the number of components in `count`.
std::vector<int32_t> runComponents(const RowRuns& runs, int& count);

}  // namespace tourgen
