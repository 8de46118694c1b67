// tourgen serve's HTTP and WebSocket server on civetweb (server.h).
#include "tourgen/serve/server.h"

#include <civetweb.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "tourgen/base/output_folder.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/scene/load.h"
#include "tourgen/serve/session.h"

namespace tourgen::serve {
namespace fs = std::filesystem;

namespace {

/// A WebSocket connection as a session's Connection: writes under civetweb's connection
/// lock, refused once the connection closed.
class WsConnection : public Connection {
 public:
  explicit WsConnection(mg_connection* c) : c_(c) {}
  bool sendText(const std::string& text) override { return write(MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size()); }
  bool sendBinary(const std::vector<uint8_t>& b) override {
    return write(MG_WEBSOCKET_OPCODE_BINARY, reinterpret_cast<const char*>(b.data()), b.size());
  }
  void closed() {
    std::lock_guard<std::mutex> lock(mu_);
    c_ = nullptr;
  }

 private:
  bool write(int opcode, const char* data, std::size_t size) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!c_) return false;
    mg_lock_connection(c_);
    const int n = mg_websocket_write(c_, opcode, data, size);
    mg_unlock_connection(c_);
    return n > 0;
  }
  std::mutex mu_;
  mg_connection* c_;
};

/// Per WebSocket: its session, and a message arriving in fragments (bounded).
struct WsState {
  std::shared_ptr<WsConnection> conn;
  std::unique_ptr<Session> session;
  std::string fragments;
  bool in_fragments = false;
};

}  // namespace

struct TourServer::Impl {
  ServeOptions opts;
  ServeContext ctx;
  FileRegistry files;
  mg_context* mg = nullptr;
  int port = 0;
  std::atomic<int> sessions{0}, next_id{1};

  static int httpHandler(mg_connection* c, void* self) { return static_cast<Impl*>(self)->http(c); }
  static int wsConnect(const mg_connection* c, void* self) { return static_cast<Impl*>(self)->connect(c); }
  static void wsReady(mg_connection* c, void* self) { static_cast<Impl*>(self)->ready(c); }
  static int wsData(mg_connection* c, int bits, char* data, size_t len, void* self) {
    return static_cast<Impl*>(self)->data(c, bits, data, len);
  }
  static void wsClose(const mg_connection* c, void* self) { static_cast<Impl*>(self)->close(c); }

  void reply(mg_connection* c, int status, const char* type, const void* body, std::size_t size) {
    const char* reason = status == 200 ? "OK" : status == 404 ? "Not Found" : status == 405 ? "Method Not Allowed" : "Error";
    mg_printf(c,
              "HTTP/1.1 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\nCache-Control: no-store\r\n"
              "X-Content-Type-Options: nosniff\r\nContent-Security-Policy: default-src 'self'; img-src 'self' blob: data:; "
              "connect-src 'self' ws: ; media-src 'self'\r\nConnection: close\r\n\r\n",
              status, reason, type, size);
    if (size) mg_write(c, body, size);
  }

  int http(mg_connection* c) {
    const mg_request_info* ri = mg_get_request_info(c);
    const std::string method = ri->request_method ? ri->request_method : "";
    if (method != "GET" && method != "HEAD") {
      reply(c, 405, "text/plain", "only GET\n", 9);
      return 405;
    }
    // The path exactly as decoded, before civetweb cleans it: a name in the tables below or
    // nothing (no "..", no other folder, no file the registry does not name).
    const std::string uri = ri->local_uri_raw ? ri->local_uri_raw : ri->request_uri ? ri->request_uri : "";
    std::string name = uri == "/" ? "index.html" : uri.size() > 1 ? uri.substr(1) : "";
    if (const PageAsset* a = findPageAsset(name)) {
      reply(c, 200, a->content_type, method == "HEAD" ? nullptr : a->data, method == "HEAD" ? 0 : a->size);
      return 200;
    }
    const std::string files = "files/";
    if (name.compare(0, files.size(), files) == 0) {
      if (const std::optional<FileRegistry::Entry> e = this->files.get(name.substr(files.size()))) {
        if (e->bytes) {
          reply(c, 200, e->content_type.c_str(), e->bytes->data(), method == "HEAD" ? 0 : e->bytes->size());
          return 200;
        }
        std::error_code ec;
        // A file a session wrote: still a regular file (not replaced by a link since).
        if (fs::is_regular_file(fs::symlink_status(e->path, ec))) {
          mg_send_mime_file(c, e->path.c_str(), e->content_type.c_str());
          return 200;
        }
      }
    }
    reply(c, 404, "text/plain", "not found\n", 10);
    return 404;
  }

  int connect(const mg_connection* c) {
    // Only this server's own page may open a session (a WebSocket is not bound by the
    // same-origin rule: any web site could otherwise drive the server).
    const char* origin = mg_get_header(c, "Origin");
    const char* host = mg_get_header(c, "Host");
    if (origin && (!host || std::string(origin) != "http://" + std::string(host))) return 1;
    if (sessions.fetch_add(1) >= opts.max_sessions) {
      sessions.fetch_sub(1);
      return 1;
    }
    return 0;
  }

  void ready(mg_connection* c) {
    auto* st = new WsState();
    st->conn = std::make_shared<WsConnection>(c);
    st->session = std::make_unique<Session>(ctx, st->conn, next_id.fetch_add(1));
    mg_set_user_connection_data(c, st);
  }

  int data(mg_connection* c, int bits, char* data, size_t len) {
    auto* st = static_cast<WsState*>(mg_get_user_connection_data(c));
    if (!st) return 0;
    const int opcode = bits & 0xF;
    const bool fin = (bits & 0x80) != 0;
    if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
    if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG) return 1;
    if (opcode == MG_WEBSOCKET_OPCODE_BINARY || (opcode != MG_WEBSOCKET_OPCODE_TEXT && opcode != MG_WEBSOCKET_OPCODE_CONTINUATION)) {
      st->conn->sendText(R"({"type":"error","message":"only text messages (JSON) are taken"})");
      return 1;
    }
    if (opcode == MG_WEBSOCKET_OPCODE_TEXT) st->fragments.clear(), st->in_fragments = !fin;
    else if (!st->in_fragments) return 0;  // a continuation of nothing: a broken client
    if (st->fragments.size() + len > kMaxMessageBytes)
      return st->session->onText(std::string_view(data, kMaxMessageBytes + 1)) ? 1 : 0;  // refused and closed
    st->fragments.append(data, len);
    if (!fin) return 1;
    st->in_fragments = false;
    std::string text;
    text.swap(st->fragments);
    return st->session->onText(text) ? 1 : 0;
  }

  void close(const mg_connection* c) {
    auto* st = static_cast<WsState*>(mg_get_user_connection_data(c));
    if (!st) return;
    st->session->stop();
    st->conn->closed();
    delete st;
    mg_set_user_connection_data(c, nullptr);
    sessions.fetch_sub(1);
  }
};

TourServer::TourServer() : impl_(std::make_unique<Impl>()) {}

TourServer::~TourServer() { stop(); }

std::unique_ptr<TourServer> TourServer::start(const ServeOptions& o, Diagnostics& diag) {
  std::unique_ptr<TourServer> s(new TourServer());
  Impl& m = *s->impl_;
  m.opts = o;
  std::optional<Tour> tour = readTourFile(o.tour_path, diag);
  if (!tour) return nullptr;
  std::error_code ec;
  m.ctx.base = *tour;
  m.ctx.inputs = {o.tour_path, tour->model};
  // The folder is checked first and made only once the port is ours: a refused start
  // leaves nothing behind.
  if (!checkOutputTarget(o.out_dir, m.ctx.inputs, diag)) return nullptr;
  // The world, before any thread of ours or civetweb's runs (ServeWorld says why).
  {
    auto world = std::make_shared<ServeWorld>();
    std::optional<Scene> scene = loadScene(tour->model, loadOptionsOf(*tour), diag);
    if (!scene) {
      if (!diag.hasErrors()) diag.error(tour->model, 0, "the model could not be loaded");
      return nullptr;
    }
    std::optional<Layout> layout = buildLayout(*scene, layoutOptionsOf(*tour), diag);
    if (!layout) {
      if (!diag.hasErrors()) diag.error(tour->model, 0, "the model could not be sliced");
      return nullptr;
    }
    world->scene = std::move(*scene), world->layout = std::move(*layout), world->key = worldKeyOf(*tour);
    m.ctx.world = std::move(world);
  }
  m.ctx.out_dir = fs::absolute(o.out_dir, ec).lexically_normal().string();
  m.ctx.tourgen_exe = o.tourgen_exe;
  m.ctx.preview_w = o.preview_w, m.ctx.preview_h = o.preview_h;
  m.ctx.files = &m.files;

  mg_init_library(MG_FEATURES_WEBSOCKET);
  const std::string ports = o.host + ":" + std::to_string(o.port);
  const std::string threads = std::to_string(std::max(4, o.max_sessions + 4));
  const char* options[] = {"listening_ports", ports.c_str(),       "num_threads", threads.c_str(),
                           "request_timeout_ms", "10000",           "enable_websocket_ping_pong", "yes",
                           "websocket_timeout_ms", "30000",         "enable_directory_listing", "no",
                           nullptr};
  mg_callbacks cb;
  std::memset(&cb, 0, sizeof cb);
  char error[256] = "";
  unsigned code = 0;
  mg_init_data init{&cb, &m, options};
  mg_error_data err{&code, error, sizeof error};
  m.mg = mg_start2(&init, &err);
  if (!m.mg) {
    mg_exit_library();
    diag.error("--port", 0, "cannot listen on " + ports + ": " + (error[0] ? error : "civetweb did not start") +
                                "; choose another --port (0 picks a free one)");
    return nullptr;
  }
  if (!openOutputInPlace(o.out_dir, m.ctx.inputs, diag)) {
    mg_stop(m.mg), m.mg = nullptr;
    mg_exit_library();
    return nullptr;
  }
  mg_server_port sp[4];
  const int n = mg_get_server_ports(m.mg, 4, sp);
  m.port = n > 0 ? sp[0].port : o.port;
  mg_set_request_handler(m.mg, "**", &Impl::httpHandler, &m);
  mg_set_websocket_handler(m.mg, "/ws", &Impl::wsConnect, &Impl::wsReady, &Impl::wsData, &Impl::wsClose, &m);
  return s;
}

int TourServer::port() const { return impl_->port; }

std::string TourServer::url() const {
  const std::string& h = impl_->opts.host;
  return "http://" + (h == "0.0.0.0" || h.empty() ? std::string("127.0.0.1") : h) + ":" + std::to_string(impl_->port) + "/";
}

int TourServer::sessions() const { return impl_->sessions.load(); }

void TourServer::stop() {
  if (impl_ && impl_->mg) {
    mg_stop(impl_->mg);  // closes the connections: each close handler stops its session
    impl_->mg = nullptr;
    mg_exit_library();
  }
}

}  // namespace tourgen::serve
