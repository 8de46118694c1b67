// ChildProcess and runInChildProcess: fork, limits, a death signal, a pipe read under a
// deadline. See child_process.h.
#include "tourgen/base/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <thread>

#if defined(__SANITIZE_ADDRESS__)
#define TOURGEN_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TOURGEN_UNDER_ASAN 1
#endif
#endif

namespace tourgen {
namespace {

constexpr double kMaxSeconds = 1e9;  // a limit beyond this (31 years) is taken as this

/// This process's address space [bytes] (the first field of /proc/self/statm, in pages).
[[maybe_unused]] unsigned long long addressSpaceBytes() {  // unused under ASan
  unsigned long long pages = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%llu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  return pages * static_cast<unsigned long long>(sysconf(_SC_PAGESIZE));
}

/// No core dumps, CPU time, and the address space as forked (libraries, the parent's data)
/// grown by the budget, no more. Fills in what `ctx` says of the address space.
void applyLimits(const ChildProcessLimits& limits, ChildContext& ctx) {
  const rlimit no_core{0, 0};
  setrlimit(RLIMIT_CORE, &no_core);
  if (limits.cpu_s > 0) {
    const rlim_t s = static_cast<rlim_t>(std::ceil(std::min(limits.cpu_s, kMaxSeconds)));
    const rlimit cpu{s, s + 1};
    setrlimit(RLIMIT_CPU, &cpu);
  }
#ifndef TOURGEN_UNDER_ASAN
  const unsigned long long now = addressSpaceBytes();
  ctx.address_space_at_fork_bytes = now;
  if (limits.memory_growth_bytes > 0 && now > 0) {
    const rlim_t bytes = static_cast<rlim_t>(now + limits.memory_growth_bytes);
    const rlimit as{bytes, bytes};
    if (setrlimit(RLIMIT_AS, &as) == 0) ctx.address_space_limit_bytes = bytes;
  }
#else
  (void)ctx;  // ASan reserves terabytes of address space: no RLIMIT_AS under it
#endif
}

[[noreturn]] void runChild(pid_t parent, int output_fd, const ChildProcessLimits& limits, const ChildBody& body) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) _exit(kChildExitParentGone);
  ChildContext ctx;
  ctx.output_fd = output_fd;
  applyLimits(limits, ctx);
  int status = kChildExitThrew;
  try {
    status = body(ctx);
  } catch (...) {
  }
  _exit(status);
}

ChildEnd endOf(int status) {
  ChildEnd end;
  if (WIFEXITED(status)) end.exited = true, end.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) end.signal = WTERMSIG(status);
  return end;
}

}  // namespace

ChildProcess::~ChildProcess() { stop(); }

bool ChildProcess::start(const ChildProcessLimits& limits, const ChildBody& body, ChildStartError& error) {
  stop();
  int fds[2] = {-1, -1};
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    error = {"pipe2", errno};
    return false;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    error = {"fork", errno};
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    runChild(parent, fds[1], limits, body);
  }
  ::close(fds[1]);
  pid_ = pid;
  fd_ = fds[0];
  return true;
}

long ChildProcess::read(void* data, std::size_t n, std::chrono::steady_clock::time_point deadline) {
  if (fd_ < 0) return 0;
  for (;;) {
    const double left_ms =
        std::chrono::duration<double, std::milli>(deadline - std::chrono::steady_clock::now()).count();
    if (left_ms <= 0) return -1;
    pollfd pfd{fd_, POLLIN, 0};
    const int pr = ::poll(&pfd, 1, static_cast<int>(std::min(std::ceil(left_ms), double{INT_MAX})));
    if (pr < 0 && errno == EINTR) continue;
    if (pr < 0) return 0;
    if (pr == 0) continue;  // the deadline is checked above
    const ssize_t r = ::read(fd_, data, n);
    if (r < 0 && errno == EINTR) continue;
    return r > 0 ? static_cast<long>(r) : 0;
  }
}

void ChildProcess::closeOutput() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

ChildEnd ChildProcess::wait() {
  if (pid_ <= 0) return {};
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return r > 0 ? endOf(status) : ChildEnd{};
}

bool ChildProcess::waitUntil(std::chrono::steady_clock::time_point deadline, ChildEnd& end) {
  end = {};
  while (pid_ > 0) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      end = endOf(status);
      return true;
    }
    if (r < 0 && errno != EINTR) {  // not our child any more (SIGCHLD ignored?)
      pid_ = -1;
      return true;
    }
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

ChildEnd ChildProcess::stop() {
  closeOutput();
  if (pid_ <= 0) return {};
  ::kill(pid_, SIGKILL);
  return wait();
}

ChildRun runInChildProcess(const ChildProcessLimits& limits, const ChildBody& body, std::size_t max_output_bytes) {
  ChildRun run;
  const auto started = std::chrono::steady_clock::now();
  const auto deadline = limits.wall_timeout_s > 0
                            ? started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                            std::chrono::duration<double>(std::min(limits.wall_timeout_s, kMaxSeconds)))
                            : std::chrono::steady_clock::time_point::max();
  ChildProcess child;
  if (!child.start(limits, body, run.start_error)) return run;
  char buf[1 << 16];
  while (run.output.size() < max_output_bytes) {
    const long r = child.read(buf, std::min(sizeof buf, max_output_bytes - run.output.size()), deadline);
    if (r < 0) {
      run.timed_out = true;
      run.end = child.stop();
      return run;
    }
    if (r == 0) break;
    run.output.append(buf, static_cast<std::size_t>(r));
  }
  child.closeOutput();
  run.end = child.wait();
  return run;
}

}  // namespace tourgen
