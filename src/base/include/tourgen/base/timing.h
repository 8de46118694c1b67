#pragma once
// Wall-clock stage times for reports (steady clock, seconds).
#include <chrono>

namespace tourgen {

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace tourgen
