// The background render of tourgen serve (render_job.h).
#include "tourgen/serve/render_job.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

extern char** environ;

namespace tourgen::serve {

std::unique_ptr<RenderJob> RenderJob::start(const std::string& exe, const std::string& tour_file, const std::string& out_dir,
                                            int width, int height, std::string& why) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return why = std::strerror(errno), nullptr;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&at, 0);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {exe, "run", tour_file, "--out", out_dir, "--size", size};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, &at, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    why = std::string("cannot start ") + exe + ": " + std::strerror(rc);
    return nullptr;
  }
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  std::unique_ptr<RenderJob> j(new RenderJob());
  j->pid_ = pid, j->fd_ = fds[0], j->out_dir_ = out_dir;
  return j;
}

RenderJob::~RenderJob() {
  cancel();
  if (fd_ >= 0) close(fd_);
}

void RenderJob::cancel() {
  if (pid_ > 0 && state_ == State::Running) {
    kill(-pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    state_ = State::Failed, last_error_ = "cancelled";
  }
  pid_ = -1;
}

RenderJob::Progress RenderJob::poll() {
  char buf[4096];
  for (;;) {  // what the child printed (bounded: only the unfinished last line is kept)
    const ssize_t n = fd_ >= 0 ? read(fd_, buf, sizeof buf) : 0;
    if (n <= 0) break;
    pending_.append(buf, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = pending_.find_first_of("\n\r")) != std::string::npos) {
      const std::string line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      int d = 0, t = 0;
      if (std::sscanf(line.c_str(), "render: %d/%d frames", &d, &t) == 2) done_ = d, total_ = t;
      else if (line.find("error") != std::string::npos) last_error_ = line.substr(0, 400);
    }
    if (pending_.size() > 8192) pending_.erase(0, pending_.size() - 8192);
  }
  if (state_ == State::Running && pid_ > 0) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        state_ = State::Done, done_ = total_ = std::max(done_, total_);
      } else {
        state_ = State::Failed;
        if (last_error_.empty())
          last_error_ = WIFSIGNALED(status) ? "the render ended by signal " + std::to_string(WTERMSIG(status))
                                            : "the render exited with status " + std::to_string(WEXITSTATUS(status));
      }
    }
  }
  return Progress{state_, done_, total_, state_ == State::Failed ? last_error_ : ""};
}

}  // namespace tourgen::serve
