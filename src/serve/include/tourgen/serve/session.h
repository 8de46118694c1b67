#pragma once
// One page's session of tourgen serve: its own copy of the tour as edited, its own plan
// (the pipeline of `tourgen plan`: planWalk + planCameraOf on its copy of the server's
// world, kept between plans with its distance map), its own player and renderer. Two tabs are two sessions and share nothing but the
// read-only context and the file registry.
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
//   frame    {n, t, guide, camera, fps, online?}  followed by one binary message: the JPEG
//   saved    {file, url}
//   render   {state, done, total, files?, message?}
//   error    {message, field?}              a refused message
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "tourgen/layout/layout.h"
#include "tourgen/scene/scene.h"
#include "tourgen/serve/protocol.h"
#include "tourgen/tour/tour.h"

namespace tourgen::serve {

/// The files the server may send: its own page and pictures in memory, and files a session
/// wrote. A request names an entry exactly; nothing else reaches the file system.
/// Thread-safe.
class FileRegistry {
 public:
  struct Entry {
    std::string content_type;
    std::shared_ptr<const std::string> bytes;  ///< in memory, or
    std::string path;                          ///< a file tourgen wrote (read when sent)
  };
  void putBytes(const std::string& name, std::string bytes, const std::string& content_type);
  void putFile(const std::string& name, const std::string& path, const std::string& content_type);
  void remove(const std::string& name);
  std::optional<Entry> get(const std::string& name) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;
};

/// The names pages save their tours under (OUT/<name>.yaml and the render folder OUT/<name>/):
/// each name belongs to the first session that saves under it, for the server's life, so two
/// tabs never write over each other's tour or video. Thread-safe.
class SaveNames {
 public:
  /// Takes `name` for session `id`: true when it was free or is this session's already.
  bool claim(const std::string& name, int id);
  /// The session that holds `name`; 0 when none does.
  int owner(const std::string& name) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, int> owners_;
};

/// The model and its layouts, loaded and sliced once at the server's start, before any other
/// thread exists: the model reader forks (scene/isolation.h), and a fork beside running
/// threads can leave the child waiting on a lock one of them held. Sessions copy it.
struct ServeWorld {
  Scene scene;
  Layout layout;
  std::string key;  ///< worldKeyOf(base): a session's tour must slice the same world
};

/// What every session reads: fixed at the server's start.
struct ServeContext {
  Tour base;                 ///< the tour the server started with
  std::shared_ptr<const ServeWorld> world;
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
