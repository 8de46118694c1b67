#pragma once
// How many threads a parallel stage uses: the machine's cores, at least 1, at most
// `at_most` (the stages here stop scaling past 4 on the machines we measured).
#include <algorithm>
#include <thread>

namespace tourgen {

inline int workerThreads(int at_most = 4) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min(at_most, cores));
}

}  // namespace tourgen
