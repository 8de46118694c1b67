// ChildProcess and runInChildProcess (child_process.h): a child's output and exit status,
// its memory and CPU limits, the wall timeout, a crash, and no child outliving its parent.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tourgen/base/child_process.h"

#if defined(__SANITIZE_ADDRESS__)
#define TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_UNDER_ASAN 1
#endif
#endif

namespace tourgen {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void writeText(int fd, const std::string& text) {
  [[maybe_unused]] const ssize_t w = ::write(fd, text.data(), text.size());
}

[[noreturn]] void hang() {
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}

/// True once `pid` is gone or a zombie (its new parent may not have waited for it yet).
bool gone(pid_t pid) {
  if (::kill(pid, 0) != 0) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string fields;
  std::getline(stat, fields);
  const std::size_t paren = fields.rfind(')');
  return paren != std::string::npos && paren + 2 < fields.size() && fields[paren + 2] == 'Z';
}

TEST(ChildProcess, AChildThatSucceedsGivesBackItsOutputAndExitStatus) {
  const ChildRun run = runInChildProcess({}, [](const ChildContext& ctx) {
    writeText(ctx.output_fd, "hello ");
    writeText(ctx.output_fd, "parent");
    return 3;
  });
  EXPECT_EQ(run.start_error.call, nullptr);
  EXPECT_EQ(run.output, "hello parent");
  EXPECT_FALSE(run.timed_out);
  EXPECT_TRUE(run.end.exited);
  EXPECT_EQ(run.end.exit_code, 3);
  EXPECT_EQ(run.end.signal, 0);
}

TEST(ChildProcess, OutputStopsAtItsBoundAndTheChildIsStillWaitedFor) {
  const ChildRun run = runInChildProcess(
      {},
      [](const ChildContext& ctx) {
        writeText(ctx.output_fd, "k");
        ::signal(SIGPIPE, SIG_IGN);
        for (int i = 0; i < 1000; ++i) writeText(ctx.output_fd, std::string(4096, 'x'));  // EPIPE once closed
        return 0;
      },
      1);
  EXPECT_EQ(run.output, "k");
  EXPECT_TRUE(run.end.exited);
  EXPECT_EQ(run.end.exit_code, 0);
}

TEST(ChildProcess, AChildOverItsMemoryBoundFailsToAllocate) {
#ifdef TEST_UNDER_ASAN
  GTEST_SKIP() << "RLIMIT_AS is not applied under AddressSanitizer";
#endif
  ChildProcessLimits limits;
  limits.memory_growth_bytes = 64ull << 20;
  const ChildRun run = runInChildProcess(limits, [](const ChildContext& ctx) {
    if (ctx.address_space_limit_bytes != ctx.address_space_at_fork_bytes + (64ull << 20)) return 1;
    try {
      std::vector<char> big(std::size_t(256) << 20, 1);
      return 2;  // more than the bound was given
    } catch (const std::bad_alloc&) {
      writeText(ctx.output_fd, "out of memory");
      return 4;
    }
  });
  EXPECT_EQ(run.output, "out of memory");
  EXPECT_TRUE(run.end.exited);
  EXPECT_EQ(run.end.exit_code, 4);
}

TEST(ChildProcess, AChildPastTheWallTimeoutIsKilled) {
  ChildProcessLimits limits;
  limits.wall_timeout_s = 0.3;
  const auto t0 = Clock::now();
  const ChildRun run = runInChildProcess(limits, [](const ChildContext& ctx) -> int {
    writeText(ctx.output_fd, "started");
    hang();
  });
  const double s = secondsSince(t0);
  EXPECT_TRUE(run.timed_out);
  EXPECT_EQ(run.output, "started");
  EXPECT_FALSE(run.end.exited);
  EXPECT_EQ(run.end.signal, SIGKILL);
  EXPECT_GE(s, 0.3);
  EXPECT_LT(s, 10.0);
}

TEST(ChildProcess, AChildOverItsCpuTimeIsStoppedBySigxcpu) {
  ChildProcessLimits limits;
  limits.cpu_s = 0.5;  // rounded up: 1 s
  limits.wall_timeout_s = 60;
  const ChildRun run = runInChildProcess(limits, [](const ChildContext&) {
    volatile unsigned long spin = 0;
    for (;;) spin = spin + 1;
    return 0;
  });
  EXPECT_FALSE(run.timed_out);
  EXPECT_EQ(run.end.signal, SIGXCPU);
}

TEST(ChildProcess, AChildThatCrashesEndsWithItsSignal) {
  // SIGABRT rather than SIGSEGV, which AddressSanitizer would catch and turn into exit status 1.
  const ChildRun run = runInChildProcess({}, [](const ChildContext&) -> int { std::abort(); });
  EXPECT_FALSE(run.timed_out);
  EXPECT_FALSE(run.end.exited);
  EXPECT_EQ(run.end.signal, SIGABRT);
}

TEST(ChildProcess, AnExceptionOutOfTheFunctionIsAnExitStatus) {
  const ChildRun run = runInChildProcess({}, [](const ChildContext&) -> int { throw std::runtime_error("no"); });
  EXPECT_TRUE(run.end.exited);
  EXPECT_EQ(run.end.exit_code, kChildExitThrew);
}

TEST(ChildProcess, ReadsWaitAtMostUntilTheirDeadlineAndStopReapsTheChild) {
  ChildProcess child;
  ChildStartError error;
  ASSERT_TRUE(child.start({}, [](const ChildContext& ctx) -> int {
    writeText(ctx.output_fd, "a");
    hang();
  }, error));
  const pid_t pid = child.pid();
  ASSERT_GT(pid, 0);
  char c = 0;
  EXPECT_EQ(child.read(&c, 1, Clock::now() + std::chrono::seconds(20)), 1);
  EXPECT_EQ(c, 'a');
  const auto t0 = Clock::now();
  EXPECT_EQ(child.read(&c, 1, t0 + std::chrono::milliseconds(100)), -1);
  EXPECT_GE(secondsSince(t0), 0.1);
  ChildEnd end;
  EXPECT_FALSE(child.waitUntil(Clock::now() + std::chrono::milliseconds(20), end));
  end = child.stop();
  EXPECT_EQ(end.signal, SIGKILL);
  EXPECT_EQ(child.pid(), -1);
  EXPECT_EQ(child.outputFd(), -1);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), -1);  // reaped: no zombie left
  EXPECT_EQ(errno, ECHILD);
}

TEST(ChildProcess, AChildDoesNotOutliveItsParent) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t parent = ::fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {  // starts a child that hangs, tells its pid, and dies without stopping it
    ::close(fds[0]);
    static ChildProcess child;
    ChildStartError error;
    if (!child.start({}, [](const ChildContext&) -> int { hang(); }, error)) _exit(1);
    const int pid = child.pid();
    writeText(fds[1], std::string(reinterpret_cast<const char*>(&pid), sizeof pid));
    _exit(0);
  }
  ::close(fds[1]);
  int grandchild = 0;
  const ssize_t r = ::read(fds[0], &grandchild, sizeof grandchild);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(parent, &status, 0);
  ASSERT_EQ(r, static_cast<ssize_t>(sizeof grandchild));
  ASSERT_GT(grandchild, 0);
  bool is_gone = false;
  for (int k = 0; k < 100 && !is_gone; ++k) {  // at most 10 s
    is_gone = gone(grandchild);
    if (!is_gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!is_gone) ::kill(grandchild, SIGKILL);
  EXPECT_TRUE(is_gone) << "child " << grandchild << " outlived the process that started it";
}

TEST(ChildProcess, NothingToWaitForIsNeitherExitedNorSignalled) {
  ChildProcess child;
  const ChildEnd end = child.stop();
  EXPECT_FALSE(end.exited);
  EXPECT_EQ(end.signal, 0);
  ChildEnd waited;
  EXPECT_TRUE(child.waitUntil(Clock::now(), waited));
  EXPECT_FALSE(waited.exited);
  char c;
  EXPECT_EQ(child.read(&c, 1, Clock::now() + std::chrono::seconds(1)), 0);
}

}  // namespace
}  // namespace tourgen
