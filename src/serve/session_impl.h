#pragma once
// The inside of a session of tourgen serve (session.h), one file per role: session.cpp (the
// queue, the worker, the messages' dispatch), session_plan.cpp (the tour, edits, plans, the
// map), session_player.cpp (the tour's clock and its frames), session_steering.cpp (the
// steering clock and its frames), session_save.cpp (saving and the render job). The live
// tour (pipeline/live_tour.h) does the work; these say it to the page.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tourgen/pipeline/live_tour.h"
#include "tourgen/serve/protocol.h"
#include "tourgen/serve/render_job.h"
#include "tourgen/serve/session.h"

namespace tourgen::serve {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

/// v rounded to 3 decimals (what the page is sent).
double round3(double v);
/// A map point (u, v) as the page's world [x, z] (z = -v), rounded.
Json xz(double u_m, double v_m);

struct Session::Impl {
  const ServeContext& ctx;
  std::shared_ptr<Connection> conn;
  int id;

  // Shared between the network thread and the worker (under mu).
  std::mutex mu;
  std::condition_variable cv;
  std::deque<ClientMessage> queue;  // in arrival order; consecutive drags coalesced
  bool stopping = false;
  bool failed = false;  // the session ended on an error of its own (its connection closes)
  int refusals = 0;
  std::thread worker;

  // The worker's own state.
  LiveTour live;
  std::string map_name;
  // Player
  bool playing = false;
  double speed = 1;
  double t_s = 0;  // the tour's clock where playback stands
  Clock::time_point play_wall;
  double play_t0 = 0;
  int last_frame = -1;
  std::vector<Clock::time_point> sent_times;  // for frames per second achieved
  // Steering's clock: when the next time step is due
  Clock::time_point steer_next;
  // Render job
  std::unique_ptr<RenderJob> job;
  int job_done_sent = -1;  // the progress last said
  std::string saved_path, saved_name;
  std::optional<std::string> saved_text;  // the saved file's bytes, as written

  Impl(const ServeContext& c, std::shared_ptr<Connection> k, int i);

  // Every reply is dumped with bytes that are not UTF-8 replaced (a label, a file name or a
  // parser's message could hold some): dump()'s strict handler throws on them.
  void send(const Json& j);
  void sendError(const std::string& message, const std::string& field = "");

  // session.cpp: the queue and the worker
  bool onText(std::string_view text);
  void run();
  void work(const std::deque<ClientMessage>& batch);
  void handle(const ClientMessage& m);
  void drag(const ClientMessage& m);
  void fail(const std::string& what);

  // session_plan.cpp
  Json tourJson() const;
  void edit(const ClientMessage& m);
  void planNow();
  void sendPlanned(double seconds);
  void sendMap();

  // session_player.cpp
  void sendState();
  void stopPlaying();
  double clockNow() const;
  void play(double new_speed);
  void seek(double t);
  void setSpeed(double new_speed);
  void playTick(bool force);
  void finish();
  Clock::time_point nextFrameDue() const;
  /// Draws `pose` (drawSteering when steering), then sends `meta` as the frame message (with
  /// the guide's visible share and the frames per second achieved) and the JPEG.
  void sendFrame(const FramePose& pose, bool steering_frame, Json meta);

  // session_steering.cpp
  void steer(bool on);
  void stopSteering();  ///< ends steering, said to the page when it was on
  bool steerStep();
  void steerTicks();
  void steerRender();

  // session_save.cpp
  bool onDisk(const std::string& name) const;
  std::string proposedSaveName() const;
  std::string defaultSaveName();
  void save(const ClientMessage& m);
  void render();
  void pollJob();
};

}  // namespace tourgen::serve
