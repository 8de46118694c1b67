#include "tourgen/base/limits.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>

namespace tourgen {
namespace {
std::atomic<std::uint64_t> g_budget_bytes{0};
std::atomic<double> g_load_timeout_s{0};
constexpr double kDefaultLoadTimeout_s = 300;
}  // namespace

double loadTimeoutSeconds() {
  const double set = g_load_timeout_s.load();
  return set > 0 ? set : kDefaultLoadTimeout_s;
}

void setLoadTimeoutSeconds(double seconds) { g_load_timeout_s.store(seconds > 0 ? seconds : 0); }

std::uint64_t defaultMemoryBudgetBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  const std::uint64_t physical = pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : 0;
  return std::max<std::uint64_t>(physical / 2, std::uint64_t(1) << 30);
}

std::uint64_t memoryBudgetBytes() {
  const std::uint64_t set = g_budget_bytes.load();
  return set ? set : defaultMemoryBudgetBytes();
}

void setMemoryBudgetBytes(std::uint64_t bytes) { g_budget_bytes.store(bytes); }

std::string describeBytes(double bytes) {
  char buf[64];
  if (!(bytes < 1e300)) return "an unbounded amount";
  if (bytes >= 1e12) std::snprintf(buf, sizeof buf, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else if (bytes >= 1e6) std::snprintf(buf, sizeof buf, "%.3g MB", bytes / 1e6);
  else if (bytes >= 1e3) std::snprintf(buf, sizeof buf, "%.3g kB", bytes / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  return buf;
}

bool fitsMemoryBudget(double bytes, std::string& why) {
  const double budget = static_cast<double>(memoryBudgetBytes());
  if (bytes <= budget) return true;
  why = "needs about " + describeBytes(bytes) + ", more than the memory budget of " + describeBytes(budget) +
        " (--max-memory)";
  return false;
}

}  // namespace tourgen
