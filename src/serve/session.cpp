// One page's session of tourgen serve (session.h): the queue the network thread fills, the
// worker that empties it, and each message's handler.
#include "tourgen/serve/session.h"

#include <cmath>

#include "session_impl.h"
#include "tourgen/base/json_text.h"

namespace tourgen::serve {

double round3(double v) { return std::round(v * 1000) / 1000; }

Json xz(double u_m, double v_m) { return Json::array({round3(u_m), round3(-v_m)}); }

Session::Impl::Impl(const ServeContext& c, std::shared_ptr<Connection> k, int i)
    : ctx(c), conn(std::move(k)), id(i), live(c.base, c.world, c.preview_w, c.preview_h, c.jpeg_quality) {}

void Session::Impl::send(const Json& j) { conn->sendText(jsonText(j, -1)); }

void Session::Impl::sendError(const std::string& message, const std::string& field) { conn->sendText(errorReply(message, field)); }

// ---- the worker -------------------------------------------------------------------------

void Session::Impl::handle(const ClientMessage& m) {
  switch (m.type) {
    case MessageType::Hello:
      send({{"type", "tour"}, {"tour", tourJson()}, {"session", id}, {"save_name", proposedSaveName()},
            {"limits", {{"stops", kMaxStops}, {"preferences", kMaxPreferences}, {"message_bytes", kMaxMessageBytes}}},
            {"preview", {ctx.preview_w, ctx.preview_h}}});
      if (!live.planned()) planNow();
      else sendPlanned(0), sendMap();
      break;
    case MessageType::Edit: edit(m); break;
    case MessageType::Plan: planNow(); break;
    case MessageType::Play: play(m.speed); break;
    case MessageType::Pause: stopPlaying(); break;
    case MessageType::Seek: seek(m.t_s); break;
    case MessageType::Speed: setSpeed(m.speed); break;
    case MessageType::Drag: drag(m); break;
    case MessageType::DragEnd: live.endDrag(); break;
    case MessageType::Steer: steer(m.on); break;
    case MessageType::Key:
      live.steerKeys(m.forward, m.turn);
      if (!live.steering()) sendError("steering is off: the keys walk the guide in steering mode");
      break;
    case MessageType::Save: save(m); break;
    case MessageType::Render: render(); break;
  }
}

void Session::Impl::drag(const ClientMessage& m) {
  live.drag(m.dx, m.dy, m.height);
  std::string field;
  if (!playing) {
    sendError("drag during playback: the camera is modified while the tour plays");
  } else if (const std::string why = live.whyNoDrags(field); !why.empty()) {
    sendError(why, field);
  } else if (live.executing()) {
    playTick(true);  // the push decides the next step now, and shows in this frame
  }
}

void Session::Impl::run() {
  for (;;) {
    std::deque<ClientMessage> batch;
    {
      std::unique_lock<std::mutex> lock(mu);
      const auto until = live.steering() ? steer_next
                         : playing       ? nextFrameDue()
                         : job           ? Clock::now() + std::chrono::milliseconds(250)
                                         : Clock::time_point::max();
      auto ready = [&] { return stopping || !queue.empty(); };
      if (until == Clock::time_point::max()) cv.wait(lock, ready);
      else cv.wait_until(lock, until, ready);
      if (stopping) break;
      batch.swap(queue);
    }
    try {
      work(batch);
    } catch (const std::exception& e) {
      fail(e.what());
      break;
    } catch (...) {
      fail("unknown exception");
      break;
    }
  }
  if (job) job->cancel();
  if (!map_name.empty()) ctx.files->remove(map_name);
  live.releaseRenderer();
}

/// An error of the session's own: said to its page, then the session and its connection
/// end (other pages and the server go on).
void Session::Impl::fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(mu);
    failed = true;
  }
  try {
    sendError("internal error in this page's session (" + what + "): the session ends; reload the page to start again");
  } catch (...) {
  }
  conn->close();
}

/// The worker's turn: the messages in the order they came, then the clock's work.
void Session::Impl::work(const std::deque<ClientMessage>& batch) {
  for (const ClientMessage& m : batch) handle(m);
  if (playing) playTick(false);
  steerTicks();
  pollJob();
}

// ---- the network thread -----------------------------------------------------------------

Session::Session(const ServeContext& ctx, std::shared_ptr<Connection> conn, int id)
    : impl_(std::make_unique<Impl>(ctx, std::move(conn), id)) {
  impl_->worker = std::thread([this] { impl_->run(); });
}

Session::~Session() { stop(); }

void Session::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  if (impl_->worker.joinable()) impl_->worker.join();
}

bool Session::onText(std::string_view text) {
  try {
    return impl_->onText(text);
  } catch (const std::exception& e) {
    impl_->fail(e.what());
  } catch (...) {
    impl_->fail("unknown exception");
  }
  return false;
}

bool Session::Impl::onText(std::string_view text) {
  {
    std::lock_guard<std::mutex> lock(mu);
    if (failed) return false;
  }
  if (text.size() > kMaxMessageBytes) {
    sendError("the message is " + std::to_string(text.size()) + " bytes; at most " + std::to_string(kMaxMessageBytes) +
              " are taken: closing the connection");
    return false;
  }
  std::string why, field;
  std::optional<ClientMessage> m = parseClientMessage(text, why, field);
  if (!m) {
    sendError(why, field);
    std::lock_guard<std::mutex> lock(mu);
    return ++refusals <= kMaxRefusals;
  }
  bool dropped = false, keep = true;
  const MessageType type = m->type;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (type == MessageType::Drag && !queue.empty() && queue.back().type == MessageType::Drag) {
      queue.back() = std::move(*m);  // the latest of consecutive drags: nothing overtakes
    } else if (queue.size() >= kMaxQueued) {
      dropped = true, keep = ++refusals <= kMaxRefusals;
    } else {
      queue.push_back(std::move(*m));
    }
  }
  if (dropped) {  // said outside the lock: a client that does not read blocks only this thread
    sendError(std::string("too many messages waiting (") + std::to_string(kMaxQueued) + "); this " + toString(type) +
              " was dropped" + (keep ? "" : ": closing the connection"));
    return keep;
  }
  cv.notify_all();
  return true;
}

}  // namespace tourgen::serve
