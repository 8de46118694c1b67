#pragma once
// Internal: a model read in a child process, so that whatever a third-party parser does
// with a hostile file (a crash, a stack overflow, an allocation bomb, an endless loop)
// ends as one error naming the file instead of taking tourgen down.
//
// The child (fork) runs `read` under limits: address space = the memory budget
// (RLIMIT_AS; not under AddressSanitizer, whose shadow memory needs terabytes of it), CPU
// time, no core dumps. It writes the Scene's arrays and its diagnostics into a memfd (a
// file in shared memory); the parent reads them straight into its own Scene with pread(),
// freeing each part of the memfd as it goes (so its peak is the Scene, not the reader's
// scene graph nor a second copy), and reaps the child. The parent waits at most
// `max_seconds` of wall time, then kills the child.
#include <functional>
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

struct ChildLimits {
  double max_seconds = 300;            ///< wall time before the child is killed [s]
  unsigned long long max_bytes = 0;    ///< address-space limit [bytes]; 0: none
};

/// `reader` names what reads the file, for the messages: "the VRML97 reader (Coin3D)".
/// `read` fills the Scene and diagnostics as loadScene's front ends do; it runs only in
/// the child. Returns what it returned, with its diagnostics appended to `diag`; or
/// nullopt with one error in `diag` when the child crashed, ran out of memory or time.
std::optional<Scene> readInChildProcess(const std::string& path, const std::string& reader,
                                        const ChildLimits& limits,
                                        const std::function<std::optional<Scene>(Diagnostics&)>& read,
                                        Diagnostics& diag);

}  // namespace tourgen
