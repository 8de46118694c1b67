#pragma once
// One page's session of tourgen serve: the protocol side of a LiveTour (pipeline/live_tour.h:
// the tour as edited, its plans on a copy of the server's world, the executor, steering, the
// renderer), with the page's player (the tour's clock), its saves and its render job. Two
// tabs are two sessions and share nothing but the read-only context and the file registry.
//
// Threads: onText() runs on the network thread and only parses, checks and queues (at most
// kMaxQueued messages, handled in the order they came; a drag right after a drag replaces it,
// the latest wins, and nothing else is merged or moved). Everything else — planning,
// the on-line executor, rendering, JPEG encoding, sending frames — runs on the session's
// own worker thread. Frames are rendered for the tour's clock: when rendering or the client
// cannot keep up, frames are skipped (never queued), and each frame message says the frames
// per second achieved.
//
// Replies (server -> client, JSON text unless said):
//   tour     {tour, map, limits}            to hello: the tour as held, the map's picture and its view
//   planned  {guide, camera, stops, report} after plan (and after hello)
//   plan_error {message, field, status}     the planner's one message; field like "stops[2]"
//   state    {playing, t, speed, duration, online}
//   frame    {n, t, guide, camera, camera_h, fps, online?}  followed by one binary message: the
//            JPEG; camera_h is the camera's height above the floor [m] in that frame
//   (tour's camera: {l_min, l_max, l_neutral, angle_range, height, height_levels}; height_levels
//   is {min, max, step, neutral} [m] with camera height levels, else null)
//   saved    {file, url}
//   render   {state, done, total, files?, message?}
//   error    {message, field?}              a refused message
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tourgen/pipeline/live_tour.h"
#include "tourgen/serve/file_registry.h"
#include "tourgen/serve/protocol.h"
#include "tourgen/tour/tour.h"

namespace tourgen::serve {

/// What every session reads: fixed at the server's start.
struct ServeContext {
  Tour base;                 ///< the tour the server started with
  std::shared_ptr<const LiveWorld> world;  ///< loaded before any thread of the server's (live_tour.h)
  std::string out_dir;       ///< absolute; saved tours and renders go here (a folder tourgen owns)
  std::string tourgen_exe;   ///< this program, for render jobs
  int preview_w = 640, preview_h = 360, jpeg_quality = 80;
  FileRegistry* files = nullptr;
  SaveNames* names = nullptr;
  std::vector<std::string> inputs;  ///< the tour and model files (never written)
};

/// How a session talks to its page (the WebSocket connection; a test double in tests).
class Connection {
 public:
  virtual ~Connection() = default;
  virtual bool sendText(const std::string& text) = 0;
  virtual bool sendBinary(const std::vector<uint8_t>& bytes) = 0;
  /// Ends the connection from the server's side (a session that failed); idempotent.
  virtual void close() = 0;
};

inline constexpr std::size_t kMaxQueued = 64;

class Session {
 public:
  Session(const ServeContext& ctx, std::shared_ptr<Connection> conn, int id);
  ~Session();  ///< stops the worker and joins it
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// A text message from the page (network thread), any bytes. A refused message gets an
  /// error reply; false when the connection should close (a message over kMaxMessageBytes, a
  /// flood: more than kMaxQueued messages waiting, kMaxRefusals times; or the session ended
  /// on an error of its own). Never throws: an exception while handling a message (here or
  /// on the worker) ends this session and its connection with an error reply, not the process.
  bool onText(std::string_view text);
  /// Stops the worker (idempotent).
  void stop();

  static constexpr int kMaxRefusals = 100;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tourgen::serve
