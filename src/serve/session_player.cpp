// A session's player (session_impl.h): the tour's clock, paced to the wall clock at the
// chosen speed, and the frames it reaches, drawn by the live tour and sent to the page.
#include <algorithm>
#include <cmath>

#include "session_impl.h"

namespace tourgen::serve {

void Session::Impl::sendState() {
  send({{"type", "state"}, {"playing", playing}, {"t", t_s}, {"speed", speed}, {"duration", live.duration_s()},
        {"online", live.onlineMode()}, {"frames", live.frames()}, {"steering", live.steering()}});
}

void Session::Impl::stopPlaying() {
  if (playing) {
    t_s = clockNow();
    playing = false;
    sendState();
  }
}

double Session::Impl::clockNow() const {
  if (!playing) return t_s;
  return std::min(live.duration_s(), play_t0 + speed * std::chrono::duration<double>(Clock::now() - play_wall).count());
}

Clock::time_point Session::Impl::nextFrameDue() const {
  const double fps = live.tour().render.fps;
  const double next_t = (last_frame + 1) / fps;
  const double wait_s = std::max(0.0, (next_t - clockNow()) / speed);
  return Clock::now() + std::chrono::microseconds(static_cast<long>(wait_s * 1e6));
}

void Session::Impl::play(double new_speed) {
  if (!live.planned()) return sendError("plan the tour first");
  stopSteering();
  if (t_s >= live.duration_s() - 1e-9) t_s = 0, last_frame = -1;
  speed = new_speed;
  play_t0 = t_s, play_wall = Clock::now(), playing = true;
  std::string why;
  if (!live.seek(t_s, why)) return sendError(why);
  sendState();
  playTick(true);
}

void Session::Impl::seek(double t) {
  if (!live.planned()) return sendError("plan the tour first");
  t = std::clamp(t, 0.0, live.duration_s());
  const bool was = playing;
  playing = false;
  t_s = t, last_frame = -1;
  std::string why;
  if (!live.seek(t, why)) sendError(why);
  if (was) play_t0 = t_s, play_wall = Clock::now(), playing = true;
  sendState();
  playTick(true);
}

void Session::Impl::setSpeed(double new_speed) {
  if (playing) play_t0 = clockNow(), play_wall = Clock::now();
  speed = new_speed;
  sendState();
}

/// Renders the frame the tour's clock is at (when it is a new one) and sends it.
void Session::Impl::playTick(bool force) {
  if (!live.planned()) return;
  const double now = clockNow();
  const double fps = live.tour().render.fps;
  int frame = std::min(live.frames() - 1, static_cast<int>(std::floor(now * fps + 1e-9)));
  if (frame < 0) frame = 0;
  if (frame == last_frame && !force) {
    if (playing && now >= live.duration_s() - 1e-9) finish();
    return;
  }
  if (const std::optional<FramePose> pose = live.playFrame(frame)) {
    Json j = {{"n", frame},
              {"t", pose->t_s},
              {"guide", xz(pose->guide_u_m, pose->guide_v_m)},
              {"camera", xz(pose->camera_u_m, pose->camera_v_m)},
              {"camera_h", round3(pose->camera_h_m)},
              {"playing", playing}};
    if (live.executing()) {
      const OnlineCounts& c = live.executorCounts();
      const OnlineStepResult& last = live.lastExecuted();
      Json executed = Json::array();
      for (const auto& [u_m, v_m] : live.takeExecuted()) executed.push_back(xz(u_m, v_m));
      j["online"] = {{"mode", live.onlineMode()},
                     {"step", live.executorStep()},
                     {"pushes", live.pushes()},
                     {"accepted", c.accepted - c.zero},
                     {"refused", c.collision + c.no_return + c.speed + c.out_of_range},
                     {"collision", c.collision},
                     {"no_return", c.no_return},
                     {"speed", c.speed},
                     {"out_of_range", c.out_of_range},
                     {"last", last.accepted ? "accepted" : toString(last.reason)},
                     {"last_zero", last.zero_command},
                     {"executed", executed},
                     {"micros", last.micros}};
    }
    sendFrame(*pose, false, std::move(j));
  }
  last_frame = frame;
  if (playing && now >= live.duration_s() - 1e-9) finish();
}

void Session::Impl::finish() {
  t_s = live.duration_s();
  playing = false;
  sendState();
}

void Session::Impl::sendFrame(const FramePose& pose, bool steering_frame, Json meta) {
  const LiveImage img = steering_frame ? live.drawSteering(pose) : live.drawFrame(pose);
  if (!img.ok) {
    if (img.no_renderer) playing = false;  // and steering: nothing can be drawn
    return sendError(img.error);
  }
  const auto now = Clock::now();
  sent_times.push_back(now);
  while (!sent_times.empty() && now - sent_times.front() > std::chrono::seconds(1)) sent_times.erase(sent_times.begin());
  meta["type"] = "frame";
  meta["visible"] = round3(img.visible);
  meta["fps"] = playing || live.steering() ? static_cast<double>(sent_times.size()) : 0.0;
  meta["render_ms"] = round3(img.render_ms);
  meta["encode_ms"] = round3(img.encode_ms);
  conn->sendText(meta.dump());
  conn->sendBinary(img.jpeg);
}

}  // namespace tourgen::serve
