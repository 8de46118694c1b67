#pragma once
// Internal: a model read in a child process, so that whatever a third-party parser does
// with a hostile file (a crash, a stack overflow, an allocation bomb, an endless loop)
// ends as one error naming the file instead of taking tourgen down.
//
// The child (a fork: runInChildProcess, tourgen/base/child_process.h) runs `read` under
// limits: its address space may grow by the memory budget (RLIMIT_AS; not under
// AddressSanitizer, whose shadow memory needs terabytes of it), CPU time, no core dumps,
// and it dies with tourgen. The Scene's flat arrays (SceneArray) are built in a
// region of shared memory mapped before the fork, which the parent adopts without a copy
// (shared_region.h); the rest of the Scene and the reader's messages come back through a
// memfd. So the parent's peak is the Scene itself, never the reader's scene graph. The
// parent waits at most `max_seconds` of wall time, then kills the child.
#include <functional>
#include <optional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

struct ChildLimits {
  double max_seconds = 300;            ///< wall time before the child is killed [s]
  unsigned long long max_bytes = 0;    ///< growth of the reader's address space [bytes]; 0: none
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
