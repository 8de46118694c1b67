#pragma once
// "Render video" of tourgen serve: `tourgen run TOUR --out DIR --size WxH` in a child process
// (its own process group), its progress read from the lines it prints on stderr. The child
// is this program, so the video is exactly what `tourgen run` makes; a crash of the render
// ends the job, not the server.
#include <memory>
#include <string>

namespace tourgen::serve {

class RenderJob {
 public:
  enum class State { Running, Done, Failed };
  struct Progress {
    State state = State::Running;
    int done = 0, total = 0;
    std::string message;  ///< Failed: the child's last error line, or how it ended
  };
  /// Starts the child. nullptr with `why` when it cannot be started.
  static std::unique_ptr<RenderJob> start(const std::string& tourgen_exe, const std::string& tour_file,
                                          const std::string& out_dir, int width, int height, std::string& why);
  ~RenderJob();  ///< cancels a running child
  RenderJob(const RenderJob&) = delete;
  RenderJob& operator=(const RenderJob&) = delete;
  /// Reads what the child printed so far (never blocks) and whether it ended.
  Progress poll();
  bool running() const { return state_ == State::Running; }
  void cancel();
  const std::string& outDir() const { return out_dir_; }

 private:
  RenderJob() = default;
  int pid_ = -1, fd_ = -1;
  State state_ = State::Running;
  std::string out_dir_, pending_, last_error_;
  int done_ = 0, total_ = 0;
};

}  // namespace tourgen::serve
