#pragma once
// A function run in a forked child process (no exec) under limits, its output read back
// through a pipe under a deadline: how tourgen runs third-party readers on hostile files.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace tourgen {

/// What a child may use; 0: no limit.
struct ChildProcessLimits {
  /// How far the child's address space may grow beyond its size at fork [bytes]
  /// (RLIMIT_AS; free heap inherited from the parent is reused first and not counted). Not
  /// applied in AddressSanitizer builds (ASan reserves terabytes of shadow memory).
  unsigned long long memory_growth_bytes = 0;
  /// CPU time [s] (RLIMIT_CPU, rounded up to whole seconds: SIGXCPU then, SIGKILL a second
  /// later) [Limit: <= 1e9; more counts as 1e9].
  double cpu_s = 0;
  /// Wall time from the start [s] after which runInChildProcess kills the child [Limit:
  /// <= 1e9; more counts as 1e9].
  double wall_timeout_s = 0;
};

/// What the child's function is given.
struct ChildContext {
  int output_fd = -1;                                ///< the pipe's write end: its output
  unsigned long long address_space_at_fork_bytes = 0;  ///< 0 when unknown
  unsigned long long address_space_limit_bytes = 0;    ///< the RLIMIT_AS set; 0: none
};

/// The child's function; it runs in the child only, and returns the child's exit status.
using ChildBody = std::function<int(const ChildContext&)>;

/// How a child ended: exited (with exit_code), or killed by `signal` (> 0); neither when
/// it could not be waited for (no child, or no longer this process's).
struct ChildEnd {
  bool exited = false;
  int exit_code = 0;
  int signal = 0;
};

/// Why a child did not start: `call` ("pipe2" or "fork") failed with errno `error`.
struct ChildStartError {
  const char* call = nullptr;
  int error = 0;
};

/// Exit statuses of a child whose function did not return one.
constexpr int kChildExitParentGone = 125;  ///< the parent was gone before the function ran
constexpr int kChildExitThrew = 126;       ///< an exception escaped the function

/// One child process and the read end of its output pipe. Not thread-safe; not copyable.
/// Forking copies only the calling thread: do not start a child while another thread holds
/// a lock the child's function needs (glibc's malloc is fork-safe; stdio, locale are not).
class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  ///< stop(): leaves no child and no zombie behind
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Stops any child started before, then forks one that runs `body` and _exits with its
  /// return value (no destructors, no atexit handlers: it never returns into the caller's
  /// code). The child is killed (SIGKILL) when the thread that started it ends, tourgen
  /// killed or stopped with Ctrl-C among the ways (PR_SET_PDEATHSIG; when that happened
  /// before, it exits at once with kChildExitParentGone); it dumps no core and runs under
  /// `limits` (wall_timeout_s aside: the caller's deadlines); it holds the parent's file
  /// descriptors and the pipe's write end, not its read end. False, with `error`, when
  /// no child was started.
  bool start(const ChildProcessLimits& limits, const ChildBody& body, ChildStartError& error);

  /// The child's process id; -1 when there is none (not started, or waited for).
  int pid() const { return pid_; }
  /// The read end of the child's output pipe; -1 when closed.
  int outputFd() const { return fd_; }

  /// Reads up to `n` bytes of the child's output, waiting at most until `deadline`: the
  /// count read (> 0); 0 at the end of the output (the child closed it, exited or died) or
  /// on an error; -1 when `deadline` passed first.
  long read(void* data, std::size_t n, std::chrono::steady_clock::time_point deadline);
  /// Closes the read end of the output: the child's next write fails (SIGPIPE or EPIPE).
  void closeOutput();

  /// Waits for the child to end, without a deadline.
  ChildEnd wait();
  /// Waits for the child to end until `deadline` (looking every 2 ms): false while it
  /// still runs then; true with `end` otherwise (neither exited nor signalled when there
  /// is no child to wait for).
  bool waitUntil(std::chrono::steady_clock::time_point deadline, ChildEnd& end);
  /// Closes the output, kills the child (SIGKILL) and waits for it: how it ended (killed,
  /// unless it had ended already). Nothing happens to a child that was waited for.
  ChildEnd stop();

 private:
  int pid_ = -1;
  int fd_ = -1;
};

/// What runInChildProcess saw.
struct ChildRun {
  ChildStartError start_error;  ///< `call` set: no child ran (the rest is empty)
  std::string output;           ///< what the child wrote, up to max_output_bytes
  bool timed_out = false;       ///< killed at limits.wall_timeout_s
  ChildEnd end;                 ///< how it ended (timed out: killed by SIGKILL)
};

/// Runs `body` in a child (ChildProcess::start) and reads its output until its end,
/// `max_output_bytes`, or limits.wall_timeout_s after the start (> 0; else no deadline),
/// whichever comes first. At the deadline the child is killed (SIGKILL). After that the
/// read end is closed (a child still writing gets SIGPIPE) and the child is waited for:
/// it has ended, and left no zombie, when this returns. A crash (a signal) is `end.signal`.
ChildRun runInChildProcess(const ChildProcessLimits& limits, const ChildBody& body,
                           std::size_t max_output_bytes = SIZE_MAX);

}  // namespace tourgen
