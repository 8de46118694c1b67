// Runs of a layout and their 4-connected components (see runs.h).
#include "tourgen/layout/runs.h"

#include <algorithm>
#include <cstring>

#include "tourgen/base/threads.h"

namespace tourgen {
namespace {

/// First cell at or after i in [i, n) whose blocked byte is nonzero; n when none. Free
/// stretches are skipped eight cells at a time.
int nextBlocked(const uint8_t* row, int i, int n) {
  while (i < n && (i & 7)) {
    if (row[i]) return i;
    ++i;
  }
  for (; i + 8 <= n; i += 8) {
    uint64_t w;
    std::memcpy(&w, row + i, 8);
    if (w) break;
  }
  for (; i < n; ++i)
    if (row[i]) return i;
  return n;
}

int nextFree(const uint8_t* row, int i, int n) {
  for (; i < n; ++i)
    if (!row[i]) return i;
  return n;
}

int32_t rootOf(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
  return x;
}

}  // namespace

long RowRuns::find(int i, int j) const {
  if (j < 0 || j >= height || i < 0 || i >= width) return -1;
  const auto first = begin.begin() + static_cast<long>(row_first[j]);
  const auto last = begin.begin() + static_cast<long>(row_first[j + 1]);
  // The last run starting at or before i.
  const auto it = std::upper_bound(first, last, i);
  if (it == first) return -1;
  const long r = static_cast<long>(it - begin.begin()) - 1;
  return i < end[r] ? r : -1;
}

RowRuns rowRuns(const OccupancyGrid& g, bool of_blocked) {
  const int W = g.width, H = g.height;
  const int parts = workerThreads(4);
  struct Part {
    std::vector<int32_t> begin, end;
    std::vector<std::size_t> row_count;
  };
  std::vector<Part> part(static_cast<std::size_t>(parts));
  inParts(H, parts, 256, [&](int p, int j0, int j1) {
    Part& out = part[static_cast<std::size_t>(p)];
    for (int j = j0; j < j1; ++j) {
      const uint8_t* row = g.blocked.data() + static_cast<std::size_t>(j) * W;
      const std::size_t before = out.begin.size();
      for (int i = 0; i < W;) {
        const int a = of_blocked ? nextBlocked(row, i, W) : nextFree(row, i, W);
        if (a >= W) break;
        const int b = of_blocked ? nextFree(row, a, W) : nextBlocked(row, a, W);
        out.begin.push_back(a), out.end.push_back(b);
        i = b;
      }
      out.row_count.push_back(out.begin.size() - before);
    }
  });
  RowRuns r;
  r.width = W, r.height = H;
  r.row_first.reserve(static_cast<std::size_t>(H) + 1);
  r.row_first.push_back(0);
  for (Part& p : part) {
    r.begin.insert(r.begin.end(), p.begin.begin(), p.begin.end());
    r.end.insert(r.end.end(), p.end.begin(), p.end.end());
    for (std::size_t c : p.row_count) r.row_first.push_back(r.row_first.back() + c);
  }
  return r;
}

std::vector<int32_t> runComponents(const RowRuns& runs, int& count) {
  const std::size_t n = runs.count();
  std::vector<int32_t> parent(n);
  for (std::size_t k = 0; k < n; ++k) parent[k] = static_cast<int32_t>(k);
  // Union each run with the runs of the row below that overlap it (two pointers).
  for (int j = 1; j < runs.height; ++j) {
    std::size_t a = runs.row_first[j - 1];
    const std::size_t a_end = runs.row_first[j];
    for (std::size_t r = runs.row_first[j]; r < runs.row_first[j + 1]; ++r) {
      while (a < a_end && runs.end[a] <= runs.begin[r]) ++a;
      for (std::size_t b = a; b < a_end && runs.begin[b] < runs.end[r]; ++b) {
        const int32_t x = rootOf(parent, static_cast<int32_t>(r)), y = rootOf(parent, static_cast<int32_t>(b));
        if (x != y) parent[std::max(x, y)] = std::min(x, y);  // the root is the component's first run
      }
    }
  }
  // Number the components by their first run.
  std::vector<int32_t> label(n, -1);
  count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int32_t root = rootOf(parent, static_cast<int32_t>(k));
    label[k] = root == static_cast<int32_t>(k) ? count++ : label[root];
  }
  return label;
}

}  // namespace tourgen
