#pragma once
// How many threads a parallel stage uses: the machine's cores, at least 1, at most
// `at_most` (the stages here stop scaling past 4 on the machines we measured).
#include <algorithm>
#include <thread>
#include <vector>

namespace tourgen {

inline int workerThreads(int at_most = 4) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min(at_most, cores));
}

/// Runs body(part, first, last) on [0, n) split into `parts` contiguous parts, one thread
/// each (the calling thread takes part 0); parts of fewer than `min_part` items are merged,
/// so small inputs run on the caller alone. Each part's work is the same whatever the team,
/// so a result assembled part by part does not depend on the thread count.
template <class Body>
void inParts(int n, int parts, int min_part, const Body& body) {
  parts = std::max(1, std::min(parts, n / std::max(1, min_part)));
  if (parts == 1) return body(0, 0, n);
  std::vector<std::thread> team;
  for (int t = 1; t < parts; ++t)
    team.emplace_back([&, t] { body(t, static_cast<int>(static_cast<long long>(n) * t / parts),
                                    static_cast<int>(static_cast<long long>(n) * (t + 1) / parts)); });
  body(0, 0, static_cast<int>(static_cast<long long>(n) / parts));
  for (std::thread& th : team) th.join();
}

}  // namespace tourgen
