#pragma once
// A map point in the pipeline's messages (private to src/pipeline).
#include <cstdio>
#include <string>

namespace tourgen {

/// Map (u, v) as world "(x, z)" to the centimetre: "(1.25, -3.00)".
inline std::string xzText(double u_m, double v_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", u_m, -v_m);  // map (u, v) -> world [x, z]
  return buf;
}

}  // namespace tourgen
