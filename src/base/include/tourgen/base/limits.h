#pragma once
// Resource limits of one tourgen run: the memory budget (--max-memory) and the time a
// model load may take (--load-timeout).
//
// The memory budget: how much memory one tourgen run may ask for.
// Every allocation that a user's number or a file's content sizes (grid cells, CT''
// cells, guide samples, frames, triangles, decompressed bytes) is estimated first and
// refused with exit 2 when the estimate is beyond the budget; the model loader's child
// process also runs under it (setrlimit). Process-wide: set once by the command line.
#include <cstdint>
#include <string>

namespace tourgen {

/// Default budget: half the machine's physical memory (at least 1 GiB) [bytes].
std::uint64_t defaultMemoryBudgetBytes();
/// The budget in force [bytes]: the one set, else the default.
std::uint64_t memoryBudgetBytes();
/// Sets the budget [bytes]; 0 restores the default.
void setMemoryBudgetBytes(std::uint64_t bytes);

/// "1.5 GB", "320 MB": a byte count for messages (decimal units).
std::string describeBytes(double bytes);

/// True when `bytes` fits the budget; else false and `why` says how much it would need
/// against the budget: "needs about 9.6 GB, more than the memory budget of 12 GB
/// (--max-memory)".
bool fitsMemoryBudget(double bytes, std::string& why);

/// Wall time one model load may take before its reader is stopped [s]; default 300.
double loadTimeoutSeconds();
/// Sets it [s]; 0 restores the default.
void setLoadTimeoutSeconds(double seconds);

}  // namespace tourgen
