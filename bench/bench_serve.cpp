// tourgen serve's goals (issue 20), measured over loopback as a page sees them, without a
// browser (the browser test measures the drag in chromium too):
//  * re-planning the demo tour after moving one stop: at most 0.5 s from the edit sent to
//    the new paths received (moves: a stop to a point of the current walk, fixed seed);
//  * a drag's effect within 150 ms at 640 x 360: from the drag sent to the first frame whose
//    executor counted a push (command -> executor -> render -> encode -> the page's socket);
//  * playback keeps the tour's clock: frames dropped, not slowed (the frame numbers reached
//    against the wall clock), and the frames per second achieved.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tourgen/serve/server.h"
#include "ws_client.h"

namespace {

using tourgen::test::Clock;
using tourgen::test::Json;
using tourgen::test::WsClient;

constexpr unsigned kSeed = 20261218;
constexpr int kMoves = 20, kDrags = 12;
constexpr double kPlaySeconds = 8;

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Figures {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double median() {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
  double max() const { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }
};

}  // namespace

int main() {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / ("tourgen_bench_serve_" + std::to_string(getpid()));
  if (std::filesystem::exists(out)) return 1;  // not ours: never touched
  tourgen::serve::ServeOptions o;
  o.tour_path = std::string(TOURGEN_SOURCE_DIR) + "/tours/factory-demo.yaml";
  o.port = 0;
  o.out_dir = (out / "serve").string();
  o.preview_w = 640, o.preview_h = 360;
  std::printf("bench_serve: tour %s, preview %d x %d, seed %u, %d stop moves, %d drags, %.0f s of playback\n",
              o.tour_path.c_str(), o.preview_w, o.preview_h, kSeed, kMoves, kDrags, kPlaySeconds);
  tourgen::Diagnostics diag;
  std::unique_ptr<tourgen::serve::TourServer> server = tourgen::serve::TourServer::start(o, diag);
  if (!server) {
    std::fprintf(stderr, "bench_serve: cannot start the server: %s\n", diag.firstError() ? diag.firstError()->message.c_str() : "?");
    return 1;
  }
  WsClient c;
  c.keep_seen = c.keep_binaries = false;
  if (c.open(server->port(), "http://127.0.0.1:" + std::to_string(server->port())) != 101) return 1;
  auto t0 = Clock::now();
  c.sendText(R"({"type":"hello"})");
  std::optional<Json> tour = c.next("tour");
  std::optional<Json> planned = c.next("planned", 120);
  if (!tour || !planned) return 1;
  std::printf("  first plan (distance map, guide, camera; the model was loaded and sliced at the start): %.0f ms to the paths\n",
              ms(Clock::now() - t0));

  // Re-planning after moving one stop.
  std::mt19937 rng(kSeed);
  Json stops = (*tour)["tour"]["stops"];
  Figures replan, server_s, refused_ms;
  int refused = 0;
  for (int m = 0; m < kMoves; ++m) {
    // A stop moved along the walk: to where the guide is 1-3 s before or after it.
    const Json& guide = (*planned)["guide"];
    const double dt = (*planned)["dt"].get<double>();
    const std::size_t k = std::uniform_int_distribution<std::size_t>(1, stops.size() - 1)(rng);
    const double arrival = (*planned)["stops"][k]["arrival"].get<double>();
    const double shift_s = std::uniform_real_distribution<double>(1, 3)(rng) * (rng() % 2 ? 1 : -1);
    const std::size_t at = static_cast<std::size_t>(std::clamp((arrival + shift_s) / dt, 0.0, double(guide.size() - 1)));
    const Json kept = stops[k];
    stops[k]["x"] = guide[at][0], stops[k]["z"] = guide[at][1];
    Json edit = {{"type", "edit"}, {"stops", stops}};
    t0 = Clock::now();
    c.sendText(edit.dump());
    c.sendText(R"({"type":"plan"})");
    std::optional<Json> r = c.nextOf({"planned", "plan_error"}, 60);
    if (!r) return 1;
    const double took = ms(Clock::now() - t0);
    if ((*r)["type"] == "planned") {
      replan.add(took);
      planned = r, server_s.add(1e3 * (*r)["report"]["seconds"]["total"].get<double>());
    } else {
      refused_ms.add(took);
      if (++refused == 1) std::printf("  (a refused move: %s)\n", (*r)["message"].get<std::string>().c_str());
      stops[k] = kept;  // back to where it planned
    }
  }
  if (refused) {  // the last plan stands for the rest
    c.sendText(Json({{"type", "edit"}, {"stops", stops}}).dump());
    c.sendText(R"({"type":"plan"})");
    if (!c.next("planned", 60)) return 1;
  }
  std::printf("  re-plan after moving one stop: median %.0f ms, max %.0f ms to the new paths over %zu moves (the server's "
              "plan: median %.0f ms, max %.0f ms) (goal: at most 500 ms); %d moves refused by the planner, its message "
              "after median %.0f ms, max %.0f ms\n",
              replan.median(), replan.max(), replan.v.size(), server_s.median(), server_s.max(), refused, refused_ms.median(),
              refused_ms.max());

  // Playback keeps the tour's clock.
  c.sendText(R"({"type":"edit","online":"off"})");
  c.sendText(R"({"type":"seek","t":0})");
  c.next("edited");
  c.sendText(R"({"type":"play","speed":1})");
  int frames = 0, first_n = -1, last_n = -1;
  Figures render_ms, encode_ms;
  double first_t = 0, last_t = 0;
  Clock::time_point first_at;
  while (first_n < 0 || ms(Clock::now() - first_at) < kPlaySeconds * 1000) {
    std::optional<Json> f = c.next("frame", 10);
    if (!f) return std::fprintf(stderr, "bench_serve: no frame within 10 s\n"), 1;
    if (first_n < 0) first_n = (*f)["n"].get<int>(), first_t = (*f)["t"].get<double>(), first_at = Clock::now();
    ++frames, last_n = (*f)["n"].get<int>(), last_t = (*f)["t"].get<double>();
    render_ms.add((*f)["render_ms"].get<double>()), encode_ms.add((*f)["encode_ms"].get<double>());
  }
  const double wall_s = ms(Clock::now() - first_at) / 1000;
  c.sendText(R"({"type":"pause"})");
  std::printf("  playback: %d frames drawn in %.2f s of wall time (%.1f frames/s) while the tour's clock went %.2f s "
              "(frames %d..%d of the %.0f frames/s tour: %d dropped, none slowed); render %.0f ms, encode %.1f ms per frame "
              "(medians)\n",
              frames, wall_s, frames / wall_s, last_t - first_t, first_n, last_n, (*tour)["tour"]["fps"].get<double>(),
              last_n - first_n + 1 - frames, render_ms.median(), encode_ms.median());

  // A drag's effect.
  c.sendText(R"({"type":"edit","online":"safe-path"})");
  c.next("edited");
  c.sendText(R"({"type":"seek","t":0})");
  c.sendText(R"({"type":"play","speed":1})");
  std::optional<Json> f = c.next("frame", 30);
  int pushes = 0;
  Figures drag;
  for (int d = 0; d < kDrags && f; ++d) {
    if (!(f = c.next("frame", 10))) break;
    // A push each way in turn (farther, nearer), as a user's drag right and left.
    const std::string cmd = std::string(R"({"type":"drag","dx":)") + (d % 2 ? "-0.3" : "0.3") + R"(,"dy":0})";
    const auto sent = Clock::now();
    c.sendText(cmd);
    while ((f = c.next("frame", 10)) && (!f->contains("online") || (*f)["online"]["pushes"].get<int>() <= pushes)) {
    }
    if (!f) break;
    drag.add(ms(Clock::now() - sent));
    pushes = (*f)["online"]["pushes"].get<int>();
    c.sendText(R"({"type":"drag_end"})");
    for (int k = 0; k < 6 && (f = c.next("frame", 10)); ++k) {  // a few frames between drags
    }
    if (f && f->contains("online")) pushes = (*f)["online"]["pushes"].get<int>();
  }
  c.sendText(R"({"type":"pause"})");
  std::printf("  drag to the first frame counting it: median %.0f ms, max %.0f ms over %zu drags (goal: within 150 ms)\n",
              drag.median(), drag.max(), drag.v.size());
  server->stop();
  std::error_code ec;
  std::filesystem::remove_all(out, ec);
  return 0;
}
