// tourgen serve over loopback without a browser: the page and nothing else over HTTP, and
// the WebSocket protocol's good and bad messages (server.h, session.h). A small client of
// our own speaks raw WebSocket frames, so the tests can send what a browser never would
// (fragments, oversize frames, other origins). Every wait is bounded.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "test_paths.h"
#include "ws_client.h"
#include "tourgen/serve/protocol.h"
#include "tourgen/serve/server.h"
#include "tourgen/serve/session.h"
#include "tourgen/tour/tour.h"
#include "tourgen/video/jpeg_io.h"

namespace tourgen::serve {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using tourgen::test::ScratchDir;
using tourgen::test::sourcePath;
using tourgen::test::WsClient;
using tourgen::test::httpStatus;

class ServeServer : public ::testing::Test {
 protected:
  void SetUp() override {
    ServeOptions o;
    o.tour_path = sourcePath("tours/factory-demo.yaml");
    o.port = 0;
    o.out_dir = (scratch.dir / "out").string();
    o.preview_w = 160, o.preview_h = 90;
    o.max_sessions = 3;
    Diagnostics diag;
    server = TourServer::start(o, diag);
    ASSERT_TRUE(server) << (diag.firstError() ? diag.firstError()->message : "?");
    port = server->port();
    origin = "http://127.0.0.1:" + std::to_string(port);
  }
  /// A client that has said hello and received the tour and the first plan.
  std::unique_ptr<WsClient> hello() {
    auto c = std::make_unique<WsClient>();
    EXPECT_EQ(c->open(port, origin), 101);
    c->sendText(R"({"type":"hello"})");
    EXPECT_TRUE(c->next("tour"));
    EXPECT_TRUE(c->next("planned", 60));
    return c;
  }
  ScratchDir scratch{"serve"};
  std::unique_ptr<TourServer> server;
  int port = 0;
  std::string origin;
};

TEST_F(ServeServer, ServesThePageAndNothingElse) {
  std::string body;
  EXPECT_EQ(httpStatus(port, "GET", "/", &body), 200);
  EXPECT_NE(body.find("<canvas id=\"map\""), std::string::npos);
  EXPECT_EQ(httpStatus(port, "GET", "/app.js", &body), 200);
  EXPECT_NE(body.find("new WebSocket"), std::string::npos);
  EXPECT_EQ(httpStatus(port, "GET", "/app.css"), 200);
  // Nothing the page does not need, however the path is spelt.
  const std::string tour = sourcePath("tours/factory-demo.yaml");
  for (const std::string& p :
       {std::string("/../etc/passwd"), std::string("/files/../../etc/passwd"), std::string("/files/%2e%2e/%2e%2e/etc/passwd"),
        std::string("/files/..%2f..%2fetc%2fpasswd"), std::string("//etc/passwd"), std::string("/etc/passwd"),
        std::string("/files//etc/passwd"), std::string("/files/"), std::string("/files"), std::string("/index.html/../../etc/passwd"),
        std::string("/%2fetc%2fpasswd"), std::string("/tours/factory-demo.yaml"), std::string("/CMakeLists.txt"),
        std::string("/files/") + tour, std::string("/files/%2f") + tour.substr(1),
        std::string("/files/map-1.svg/../../../etc/passwd"), std::string("/.tourgen-output"),
        std::string("/files/.tourgen-output"), std::string("/ws")})
    EXPECT_EQ(httpStatus(port, "GET", p), 404) << p;
  // A NUL (or any control byte) in the path names nothing: never a name cut short there.
  for (const char* p : {"/app.js%00.png", "/index.html%00.txt", "/files/map-1.svg%00/../../etc/passwd", "/files/%00/etc/passwd",
                        "/app.js%0a", "/%7f", "/app.js%", "/app.js%2", "/app.js%zz"})
    EXPECT_EQ(httpStatus(port, "GET", p), 404) << p;
  EXPECT_EQ(httpStatus(port, "POST", "/"), 405);
  EXPECT_EQ(httpStatus(port, "PUT", "/files/x.yaml"), 405);
}

TEST_F(ServeServer, ThePageNeedsNoNetworkBeyondThisServer) {
  // Every asset is served by tourgen: the page names no other host (no CDN, no font service),
  // and its WebSocket goes to the host it came from.
  for (const char* asset : {"/", "/app.js", "/app.css"}) {
    std::string body;
    ASSERT_EQ(httpStatus(port, "GET", asset, &body), 200) << asset;
    EXPECT_EQ(body.find("http://"), std::string::npos) << asset;
    EXPECT_EQ(body.find("https://"), std::string::npos) << asset;
    EXPECT_EQ(body.find("src=\"//"), std::string::npos) << asset;
    EXPECT_EQ(body.find("href=\"//"), std::string::npos) << asset;
    EXPECT_EQ(body.find("@import"), std::string::npos) << asset;
  }
  std::string js;
  httpStatus(port, "GET", "/app.js", &js);
  EXPECT_NE(js.find("'ws://' + location.host + '/ws'"), std::string::npos);
}

TEST_F(ServeServer, HelloSendsTheTourThePlanAndTheMap) {
  WsClient c;
  ASSERT_EQ(c.open(port, origin), 101);
  c.sendText(R"({"type":"hello"})");
  const std::optional<Json> tour = c.next("tour");
  ASSERT_TRUE(tour);
  EXPECT_EQ((*tour)["tour"]["stops"].size(), 6u);
  const std::optional<Json> planned = c.next("planned", 60);
  ASSERT_TRUE(planned);
  EXPECT_GT((*planned)["guide"].size(), 100u);
  EXPECT_EQ((*planned)["guide"].size(), (*planned)["camera"].size());
  EXPECT_EQ((*planned)["stops"].size(), 6u);
  EXPECT_GT((*planned)["duration"].get<double>(), 60);
  const std::optional<Json> map = c.next("map");
  ASSERT_TRUE(map);
  EXPECT_GT((*map)["view"]["scale"].get<double>(), 0);
  std::string svg;
  EXPECT_EQ(httpStatus(port, "GET", (*map)["url"].get<std::string>(), &svg), 200);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
}

TEST_F(ServeServer, RefusesBadMessagesWithTheFieldAndKeepsServing) {
  auto c = hello();
  const std::pair<std::string, std::string> bad[] = {
      {"{not json", ""},
      {R"({"type":"fly"})", "type"},
      {R"({"type":"hello","x":1})", "x"},
      {R"({"type":"edit","stops":[{"x":1,"z":2,"dwell":-5}]})", "stops[0].dwell"},
      {R"({"type":"edit","stops":[{"x":"far","z":2}]})", "stops[0].x"},
      {R"({"type":"seek","t":-3})", "t"},
      {R"({"type":"save","name":"../../etc/x"})", "name"},
      {R"({"type":"drag","dx":5,"dy":0})", "dx"},
      // h0 and a fifth weight need camera height levels (the demo has one height, 1.7 m).
      {R"({"type":"edit","preferences":[{"from":0,"to":5,"h0":2.1}]})", "preferences[0].h0"},
      {R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,1,1,1,1]}]})", "preferences[0].w[4]"},
  };
  for (const auto& [text, field] : bad) {
    ASSERT_TRUE(c->sendText(text));
    const std::optional<Json> e = c->next("error", 10);
    ASSERT_TRUE(e) << text;
    EXPECT_EQ(e->value("field", ""), field) << text;
    EXPECT_FALSE((*e)["message"].get<std::string>().empty());
  }
  c->sendFrame(2, "\x01\x02\x03");  // binary: only JSON text is taken
  ASSERT_TRUE(c->next("error", 10));
  // Still serving this connection.
  c->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(c->next("planned", 60));
}

TEST_F(ServeServer, PlanErrorsNameTheStop) {
  auto c = hello();
  c->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10},{"x":5000,"z":0,"label":"far away"}]})");
  ASSERT_TRUE(c->next("edited"));
  c->sendText(R"({"type":"plan"})");
  const std::optional<Json> e = c->next("plan_error", 60);
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["field"], "stops[1]");
  EXPECT_NE((*e)["message"].get<std::string>().find("outside the model"), std::string::npos) << *e;
  EXPECT_EQ((*e)["status"], "bad input");
  // Playing without a plan is refused, not a crash.
  c->sendText(R"({"type":"play"})");
  EXPECT_TRUE(c->next("error", 10));
}

TEST_F(ServeServer, AnEditsWorkIsEstimatedBeforeAnyLegIsPlanned) {
  // The page's edits get a tour file's estimates (checkTourWork): 64 stops of an hour each
  // are refused from their dwells before the walk is sampled, naming the figure.
  auto c = hello();
  std::string stops;
  for (int k = 0; k < 64; ++k) stops += std::string(k ? "," : "") + R"({"x":0,"z":-10,"dwell":3600})";
  c->sendText(R"({"type":"edit","stops":[)" + stops + "]}");
  ASSERT_TRUE(c->next("edited"));
  c->sendText(R"({"type":"plan"})");
  const std::optional<Json> e = c->next("plan_error", 60);
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["field"], "stops") << *e;
  EXPECT_EQ((*e)["status"], "bad input");
  const std::string message = (*e)["message"].get<std::string>();
  EXPECT_NE(message.find("CT'' would have at least "), std::string::npos) << message;
  EXPECT_NE(message.find("the tour lasts at least 2.304e+05 s (64 stops"), std::string::npos) << message;
  EXPECT_NE(message.find("make the dwells shorter"), std::string::npos) << message;
  // A short edit plans again.
  c->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10,"dwell":1}]})");
  ASSERT_TRUE(c->next("edited"));
  c->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(c->next("planned", 60));
}

TEST_F(ServeServer, ClosesOnAnOversizeMessageAndServesOthers) {
  {
    auto c = hello();
    c->sendText(R"({"type":"edit","stops":[{"x":1,"z":2,"label":")" + std::string(kMaxMessageBytes + 10, 'a') + "\"}]}");
    EXPECT_TRUE(c->next("error", 10));
    EXPECT_TRUE(c->closedWithin(10));
  }
  {  // the same in fragments, each small
    auto c = hello();
    c->sendFrame(1, std::string(40000, ' '), false);
    c->sendFrame(0, std::string(40000, ' '), true);
    EXPECT_TRUE(c->closedWithin(10));
  }
  {  // a frame claiming far more than it sends (civetweb refuses over 2 GB outright)
    auto c = hello();
    c->sendClaim(uint64_t(1) << 40);
    EXPECT_TRUE(c->closedWithin(10));
  }
  {  // a continuation of nothing
    auto c = hello();
    c->sendFrame(0, "x", true);
    EXPECT_TRUE(c->closedWithin(10));
  }
  auto other = hello();
  other->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(other->next("planned", 60));
}

TEST_F(ServeServer, AFloodIsRefusedOrClosedAndOthersKeepBeingServed) {
  {
    auto c = hello();
    // Far more than the queue holds, as fast as the socket takes them: the server answers
    // with errors, then closes the connection; it never stalls.
    int sent = 0;
    for (int k = 0; k < 3000 && c->sendText(R"({"type":"seek","t":1})"); ++k) ++sent;
    EXPECT_GT(sent, 100);
    bool refused = false;
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline && !refused) {
      const std::optional<Json> e = c->next("error", 5);
      if (!e) break;
      refused = (*e)["message"].get<std::string>().find("too many messages") != std::string::npos;
    }
    EXPECT_TRUE(refused);
  }
  auto other = hello();
  other->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(other->next("planned", 60));
}

TEST_F(ServeServer, AClientThatStopsReadingStallsOnlyItself) {
  auto slow = hello();
  slow->sendText(R"({"type":"play","speed":8})");  // frames as fast as they render, never read
  usleep(3000000);
  // Meanwhile another page is served at its own pace.
  const auto t0 = Clock::now();
  auto other = hello();
  other->sendText(R"({"type":"seek","t":5})");
  const std::optional<Json> f = other->next("frame", 30);
  ASSERT_TRUE(f);
  EXPECT_NEAR((*f)["t"].get<double>(), 5, 0.05);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 20);
  // The slow one's frames were skipped, not queued: what it can read once paused is what
  // the socket's buffers held, far less than the frames its clock passed. (Paused first:
  // counting while it still plays counted the frames rendered meanwhile, more on a faster
  // machine.)
  slow->sendText(R"({"type":"pause"})");
  slow->keep_binaries = false;
  int frames = 0;
  while (slow->next("frame", 2)) ++frames;
  EXPECT_LT(frames, 3 * 8 * 30);
}

TEST_F(ServeServer, TwoTabsDoNotShareTheirTours) {
  auto a = hello();
  auto b = hello();
  a->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10,"label":"only"}]})");
  const std::optional<Json> ea = a->next("edited");
  ASSERT_TRUE(ea);
  EXPECT_EQ((*ea)["tour"]["stops"].size(), 1u);
  b->sendText(R"({"type":"plan"})");
  const std::optional<Json> pb = b->next("planned", 60);
  ASSERT_TRUE(pb);
  EXPECT_EQ((*pb)["stops"].size(), 6u);
  a->sendText(R"({"type":"plan"})");
  const std::optional<Json> pa = a->next("planned", 60);
  ASSERT_TRUE(pa);
  EXPECT_EQ((*pa)["stops"].size(), 1u);
  EXPECT_EQ((*pa)["stops"][0]["label"], "only");
}

TEST_F(ServeServer, RefusesOtherOriginsAndMorePagesThanItServes) {
  WsClient evil;
  EXPECT_NE(evil.open(port, "http://evil.example"), 101);
  WsClient other_port;
  EXPECT_NE(other_port.open(port, "http://127.0.0.1:1"), 101);
  std::vector<std::unique_ptr<WsClient>> tabs;
  for (int k = 0; k < 3; ++k) {
    tabs.push_back(std::make_unique<WsClient>());
    EXPECT_EQ(tabs.back()->open(port, origin), 101) << k;
  }
  WsClient fourth;
  EXPECT_NE(fourth.open(port, origin), 101);  // max_sessions 3
  tabs.clear();
  // The sessions end with their connections: a new page is served again.
  bool served = false;
  for (int k = 0; k < 50 && !served; ++k) {
    WsClient again;
    served = again.open(port, origin) == 101;
    if (!served) usleep(100000);
  }
  EXPECT_TRUE(served);
}

TEST_F(ServeServer, PlaysFramesAndDragsThroughTheExecutor) {
  auto c = hello();
  c->sendText(R"({"type":"edit","online":"safe-path"})");
  ASSERT_TRUE(c->next("edited"));
  c->sendText(R"({"type":"play","speed":2})");
  const std::optional<Json> first = c->next("frame", 30);
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ((*first)["camera_h"].get<double>(), 1.7);  // the demo's one camera height
  c->sendText(R"({"type":"drag","dx":0.3,"dy":0})");
  // Frames come as a JSON message and then the JPEG.
  std::optional<Json> f;
  int pushes = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < deadline && pushes == 0 && (f = c->next("frame", 10)))
    if (f->contains("online")) pushes = (*f)["online"]["pushes"].get<int>();
  EXPECT_GT(pushes, 0);
  ASSERT_TRUE(f);
  EXPECT_GT((*f)["online"]["accepted"].get<int>() + (*f)["online"]["refused"].get<int>(), 0);
  EXPECT_GT((*f)["n"].get<int>(), (*first)["n"].get<int>());
  c->sendText(R"({"type":"drag_end"})");
  c->sendText(R"({"type":"pause"})");
  ASSERT_GE(c->binaries.size(), 2u);
  std::vector<uint8_t> rgb;
  int w = 0, h = 0;
  std::string why;
  const std::string& jpg = c->binaries.back();
  ASSERT_TRUE(decodeJpeg(reinterpret_cast<const uint8_t*>(jpg.data()), jpg.size(), rgb, w, h, why)) << why;
  EXPECT_EQ(w, 160);
  EXPECT_EQ(h, 90);
  EXPECT_NE(c->binaries.front(), c->binaries.back());  // the picture changed
}

TEST_F(ServeServer, SavesATourThatReadsBackAndNeverOverwritesForeignFiles) {
  auto c = hello();
  c->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10,"label":"A \"quoted\": label # 1","dwell":2}]})");
  ASSERT_TRUE(c->next("edited"));
  c->sendText(R"({"type":"save","name":"t1"})");
  const std::optional<Json> s = c->next("saved", 20);
  ASSERT_TRUE(s);
  const std::string file = (*s)["file"].get<std::string>();
  Diagnostics d;
  const std::optional<Tour> t = readTourFile(file, d);
  ASSERT_TRUE(t) << (d.firstError() ? d.firstError()->message : "?");
  ASSERT_EQ(t->guide.stops.size(), 1u);
  EXPECT_EQ(t->guide.stops[0].label, "A \"quoted\": label # 1");
  EXPECT_EQ(t->guide.stops[0].dwell_s, 2);
  std::string body;
  EXPECT_EQ(httpStatus(port, "GET", (*s)["url"].get<std::string>(), &body), 200);
  EXPECT_NE(body.find("quoted"), std::string::npos);
  // A file tourgen did not write is not overwritten.
  const fs::path foreign = scratch.dir / "out" / "mine.yaml";
  std::ofstream(foreign) << "my own notes\n";
  c->sendText(R"({"type":"save","name":"mine"})");
  const std::optional<Json> e = c->next("error", 20);
  ASSERT_TRUE(e);
  std::ifstream in(foreign);
  std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "my own notes\n");
  // A saved file replaced by a link is not followed.
  fs::remove(file);
  fs::create_symlink("/etc/passwd", file);
  EXPECT_EQ(httpStatus(port, "GET", (*s)["url"].get<std::string>()), 404);
  fs::remove(file);
  fs::remove(foreign);
}

TEST_F(ServeServer, SteeringWalksTheGuideAndTheRecedingCameraFollows) {
  auto c = hello();
  c->sendText(R"({"type":"key","forward":1,"turn":0})");  // not steering: refused, said
  ASSERT_TRUE(c->next("error", 10));
  c->sendText(R"({"type":"steer","on":true})");
  const std::optional<Json> first = c->next("frame", 30);
  ASSERT_TRUE(first);
  ASSERT_TRUE(first->contains("steer"));
  c->sendText(R"({"type":"key","forward":1,"turn":0.5})");
  std::optional<Json> f;
  for (int k = 0; k < 25 && (f = c->next("frame", 10)); ++k) {
  }
  ASSERT_TRUE(f);
  const double moved = std::hypot((*f)["guide"][0].get<double>() - (*first)["guide"][0].get<double>(),
                                  (*f)["guide"][1].get<double>() - (*first)["guide"][1].get<double>());
  EXPECT_GT(moved, 0.5) << *f;  // 2.5 s of walking (accelerating from standstill)
  EXPECT_GT((*f)["n"].get<int>(), (*first)["n"].get<int>() + 20);
  EXPECT_TRUE((*f)["steer"].contains("lost_moments"));
  EXPECT_GT((*f)["steer"]["step_us"].get<double>(), 0);
  c->sendText(R"({"type":"steer","on":false})");
  std::optional<Json> st;
  while ((st = c->next("state", 10)) && (*st)["steering"].get<bool>()) {
  }
  ASSERT_TRUE(st);
  EXPECT_FALSE((*st)["steering"].get<bool>());
}

/// A server of `tour` at a small preview size into scratch/out, and a page that said hello
/// and got its first plan.
struct OneTourServer {
  OneTourServer(const ScratchDir& scratch, const std::string& tour, int w, int h) {
    ServeOptions o;
    o.tour_path = tour, o.port = 0, o.out_dir = (scratch.dir / "out").string();
    o.preview_w = w, o.preview_h = h;
    o.tourgen_exe = TOURGEN_EXE;
    Diagnostics diag;
    server = TourServer::start(o, diag);
    EXPECT_TRUE(server) << (diag.firstError() ? diag.firstError()->message : "?");
    if (!server) return;
    EXPECT_EQ(c.open(server->port(), "http://127.0.0.1:" + std::to_string(server->port())), 101);
    c.sendText(R"({"type":"hello"})");
    planned = c.next("planned", 60).has_value();
  }
  std::unique_ptr<TourServer> server;
  WsClient c;
  bool planned = false;
};

TEST(ServeEdits, ATourWithABoxThatAppearsPlansShowsItAndRefusesDragsWithAReason) {
  ScratchDir scratch("serve_edits");
  OneTourServer s(scratch, sourcePath("tours/factory-forklift.yaml"), 96, 54);
  ASSERT_TRUE(s.planned);
  TourServer* server = s.server.get();
  WsClient& c = s.c;
  const std::optional<Json> map = c.next("map", 30);
  ASSERT_TRUE(map);
  std::string svg;
  ASSERT_EQ(httpStatus(server->port(), "GET", (*map)["url"].get<std::string>(), &svg), 200);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  c.sendText(R"({"type":"edit","online":"safe-path"})");
  ASSERT_TRUE(c.next("edited"));
  c.sendText(R"({"type":"play","speed":4})");
  ASSERT_TRUE(c.next("frame", 30));
  c.sendText(R"({"type":"drag","dx":0.5,"dy":0})");
  const std::optional<Json> e = c.next("error", 10);
  ASSERT_TRUE(e);
  EXPECT_NE((*e)["message"].get<std::string>().find("online.edits"), std::string::npos) << *e;
  // Frames before and after the box appears (50 s) both come.
  c.sendText(R"({"type":"seek","t":60})");
  std::optional<Json> f;
  while ((f = c.next("frame", 30)) && (*f)["t"].get<double>() < 59) {
  }
  ASSERT_TRUE(f);
  EXPECT_GE((*f)["t"].get<double>(), 59);
}

TEST(ServeRender, RendersTheSavedTourInTheBackgroundAndOffersItsFiles) {
  ScratchDir scratch("serve_render");
  // A short tour on the demo factory (two stops a few metres apart).
  Diagnostics d;
  std::optional<Tour> demo = readTourFile(sourcePath("tours/factory-demo.yaml"), d);
  ASSERT_TRUE(demo);
  const std::string tour = scratch.write("short.yaml",
                                         "model: " + fs::absolute(demo->model).string() +
                                             "\nguide:\n  start: {position: [0, 21], heading: 90}\n"
                                             "  stops:\n    - {position: [0, 15], label: Near}\n");
  OneTourServer s(scratch, tour, 64, 36);
  ASSERT_TRUE(s.planned);
  TourServer* server = s.server.get();
  WsClient& c = s.c;
  c.sendText(R"({"type":"render"})");  // nothing saved yet
  ASSERT_TRUE(c.next("error", 10));
  c.sendText(R"({"type":"save","name":"short"})");
  ASSERT_TRUE(c.next("saved", 20));
  c.sendText(R"({"type":"render"})");
  std::optional<Json> r;
  while ((r = c.next("render", 300)) && (*r)["state"] == "running") {
  }
  ASSERT_TRUE(r);
  ASSERT_EQ((*r)["state"], "done") << *r;
  std::set<std::string> names;
  for (const Json& f : (*r)["files"]) {
    names.insert(f["name"].get<std::string>());
    std::string body;
    EXPECT_EQ(httpStatus(server->port(), "GET", f["url"].get<std::string>(), &body), 200) << f;
    EXPECT_GT(body.size(), 100u) << f;
  }
  EXPECT_EQ(names, (std::set<std::string>{"tour.mp4", "tour.wrl", "tour.x3d", "map.png"}));
  EXPECT_TRUE(fs::is_regular_file(scratch.dir / "out" / "short" / "tour.mp4"));
  server->stop();
  // The folder stays tourgen's own: a second server starts in it.
  OneTourServer again(scratch, tour, 64, 36);
  EXPECT_TRUE(again.server);
}

}  // namespace
}  // namespace tourgen::serve

namespace tourgen::serve {
namespace {

// ---- Issue: nobody else gets in, nothing is lost -------------------------------------------

/// A connection whose every send throws (a broken one), and that records its closing.
class ThrowingConnection : public Connection {
 public:
  bool sendText(const std::string&) override { throw std::runtime_error("the connection broke"); }
  bool sendBinary(const std::vector<uint8_t>&) override { throw std::runtime_error("the connection broke"); }
  void close() override { closed = true; }
  std::atomic<bool> closed{false};
};

TEST(ServeSession, AnExceptionEndsThatSessionNotTheProcess) {
  ServeContext ctx;
  FileRegistry files;
  SaveNames names;
  ctx.files = &files, ctx.names = &names;
  {  // on the session's worker: its reply throws
    auto conn = std::make_shared<ThrowingConnection>();
    Session s(ctx, conn, 1);
    EXPECT_TRUE(s.onText(R"({"type":"seek","t":1})"));  // queued; "plan the tour first" throws
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (!conn->closed && Clock::now() < deadline) usleep(10000);
    EXPECT_TRUE(conn->closed);
    EXPECT_FALSE(s.onText(R"({"type":"pause"})"));  // the session has ended: its connection closes
  }
  {  // on the network thread: the refusal's reply throws
    auto conn = std::make_shared<ThrowingConnection>();
    Session s(ctx, conn, 2);
    EXPECT_FALSE(s.onText("{not json"));
    EXPECT_TRUE(conn->closed);
  }
}


TEST_F(ServeServer, NoMessageKillsTheServerAndEveryRefusalIsWellFormed) {
  auto c = hello();
  const auto repeat = [](const std::string& s, int n) {
    std::string out;
    for (int k = 0; k < n; ++k) out += s;
    return out;
  };
  const std::string e30 = repeat("\xc3\xa9", 30);
  const std::string messages[] = {
      "{\"type\":\"save\",\"name\":\"\xff\xfe\"}",          // not UTF-8: the parser's message quoted it
      std::string("\xff\xfe\xfd\xfc", 4),                    // a frame of bytes that is not UTF-8
      "{\"type\":\"" + e30 + "\"}",                          // quoted, cut at 37 bytes inside a character
      "{\"type\":\"hello\",\"" + e30 + "\":1}",              // an unknown key of 30 x e-acute
      "{\"type\":\"seek\",\"t\":\"a" + repeat("\xe2\x82\xac", 20) + "\"}",
      "{\"type\":\"hello\"" + std::string(190, ' ') + "\xc3\xa9\xc3",  // cut at 197 bytes of the parser's message
  };
  for (const std::string& m : messages) {
    ASSERT_TRUE(c->sendText(m));
    // The raw reply: valid JSON (an ill-formed one aborted the server before).
    std::optional<Json> e = c->next("error", 10);
    ASSERT_TRUE(e) << "no reply: the server died on " << clipUtf8(m, 80);
    EXPECT_FALSE((*e)["message"].get<std::string>().empty());
  }
  // Still serving this page and new ones.
  c->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(c->next("planned", 60));
  auto other = hello();
  EXPECT_TRUE(other);
}

TEST_F(ServeServer, RequestsForAnotherHostAreRefusedOnHttpAndWebSocket) {
  const std::string p = std::to_string(port);
  // DNS rebinding: evil.example resolving to 127.0.0.1 sends its own name as Host and Origin.
  for (const std::string& path : {std::string("/"), std::string("/app.js"), std::string("/files/x.yaml")})
    EXPECT_EQ(httpStatus(port, "GET", path, nullptr, "evil.example:" + p), 403) << path;
  WsClient evil;
  EXPECT_NE(evil.open(port, "http://evil.example:" + p, "evil.example:" + p), 101);
  WsClient no_origin_evil;  // not a browser: no Origin, but the wrong Host still
  EXPECT_NE(no_origin_evil.open(port, "", "evil.example:" + p), 101);
  WsClient mixed;  // this server's Host, another site's Origin
  EXPECT_NE(mixed.open(port, "http://evil.example:" + p), 101);
  // Every name of this machine is answered.
  for (const std::string& h : {"127.0.0.1:" + p, "localhost:" + p, "LocalHost:" + p, "[::1]:" + p})
    EXPECT_EQ(httpStatus(port, "GET", "/", nullptr, h), 200) << h;
  WsClient local;
  EXPECT_EQ(local.open(port, "http://localhost:" + p, "localhost:" + p), 101);
  // A missing Host is refused too.
  std::string body;
  const int fd = tourgen::test::connectTo(port);
  const std::string req = "GET / HTTP/1.0\r\n\r\n";
  tourgen::test::sendAll(fd, req.data(), req.size());
  char buf[64] = {};
  tourgen::test::recvExactly(fd, buf, 12, Clock::now() + std::chrono::seconds(5));
  close(fd);
  EXPECT_EQ(std::string(buf, 12), "HTTP/1.1 403");
}

TEST_F(ServeServer, MessagesAreHandledInTheOrderTheyCame) {
  auto c = hello();
  c->sendText(R"({"type":"edit","online":"safe-path"})");
  ASSERT_TRUE(c->next("edited"));
  c->keep_seen = true;
  c->seen.clear();
  // While the plan runs, play, drag, drag_end, drag queue up: the play comes before the
  // drags, and the last drag (after the drag_end) is the one that holds.
  c->sendText(R"({"type":"plan"})");
  c->sendText(R"({"type":"play","speed":2})");
  c->sendText(R"({"type":"drag","dx":0.5,"dy":0})");
  c->sendText(R"({"type":"drag_end"})");
  c->sendText(R"({"type":"drag","dx":0.5,"dy":0})");
  ASSERT_TRUE(c->next("planned", 60));
  int pushes = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  std::optional<Json> f;
  while (Clock::now() < deadline && pushes == 0 && (f = c->next("frame", 10)))
    if (f->contains("online")) pushes = (*f)["online"]["pushes"].get<int>();
  for (const Json& j : c->seen)
    if (j.value("type", "") == "error") ADD_FAILURE() << "refused: " << j.dump();
  EXPECT_GT(pushes, 0) << "the drag after drag_end was lost";
  c->sendText(R"({"type":"pause"})");
}

TEST_F(ServeServer, TwoTabsSaveUnderTheirOwnNamesAndNeverOverEachOther) {
  auto a = hello();
  auto b = hello();
  a->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10,"label":"A's only stop"}]})");
  ASSERT_TRUE(a->next("edited"));
  b->sendText(R"({"type":"edit","stops":[{"x":0,"z":-10,"label":"B one"},{"x":0,"z":-5,"label":"B two"}]})");
  ASSERT_TRUE(b->next("edited"));
  a->sendText(R"({"type":"save"})");
  b->sendText(R"({"type":"save"})");
  const std::optional<Json> sa = a->next("saved", 20), sb = b->next("saved", 20);
  ASSERT_TRUE(sa);
  ASSERT_TRUE(sb);
  EXPECT_NE((*sa)["file"], (*sb)["file"]);
  Diagnostics d;
  const std::optional<Tour> ta = readTourFile((*sa)["file"].get<std::string>(), d);
  const std::optional<Tour> tb = readTourFile((*sb)["file"].get<std::string>(), d);
  ASSERT_TRUE(ta);
  ASSERT_TRUE(tb);
  ASSERT_EQ(ta->guide.stops.size(), 1u);
  EXPECT_EQ(ta->guide.stops[0].label, "A's only stop");
  EXPECT_EQ(tb->guide.stops.size(), 2u);
  // A name one tab saved under is not the other's to write.
  b->sendText(R"({"type":"save","name":"shared"})");
  ASSERT_TRUE(b->next("saved", 20));
  a->sendText(R"({"type":"save","name":"shared"})");
  const std::optional<Json> e = a->next("error", 20);
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["field"], "name");
  Diagnostics d2;
  const std::optional<Tour> shared = readTourFile((scratch.dir / "out" / "shared.yaml").string(), d2);
  ASSERT_TRUE(shared);
  EXPECT_EQ(shared->guide.stops.size(), 2u);  // still B's
  // A file the server did not write is not written over, whatever its name.
  std::ofstream(scratch.dir / "out" / "notes.yaml") << "my own notes\n";
  a->sendText(R"({"type":"save","name":"notes"})");
  ASSERT_TRUE(a->next("error", 20));
  // What a tab renders is what it saved: a saved file changed on disk since is refused.
  std::ofstream((*sa)["file"].get<std::string>(), std::ios::app) << "# changed by someone else\n";
  a->sendText(R"({"type":"render"})");
  const std::optional<Json> r = a->next("error", 20);
  ASSERT_TRUE(r);
  EXPECT_NE((*r)["message"].get<std::string>().find("changed on disk"), std::string::npos) << *r;
}

TEST_F(ServeServer, SlowAndHalfRequestsDoNotStallThePage) {
  // Half requests: each holds nothing but a socket; the page is answered at once.
  std::vector<int> half;
  for (int k = 0; k < 12; ++k) {
    half.push_back(tourgen::test::connectTo(port));
    const std::string h = "GET / HTTP/1.1\r\nHost: x\r\n";
    tourgen::test::sendAll(half.back(), h.data(), h.size());
  }
  usleep(200000);
  const auto t0 = Clock::now();
  EXPECT_EQ(httpStatus(port, "GET", "/"), 200);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
  // A head that trickles in (a line a second) is cut off at the head's deadline (5 s from
  // the connection), not kept open by each line.
  const int slow = tourgen::test::connectTo(port);
  const auto s0 = Clock::now();
  bool closed = false;
  std::string got;
  for (int k = 0; k < 12 && !closed; ++k) {
    const std::string line = "X-" + std::to_string(k) + ": 1\r\n";
    const std::string first = k == 0 ? "GET / HTTP/1.1\r\n" : "";
    if (!tourgen::test::sendAll(slow, (first + line).data(), first.size() + line.size())) break;
    pollfd pf{slow, POLLIN, 0};
    if (poll(&pf, 1, 1000) > 0) {
      char buf[256];
      const ssize_t r = recv(slow, buf, sizeof buf, 0);
      if (r > 0) got.append(buf, static_cast<std::size_t>(r));
      closed = true;
    }
  }
  const double slow_s = std::chrono::duration<double>(Clock::now() - s0).count();
  close(slow);
  EXPECT_TRUE(closed);
  EXPECT_LT(slow_s, 8.0);
  EXPECT_EQ(got.compare(0, 12, "HTTP/1.1 408"), 0) << got;
  for (int fd : half) close(fd);
}

TEST_F(ServeServer, AFrameIsRefusedByItsClaimedSizeBeforeAnyOfItIsRead) {
  auto c = hello();
  c->sendClaim(uint64_t(1) << 30);  // 1 GiB claimed (under civetweb's own 2 GB refusal)
  const auto t0 = Clock::now();
  const std::optional<Json> e = c->next("error", 5);
  ASSERT_TRUE(e);
  EXPECT_NE((*e)["message"].get<std::string>().find("bytes"), std::string::npos) << *e;
  EXPECT_TRUE(c->closedWithin(5));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  auto other = hello();
  other->sendText(R"({"type":"plan"})");
  EXPECT_TRUE(other->next("planned", 60));
}

TEST_F(ServeServer, OneClientCannotTakeEveryConnection) {
  std::vector<int> idle;
  int refused = 0;
  for (int k = 0; k < 48; ++k) {
    const int fd = tourgen::test::connectTo(port);
    if (fd < 0) break;
    idle.push_back(fd);
  }
  usleep(300000);
  for (int fd : idle) {
    pollfd pf{fd, POLLIN, 0};
    if (poll(&pf, 1, 0) > 0) {
      char buf[16] = {};
      if (recv(fd, buf, 12, MSG_DONTWAIT) == 12 && std::string(buf, 12) == "HTTP/1.1 503") ++refused;
    }
  }
  EXPECT_GE(refused, 48 - 32);  // beyond the bound per client, refused at once
  for (int fd : idle) close(fd);
  // Their places come back as they close.
  bool served = false;
  for (int k = 0; k < 30 && !served; ++k) {
    served = httpStatus(port, "GET", "/") == 200;
    if (!served) usleep(100000);
  }
  EXPECT_TRUE(served);
}

TEST_F(ServeServer, FailedHandshakesDoNotUseUpThePages) {
  // Handshakes refused at every step give back nothing they did not take: afterwards as many
  // pages as max_sessions still open.
  const std::string p = std::to_string(port);
  const std::string bad[] = {
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + p + "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n\r\n",
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + p + "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 8\r\n\r\n",
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + p + "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: short\r\nSec-WebSocket-Version: 13\r\n\r\n",
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + p + "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n\x81",
  };
  for (int round = 0; round < 3; ++round)
    for (const std::string& req : bad) {
      const int fd = tourgen::test::connectTo(port);
      tourgen::test::sendAll(fd, req.data(), req.size());
      char buf[16] = {};
      tourgen::test::recvExactly(fd, buf, 12, Clock::now() + std::chrono::seconds(5));
      EXPECT_NE(std::string(buf, 12), "HTTP/1.1 101") << req;
      close(fd);
    }
  // A client that closes during the handshake's answer.
  for (int k = 0; k < 5; ++k) {
    WsClient quick;
    quick.open(port, origin);
  }
  bool all = false;
  for (int k = 0; k < 50 && !all; ++k) {
    std::vector<std::unique_ptr<WsClient>> tabs;
    all = true;
    for (int t = 0; t < 3 && all; ++t) {
      tabs.push_back(std::make_unique<WsClient>());
      all = tabs.back()->open(port, origin) == 101;
    }
    if (!all) usleep(100000);
  }
  EXPECT_TRUE(all);
  EXPECT_LE(server->sessions(), 3);
}

}  // namespace
}  // namespace tourgen::serve
