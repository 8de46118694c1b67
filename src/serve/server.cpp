// tourgen serve's HTTP and WebSocket server (server.h): one thread reads every request head
// (poll, non-blocking, a deadline each), a few workers send the answers, one thread per page
// reads its WebSocket frames.
#include "tourgen/serve/server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "tourgen/base/output_folder.h"
#include "tourgen/pipeline/tour_setup.h"
#include "tourgen/serve/http.h"
#include "tourgen/serve/session.h"

namespace tourgen::serve {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// Sends all of `data` on a blocking socket whose SO_SNDTIMEO bounds each wait; false when
/// the peer is gone or stopped reading for that long.
bool sendAll(int fd, const char* data, std::size_t n) {
  while (n) {
    const ssize_t w = ::send(fd, data, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w, n -= static_cast<std::size_t>(w);
  }
  return true;
}

void setTimeouts(int fd, int send_ms) {
  timeval tv{send_ms / 1000, (send_ms % 1000) * 1000};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

void setBlocking(int fd, bool blocking) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, blocking ? flags & ~O_NONBLOCK : flags | O_NONBLOCK);
}

const char* reasonOf(int status) {
  switch (status) {
    case 101: return "Switching Protocols";
    case 200: return "OK";
    case 206: return "Partial Content";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 416: return "Range Not Satisfiable";
    case 426: return "Upgrade Required";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
  }
  return "Error";
}

std::string responseHead(int status, const std::string& type, std::size_t length, const std::string& extra = "") {
  return "HTTP/1.1 " + std::to_string(status) + " " + reasonOf(status) + "\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(length) +
         "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n"
         "Content-Security-Policy: default-src 'self'; img-src 'self' blob: data:; connect-src 'self' ws: ; media-src 'self'\r\n" +
         extra + "Connection: close\r\n\r\n";
}

/// A short plain-text answer, sent without waiting (the socket's buffer is empty at this
/// point and the answer small): for refusals from the thread that reads the heads.
void refuseNow(int fd, int status, const std::string& text) {
  const std::string r = responseHead(status, "text/plain; charset=utf-8", text.size(), status == 503 ? "Retry-After: 1\r\n" : "") + text;
  [[maybe_unused]] const ssize_t w = ::send(fd, r.data(), r.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

bool containsToken(const std::string& value, const char* token) {
  std::string v;
  for (char c : value) v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::size_t at = 0;
  while (at < v.size()) {
    std::size_t end = v.find(',', at);
    if (end == std::string::npos) end = v.size();
    std::string t = v.substr(at, end - at);
    while (!t.empty() && t.front() == ' ') t.erase(t.begin());
    while (!t.empty() && t.back() == ' ') t.pop_back();
    if (t == token) return true;
    at = end + 1;
  }
  return false;
}

/// A single "bytes=A-B" / "bytes=A-" / "bytes=-N" range of a file of `size` bytes; false when
/// the header is anything else (the whole file is sent then).
bool parseRange(const std::string& h, uint64_t size, uint64_t& first, uint64_t& last) {
  if (h.compare(0, 6, "bytes=") != 0 || h.find(',') != std::string::npos || size == 0) return false;
  const std::string r = h.substr(6);
  const std::size_t dash = r.find('-');
  if (dash == std::string::npos) return false;
  const std::string a = r.substr(0, dash), b = r.substr(dash + 1);
  auto digits = [](const std::string& s) { return !s.empty() && s.size() < 19 && std::all_of(s.begin(), s.end(), ::isdigit); };
  if (a.empty()) {
    if (!digits(b)) return false;
    const uint64_t n = std::stoull(b);
    if (n == 0) return false;
    first = n >= size ? 0 : size - n, last = size - 1;
    return true;
  }
  if (!digits(a) || (!b.empty() && !digits(b))) return false;
  first = std::stoull(a), last = b.empty() ? size - 1 : std::min<uint64_t>(std::stoull(b), size - 1);
  return first <= last && first < size;
}

/// A page's WebSocket as a session's Connection: frames written whole under a lock, each wait
/// bounded by the socket's send timeout; a peer that stops reading for that long is closed.
class WsConnection : public Connection {
 public:
  explicit WsConnection(int fd) : fd_(fd) {}
  bool sendText(const std::string& text) override { return write(frameOf(1, text)); }
  bool sendBinary(const std::vector<uint8_t>& b) override {
    return write(frameOf(2, std::string_view(reinterpret_cast<const char*>(b.data()), b.size())));
  }
  bool sendPong(const std::string& payload) { return write(frameOf(10, payload)); }
  bool sendPing() { return write(frameOf(9, "")); }
  /// A close frame with `code` (RFC 6455 §7.4), then the socket shut: the reader ends.
  void closeWith(int code) {
    std::string p;
    p += static_cast<char>((code >> 8) & 0xFF), p += static_cast<char>(code & 0xFF);
    write(frameOf(8, p));
    close();
  }
  /// Shuts the socket (the descriptor stays open until the page's thread closes it): a send
  /// blocked on this peer returns at once. Takes no lock, so it never waits for that send.
  void close() override {
    if (!dead_.exchange(true)) ::shutdown(fd_, SHUT_RDWR);
  }

 private:
  bool write(const std::string& frame) {
    std::lock_guard<std::mutex> lock(mu_);  // frames whole, one after the other
    if (dead_) return false;
    if (!sendAll(fd_, frame.data(), frame.size())) {
      close();
      return false;
    }
    return true;
  }
  std::mutex mu_;
  int fd_;
  std::atomic<bool> dead_{false};
};

/// A connection whose request head is being read.
struct Pending {
  int fd = -1;
  std::string client;  ///< the peer's address
  std::string bytes;
  Clock::time_point deadline;
};

/// A complete request for a worker.
struct Job {
  int fd = -1;
  std::string client;
  HttpRequest req;
  std::string path;  ///< decoded
  bool file = false;  ///< a file from disk (at most kWorkers - 1 of them at once)
};

/// A page: its socket, its reader thread.
struct Peer {
  int fd = -1;
  std::string client;
  std::thread thread;
  std::atomic<bool> done{false};
};

}  // namespace

struct TourServer::Impl {
  // Bounds (docs/reliability.md). The head's deadline counts from the connection's accept,
  // not from its last byte: a client sending a header line now and then is still cut off.
  static constexpr auto kHeadTimeout = std::chrono::seconds(5);
  static constexpr int kWorkers = 4;           ///< one of them always free for the page itself
  static constexpr std::size_t kMaxJobs = 64;  ///< complete requests waiting for a worker
  static constexpr std::size_t kMaxPendingHeads = 128;
  static constexpr int kMaxPerClient = 32;     ///< open connections of one address
  static constexpr int kSendTimeoutMs = 20000; ///< a peer that reads nothing for this long is closed
  static constexpr auto kFrameTimeout = std::chrono::seconds(10);  ///< a frame, once begun
  static constexpr auto kPingAfter = std::chrono::seconds(20), kIdleClose = std::chrono::seconds(60);
  static constexpr auto kFileDeadline = std::chrono::seconds(300);

  ServeOptions opts;
  ServeContext ctx;
  FileRegistry files;
  SaveNames names;
  std::vector<std::string> allowed;  ///< Host values this server answers to
  int listen_fd = -1, wake[2] = {-1, -1};
  int port = 0;
  std::atomic<bool> stopping{false};
  std::atomic<int> sessions{0}, next_id{1};
  std::thread acceptor;
  std::vector<std::thread> workers;

  std::mutex mu;  // jobs, files_sending, in_flight, clients, peers
  std::condition_variable cv;
  std::deque<Job> jobs;
  int files_sending = 0;       // file answers being sent (at most kWorkers - 1)
  std::vector<int> in_flight;  // sockets the workers are answering (shut at stop)
  std::map<std::string, int> clients;
  std::list<std::unique_ptr<Peer>> peers;

  // -- connections per client --------------------------------------------------------
  bool admit(const std::string& client) {
    std::lock_guard<std::mutex> lock(mu);
    int& n = clients[client];
    if (n >= kMaxPerClient) return false;
    ++n;
    return true;
  }
  void release(const std::string& client) {
    std::lock_guard<std::mutex> lock(mu);
    const auto it = clients.find(client);
    if (it != clients.end() && --it->second <= 0) clients.erase(it);
  }
  void closeConnection(int fd, const std::string& client) {
    ::close(fd);
    release(client);
  }

  // -- the thread that reads request heads ----------------------------------------------
  void acceptLoop() {
    std::vector<Pending> pending;
    while (!stopping) {
      std::vector<pollfd> pf = {{listen_fd, POLLIN, 0}, {wake[0], POLLIN, 0}};
      for (const Pending& p : pending) pf.push_back({p.fd, POLLIN, 0});
      const auto now = Clock::now();
      auto wait = std::chrono::milliseconds(1000);
      for (const Pending& p : pending)
        wait = std::min(wait, std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(p.deadline - now)));
      const int ready = ::poll(pf.data(), pf.size(), static_cast<int>(wait.count()) + 1);
      if (stopping) break;
      reapPeers();
      if (ready < 0) continue;
      if (pf[1].revents) {
        char buf[64];
        while (::read(wake[0], buf, sizeof buf) > 0) {
        }
      }
      // Heads that came in, went bad or ran out of time.
      std::vector<Pending> still;
      for (std::size_t k = 0; k < pending.size(); ++k) {
        Pending& p = pending[k];
        if (pf[k + 2].revents) {
          char buf[4096];
          const std::size_t room = kMaxHeadBytes + 1 - std::min(p.bytes.size(), kMaxHeadBytes);
          const ssize_t r = ::recv(p.fd, buf, std::min(sizeof buf, room), 0);
          if (r <= 0 && !(r < 0 && (errno == EAGAIN || errno == EINTR))) {
            closeConnection(p.fd, p.client);
            continue;
          }
          if (r > 0) p.bytes.append(buf, static_cast<std::size_t>(r));
          HttpRequest req;
          std::size_t head = 0;
          std::string why;
          const HeadResult h = parseRequestHead(p.bytes, req, head, why);
          if (h == HeadResult::Bad) {
            refuseNow(p.fd, p.bytes.size() >= kMaxHeadBytes ? 431 : 400, why + "\n");
            closeConnection(p.fd, p.client);
            continue;
          }
          if (h == HeadResult::Complete) {
            dispatch(p, std::move(req), head);
            continue;
          }
        }
        if (Clock::now() >= p.deadline) {
          refuseNow(p.fd, 408, "the request head did not arrive in time\n");
          closeConnection(p.fd, p.client);
          continue;
        }
        still.push_back(std::move(p));
      }
      pending.swap(still);
      if (pf[0].revents) acceptNew(pending);
    }
    for (const Pending& p : pending) closeConnection(p.fd, p.client);
  }

  void acceptNew(std::vector<Pending>& pending) {
    for (;;) {
      sockaddr_storage a{};
      socklen_t len = sizeof a;
      const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      char host[INET6_ADDRSTRLEN] = "?";
      if (a.ss_family == AF_INET) ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(&a)->sin_addr, host, sizeof host);
      else if (a.ss_family == AF_INET6) ::inet_ntop(AF_INET6, &reinterpret_cast<sockaddr_in6*>(&a)->sin6_addr, host, sizeof host);
      if (pending.size() >= kMaxPendingHeads || !admit(host)) {
        refuseNow(fd, 503, "too many connections at once; try again\n");
        ::close(fd);
        continue;
      }
      pending.push_back(Pending{fd, host, std::string(), Clock::now() + kHeadTimeout});
    }
  }

  /// A complete head: refused here (the wrong Host, a bad path, a full queue), or handed to
  /// a worker or, for /ws, to a page's own thread.
  void dispatch(Pending& p, HttpRequest req, std::size_t head_bytes) {
    const std::string* host = req.header("Host");
    if (!host || !hostAllowed(*host, allowed)) {
      refuseNow(p.fd, 403, "this server answers only requests addressed to " + allowed.front() + " (or localhost, [::1])\n");
      return closeConnection(p.fd, p.client);
    }
    const std::optional<std::string> path = decodeTargetPath(req.target);
    const std::string* upgrade = req.header("Upgrade");
    if (path && *path == "/ws" && upgrade) return openWebSocket(p, req, head_bytes);
    if (req.method != "GET" && req.method != "HEAD") {
      refuseNow(p.fd, 405, "only GET\n");
      return closeConnection(p.fd, p.client);
    }
    if (!path) {
      refuseNow(p.fd, 404, "not found\n");
      return closeConnection(p.fd, p.client);
    }
    Job j{p.fd, p.client, std::move(req), *path, false};
    if (j.path.compare(0, 7, "/files/") == 0) {
      const std::optional<FileRegistry::Entry> e = files.get(j.path.substr(7));
      j.file = e && !e->bytes;
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      if (jobs.size() < kMaxJobs) {
        jobs.push_back(std::move(j));
        cv.notify_all();
        return;
      }
    }
    refuseNow(p.fd, 503, "busy answering other requests; try again\n");
    closeConnection(p.fd, p.client);
  }

  // -- HTTP answers (workers) --------------------------------------------------------------
  void workerLoop() {
    for (;;) {
      Job j;
      {
        // The first job this worker may take: the page itself always finds a worker, files
        // from disk (videos) wait for one of the others.
        std::unique_lock<std::mutex> lock(mu);
        std::deque<Job>::iterator next;
        cv.wait(lock, [&] {
          next = std::find_if(jobs.begin(), jobs.end(), [&](const Job& q) { return !q.file || files_sending < kWorkers - 1; });
          return stopping || next != jobs.end();
        });
        if (stopping) return;
        j = std::move(*next);
        jobs.erase(next);
        files_sending += j.file;
        in_flight.push_back(j.fd);
      }
      setBlocking(j.fd, true);
      setTimeouts(j.fd, kSendTimeoutMs);
      answer(j);
      {
        std::lock_guard<std::mutex> lock(mu);
        in_flight.erase(std::find(in_flight.begin(), in_flight.end(), j.fd));
        files_sending -= j.file;
      }
      cv.notify_all();  // a file waiting for a worker may go now
      ::shutdown(j.fd, SHUT_WR);
      closeConnection(j.fd, j.client);
    }
  }

  void reply(int fd, bool head_only, int status, const std::string& type, const void* body, std::size_t size,
             const std::string& extra = "") {
    const std::string h = responseHead(status, type, size, extra);
    if (!sendAll(fd, h.data(), h.size()) || head_only || !size) return;
    sendAll(fd, static_cast<const char*>(body), size);
  }

  void answer(const Job& j) {
    const bool head_only = j.req.method == "HEAD";
    // A name in the tables below or nothing (no "..", no other folder, no file the registry
    // does not name).
    const std::string name = j.path == "/" ? "index.html" : j.path.substr(1);
    if (const PageAsset* a = findPageAsset(name)) return reply(j.fd, head_only, 200, a->content_type, a->data, a->size);
    if (name.compare(0, 6, "files/") == 0) {
      if (const std::optional<FileRegistry::Entry> e = files.get(name.substr(6))) {
        if (e->bytes) return reply(j.fd, head_only, 200, e->content_type, e->bytes->data(), e->bytes->size());
        if (sendFile(j, *e, head_only)) return;
      }
    }
    reply(j.fd, head_only, 404, "text/plain", "not found\n", 10);
  }

  /// A file a session wrote: opened without following a link and without waiting on a FIFO,
  /// still a regular file. False (404) when it is not.
  bool sendFile(const Job& j, const FileRegistry::Entry& e, bool head_only) {
    const int in = ::open(e.path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (in < 0) return false;
    struct stat st {};
    if (::fstat(in, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(in);
      return false;
    }
    const uint64_t size = static_cast<uint64_t>(st.st_size);
    uint64_t first = 0, last = size ? size - 1 : 0;
    int status = 200;
    std::string extra = "Accept-Ranges: bytes\r\n";
    if (const std::string* range = j.req.header("Range")) {
      if (parseRange(*range, size, first, last)) {
        status = 206;
        extra += "Content-Range: bytes " + std::to_string(first) + "-" + std::to_string(last) + "/" + std::to_string(size) + "\r\n";
      } else {
        first = 0, last = size ? size - 1 : 0;
      }
    }
    const uint64_t n = size ? last - first + 1 : 0;
    const std::string h = responseHead(status, e.content_type, n, extra);
    if (sendAll(j.fd, h.data(), h.size()) && !head_only) {
      const auto deadline = Clock::now() + kFileDeadline;
      std::vector<char> buf(256 * 1024);
      uint64_t at = first, left = n;
      while (left && Clock::now() < deadline && !stopping) {
        const ssize_t r = ::pread(in, buf.data(), std::min<uint64_t>(buf.size(), left), static_cast<off_t>(at));
        if (r <= 0 || !sendAll(j.fd, buf.data(), static_cast<std::size_t>(r))) break;
        at += static_cast<uint64_t>(r), left -= static_cast<uint64_t>(r);
      }
    }
    ::close(in);
    return true;
  }

  // -- WebSockets -------------------------------------------------------------------------
  void openWebSocket(Pending& p, const HttpRequest& req, std::size_t head_bytes) {
    const std::string* origin = req.header("Origin");
    const std::string* key = req.header("Sec-WebSocket-Key");
    const std::string* version = req.header("Sec-WebSocket-Version");
    const std::string* connection = req.header("Connection");
    std::string why;
    int status = 400;
    // A browser always sends Origin with a WebSocket: only this server's own page may open
    // a session (another site open in the same browser could otherwise drive it).
    if (origin && !originAllowed(*origin, allowed)) why = "only this server's own page may open a session", status = 403;
    else if (req.method != "GET" || !containsToken(*req.header("Upgrade"), "websocket") || !connection ||
             !containsToken(*connection, "upgrade"))
      why = "a WebSocket opens with GET, Upgrade: websocket and Connection: Upgrade";
    else if (!version || *version != "13") why = "only WebSocket version 13 is spoken", status = 426;
    else if (!key || !validWebsocketKey(*key)) why = "Sec-WebSocket-Key must be 16 bytes in base64";
    else if (p.bytes.size() > head_bytes) why = "nothing may follow the handshake before its answer";
    if (!why.empty()) {
      refuseNow(p.fd, status, why + "\n");
      return closeConnection(p.fd, p.client);
    }
    // The session's place is taken here and given back by the page's thread when it ends,
    // whatever happens in between.
    if (sessions.fetch_add(1) >= opts.max_sessions) {
      sessions.fetch_sub(1);
      refuseNow(p.fd, 503, "at most " + std::to_string(opts.max_sessions) + " pages at once: close another tab\n");
      return closeConnection(p.fd, p.client);
    }
    auto peer = std::make_unique<Peer>();
    peer->fd = p.fd, peer->client = p.client;
    Peer* raw = peer.get();
    const std::string accept = websocketAccept(*key);
    std::lock_guard<std::mutex> lock(mu);
    peers.push_back(std::move(peer));
    raw->thread = std::thread([this, raw, accept] { pageLoop(*raw, accept); });
  }

  /// Reads exactly `n` bytes within `deadline` (or, with no deadline, waits for the first byte
  /// as long as the page is idle, pinging it). False when the peer closed, went quiet for too
  /// long or the server stops.
  bool readExactly(int fd, char* out, std::size_t n, std::optional<Clock::time_point> deadline, WsConnection& conn) {
    auto last_heard = Clock::now();
    bool pinged = false;
    while (n) {
      if (stopping) return false;
      const auto now = Clock::now();
      if (deadline && now >= *deadline) return false;
      if (!deadline) {
        if (now - last_heard >= kIdleClose) return false;
        if (!pinged && now - last_heard >= kPingAfter) pinged = true, conn.sendPing();
      }
      pollfd pf{fd, POLLIN, 0};
      const int r = ::poll(&pf, 1, 500);
      if (r < 0 && errno != EINTR) return false;
      if (r <= 0) continue;
      const ssize_t got = ::recv(fd, out, n, MSG_DONTWAIT);
      if (got == 0) return false;
      if (got < 0) {
        if (errno == EAGAIN || errno == EINTR) continue;
        return false;
      }
      out += got, n -= static_cast<std::size_t>(got);
      if (!deadline) deadline = Clock::now() + kFrameTimeout;  // a frame begun must come whole
    }
    return true;
  }

  void pageLoop(Peer& peer, const std::string& accept) {
    // Blocking, each send bounded by the send timeout; reads wait in poll() first.
    const int fd = peer.fd;
    setBlocking(fd, true);
    setTimeouts(fd, kSendTimeoutMs);
    auto conn = std::make_shared<WsConnection>(fd);
    const std::string answer = "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: " +
                               accept + "\r\n\r\n";
    if (sendAll(fd, answer.data(), answer.size())) {
      auto session = std::make_unique<Session>(ctx, conn, next_id.fetch_add(1));
      readFrames(fd, *conn, *session);
      conn->close();   // a send blocked on this peer returns now
      session.reset();  // stops and joins the session's worker
    }
    conn->close();
    ::close(fd);
    release(peer.client);
    sessions.fetch_sub(1);
    peer.done = true;
    if (!stopping && wake[1] >= 0) [[maybe_unused]] ssize_t w = ::write(wake[1], "r", 1);  // reap it
  }

  /// The frames of one page until it closes, breaks the protocol or the server stops. A
  /// frame's length is checked before any of its payload is read: nothing over
  /// kMaxMessageBytes (in one frame or in fragments) is ever buffered.
  void readFrames(int fd, WsConnection& conn, Session& session) {
    std::string message;
    bool in_text = false;
    for (;;) {
      uint8_t h[14];
      if (!readExactly(fd, reinterpret_cast<char*>(h), 2, std::nullopt, conn)) return;
      const auto frame_deadline = Clock::now() + kFrameTimeout;
      std::size_t have = 2;
      FrameHeader fh;
      std::size_t need = 0;
      while ((need = parseFrameHeader(h, have, fh)) == 0) {
        const std::size_t want = (h[1] & 0x7F) == 126 ? 4 : (h[1] & 0x7F) == 127 ? 10 : 2;
        const std::size_t total = want + ((h[1] & 0x80) ? 4 : 0);
        if (!readExactly(fd, reinterpret_cast<char*>(h) + have, total - have, frame_deadline, conn)) return;
        have = total;
      }
      const bool control = fh.opcode >= 8;
      if (fh.reserved_bits || !fh.masked || (control && (!fh.fin || fh.payload_bytes > 125)) ||
          (fh.opcode > 2 && fh.opcode < 8) || fh.opcode > 10)
        return conn.closeWith(1002);  // a protocol error (a client's frames are always masked)
      if (!control && message.size() + fh.payload_bytes > kMaxMessageBytes) {
        // Said, then closed: the payload is never read, whatever the frame claims.
        conn.sendText(errorReply("the message is " + std::to_string(message.size() + fh.payload_bytes) + " bytes; at most " +
                                     std::to_string(kMaxMessageBytes) + " are taken: closing the connection",
                                 ""));
        return conn.closeWith(1009);
      }
      std::string payload(static_cast<std::size_t>(fh.payload_bytes), '\0');
      if (fh.payload_bytes && !readExactly(fd, payload.data(), payload.size(), frame_deadline, conn)) return;
      for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<char>(payload[i] ^ fh.mask[i & 3]);
      switch (fh.opcode) {
        case 8: return conn.closeWith(1000);
        case 9: conn.sendPong(payload); continue;
        case 10: continue;
        case 2:
          if (!fh.fin) return conn.closeWith(1003);
          if (in_text) return conn.closeWith(1002);
          conn.sendText(errorReply("only text messages (JSON) are taken", ""));
          continue;
        case 1:
          if (in_text) return conn.closeWith(1002);  // a new message inside a fragmented one
          message = std::move(payload);
          break;
        case 0:
          if (!in_text) return conn.closeWith(1002);  // a continuation of nothing
          message += payload;
          break;
      }
      in_text = !fh.fin;
      if (in_text) continue;
      std::string text;
      text.swap(message);
      if (!session.onText(text)) return conn.closeWith(1008);
    }
  }

  void reapPeers() {
    std::list<std::unique_ptr<Peer>> done;
    {
      std::lock_guard<std::mutex> lock(mu);
      for (auto it = peers.begin(); it != peers.end();) {
        if ((*it)->done) done.push_back(std::move(*it)), it = peers.erase(it);
        else ++it;
      }
    }
    for (auto& p : done)
      if (p->thread.joinable()) p->thread.join();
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
  // The world, before any thread of ours runs (LiveWorld says why).
  m.ctx.world = loadLiveWorld(*tour, diag);
  if (!m.ctx.world) return nullptr;
  m.ctx.out_dir = fs::absolute(o.out_dir, ec).lexically_normal().string();
  m.ctx.tourgen_exe = o.tourgen_exe;
  m.ctx.preview_w = o.preview_w, m.ctx.preview_h = o.preview_h;
  m.ctx.files = &m.files;
  m.ctx.names = &m.names;

  // The listening socket.
  const std::string where = (o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host) + ":" + std::to_string(o.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC, hints.ai_socktype = SOCK_STREAM, hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(o.port);
  if (const int g = ::getaddrinfo(o.host.c_str(), service.c_str(), &hints, &found); g != 0 || !found) {
    diag.error("--host", 0, "cannot listen on " + where + ": " + ::gai_strerror(g) + "; give an address of this machine (e.g. 127.0.0.1)");
    return nullptr;
  }
  std::string why = "no address";
  // IPv4 first ("localhost" is then 127.0.0.1, where the page's address points).
  std::vector<addrinfo*> order;
  for (addrinfo* a = found; a; a = a->ai_next)
    if (a->ai_family == AF_INET) order.push_back(a);
  for (addrinfo* a = found; a; a = a->ai_next)
    if (a->ai_family != AF_INET) order.push_back(a);
  for (addrinfo* a : order) {
    if (m.listen_fd >= 0) break;
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, 64) == 0) m.listen_fd = fd;
    else why = std::strerror(errno), ::close(fd);
  }
  ::freeaddrinfo(found);
  if (m.listen_fd < 0) {
    diag.error("--port", 0, "cannot listen on " + where + ": " + why + "; choose another --port (0 picks a free one)");
    return nullptr;
  }
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  ::getsockname(m.listen_fd, reinterpret_cast<sockaddr*>(&bound), &len);
  m.port = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port
                                             : reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  m.allowed = allowedHosts(o.host, m.port);
  if (!openOutputInPlace(o.out_dir, m.ctx.inputs, diag)) {
    ::close(m.listen_fd), m.listen_fd = -1;
    return nullptr;
  }
  if (::pipe2(m.wake, O_NONBLOCK | O_CLOEXEC) != 0) {
    ::close(m.listen_fd), m.listen_fd = -1;
    diag.error("--port", 0, std::string("cannot start the server: ") + std::strerror(errno));
    return nullptr;
  }
  for (int k = 0; k < Impl::kWorkers; ++k) m.workers.emplace_back([&m] { m.workerLoop(); });
  m.acceptor = std::thread([&m] { m.acceptLoop(); });
  return s;
}

int TourServer::port() const { return impl_->port; }

std::string TourServer::url() const {
  const std::string& h = impl_->opts.host;
  const std::string shown = h == "0.0.0.0" || h == "::" || h.empty() ? std::string("127.0.0.1") : h.find(':') != std::string::npos ? "[" + h + "]" : h;
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

int TourServer::sessions() const { return impl_->sessions.load(); }

void TourServer::stop() {
  if (!impl_ || impl_->listen_fd < 0) return;
  Impl& m = *impl_;
  m.stopping = true;
  [[maybe_unused]] ssize_t w = ::write(m.wake[1], "s", 1);
  if (m.acceptor.joinable()) m.acceptor.join();
  {
    std::lock_guard<std::mutex> lock(m.mu);
    for (int fd : m.in_flight) ::shutdown(fd, SHUT_RDWR);
    for (const auto& p : m.peers) ::shutdown(p->fd, SHUT_RDWR);  // each page's thread ends and stops its session
    m.cv.notify_all();
  }
  for (std::thread& t : m.workers)
    if (t.joinable()) t.join();
  m.workers.clear();
  for (const Job& j : m.jobs) ::close(j.fd);
  m.jobs.clear();
  std::list<std::unique_ptr<Peer>> peers;
  {
    std::lock_guard<std::mutex> lock(m.mu);
    peers.swap(m.peers);
  }
  for (auto& p : peers)
    if (p->thread.joinable()) p->thread.join();
  ::close(m.listen_fd), m.listen_fd = -1;
  ::close(m.wake[0]), ::close(m.wake[1]);
  m.wake[0] = m.wake[1] = -1;
}

}  // namespace tourgen::serve
