// A session's steering (session_impl.h): the guide walked by the keys in real time, one
// time step of the tour's clock at a time, and the frame of the latest step.
#include "session_impl.h"

namespace tourgen::serve {

void Session::Impl::steer(bool on) {
  if (!on) return stopSteering();
  if (!live.planned()) return sendError("plan the tour first: steering walks its map");
  stopPlaying();
  std::string why;
  if (!live.startSteering(t_s, why)) return sendError(why);
  sendState();
  steer_next = Clock::now() + std::chrono::microseconds(static_cast<long>(live.dt_s() * 1e6));
  if (steerStep()) steerRender();
}

void Session::Impl::stopSteering() {
  if (!live.steering()) return;
  live.stopSteering();
  sendState();
}

/// One time step of steering (cheap: microseconds). False when steering ended.
bool Session::Impl::steerStep() {
  std::string why;
  if (live.steerStep(why)) return true;
  sendError(why);
  sendState();
  return false;
}

/// Every time step the clock passed is walked (at most 20 at once: after a stall the clock
/// starts again from now); only the last is drawn.
void Session::Impl::steerTicks() {
  if (!live.steering() || Clock::now() < steer_next) return;
  const auto dt = std::chrono::microseconds(static_cast<long>(live.dt_s() * 1e6));
  int n = 0;
  for (; live.steering() && Clock::now() >= steer_next && n < 20; ++n) {
    steer_next += dt;
    if (!steerStep()) break;
  }
  if (live.steering() && Clock::now() >= steer_next) steer_next = Clock::now() + dt;
  if (live.steering() && n) steerRender();
}

/// The frame of the latest steering step (steps the renderer could not keep up with are
/// not drawn: the guide walks in real time).
void Session::Impl::steerRender() {
  const double dt = live.dt_s();
  const SteerStatus s = live.steerStatus();
  const FramePose pose = live.steeringFrame();
  Json j = {{"n", s.step - 1},
            {"t", (s.step - 1) * dt},
            {"guide", xz(s.guide_u_m, s.guide_v_m)},
            {"camera", xz(s.camera_u_m, s.camera_v_m)},
            {"camera_h", round3(pose.camera_h_m)},
            {"playing", true},
            {"steer", {{"in_sight", s.in_sight}, {"lost_steps", s.lost_steps}, {"lost_moments", s.lost_moments},
                       {"longest_lost_s", s.longest_lost_steps * dt}, {"step_us", round3(s.step_us)},
                       {"step_us_max", round3(s.step_us_max)}, {"speed", round3(s.speed_mps)}}}};
  sendFrame(pose, true, std::move(j));
}

}  // namespace tourgen::serve
