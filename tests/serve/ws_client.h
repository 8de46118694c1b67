#pragma once
// A small WebSocket and HTTP client over loopback for tourgen serve's tests and bench: raw
// frames (so a test can send what a browser never would: fragments, oversize frames, other
// origins) and requests with the path sent exactly as given. Every wait is bounded.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tourgen::test {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

inline int connectTo(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

inline bool sendAll(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n) {
    const ssize_t w = send(fd, p, n, MSG_NOSIGNAL);
    if (w <= 0) return false;
    p += w, n -= static_cast<std::size_t>(w);
  }
  return true;
}

/// Reads up to `n` bytes within the deadline; false on timeout or a closed socket.
inline bool recvExactly(int fd, void* out, std::size_t n, Clock::time_point deadline) {
  char* p = static_cast<char*>(out);
  while (n) {
    const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count());
    if (ms <= 0) return false;
    pollfd pf{fd, POLLIN, 0};
    if (poll(&pf, 1, ms) <= 0) return false;
    const ssize_t r = recv(fd, p, n, 0);
    if (r <= 0) return false;
    p += r, n -= static_cast<std::size_t>(r);
  }
  return true;
}

/// One HTTP request with the path sent exactly as given; the status code (0: no answer).
/// `host` is the Host header's value ("" = 127.0.0.1:PORT, as a browser sends it).
inline int httpStatus(int port, const std::string& method, const std::string& raw_path, std::string* body = nullptr,
                      const std::string& host = "") {
  const int fd = connectTo(port);
  if (fd < 0) return 0;
  const std::string h = host.empty() ? "127.0.0.1:" + std::to_string(port) : host;
  const std::string req = method + " " + raw_path + " HTTP/1.1\r\nHost: " + h + "\r\nConnection: close\r\n\r\n";
  sendAll(fd, req.data(), req.size());
  std::string all;
  char buf[4096];
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline) {
    pollfd pf{fd, POLLIN, 0};
    if (poll(&pf, 1, 1000) <= 0) continue;
    const ssize_t r = recv(fd, buf, sizeof buf, 0);
    if (r <= 0) break;
    all.append(buf, static_cast<std::size_t>(r));
  }
  close(fd);
  int code = 0;
  if (std::sscanf(all.c_str(), "HTTP/1.1 %d", &code) != 1) return 0;
  if (body) {
    const std::size_t h = all.find("\r\n\r\n");
    *body = h == std::string::npos ? "" : all.substr(h + 4);
  }
  return code;
}

/// A WebSocket client speaking raw frames.
class WsClient {
 public:
  ~WsClient() {
    if (fd_ >= 0) close(fd_);
  }
  /// The handshake; the HTTP status of the answer (101 = open). `host`: the Host header's
  /// value ("" = 127.0.0.1:PORT).
  int open(int port, const std::string& origin, const std::string& host = "") {
    fd_ = connectTo(port);
    if (fd_ < 0) return 0;
    std::string req = "GET /ws HTTP/1.1\r\nHost: " + (host.empty() ? "127.0.0.1:" + std::to_string(port) : host) +
                      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      "Sec-WebSocket-Version: 13\r\n";
    if (!origin.empty()) req += "Origin: " + origin + "\r\n";
    req += "\r\n";
    sendAll(fd_, req.data(), req.size());
    std::string head;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    char c;
    while (head.find("\r\n\r\n") == std::string::npos && recvExactly(fd_, &c, 1, deadline)) head += c;
    int code = 0;
    std::sscanf(head.c_str(), "HTTP/1.1 %d", &code);
    return code;
  }
  /// One frame, masked as a client must.
  bool sendFrame(int opcode, const std::string& payload, bool fin = true) {
    std::string f;
    f += static_cast<char>((fin ? 0x80 : 0) | opcode);
    const std::size_t n = payload.size();
    if (n < 126) {
      f += static_cast<char>(0x80 | n);
    } else if (n < 65536) {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(n >> 8), f += static_cast<char>(n & 0xFF);
    } else {
      f += static_cast<char>(0x80 | 127);
      for (int k = 7; k >= 0; --k) f += static_cast<char>((static_cast<uint64_t>(n) >> (8 * k)) & 0xFF);
    }
    const char mask[4] = {0x12, 0x34, 0x56, 0x78};
    f.append(mask, 4);
    for (std::size_t k = 0; k < n; ++k) f += static_cast<char>(payload[k] ^ mask[k & 3]);
    return sendAll(fd_, f.data(), f.size());
  }
  bool sendText(const std::string& s) { return sendFrame(1, s); }
  /// A frame header claiming `declared` bytes, and no payload.
  bool sendClaim(uint64_t declared) {
    std::string f;
    f += static_cast<char>(0x81);
    f += static_cast<char>(0x80 | 127);
    for (int k = 7; k >= 0; --k) f += static_cast<char>((declared >> (8 * k)) & 0xFF);
    f.append("\x01\x02\x03\x04", 4);
    return sendAll(fd_, f.data(), f.size());
  }
  struct Frame {
    int opcode = 0;
    std::string payload;
  };
  std::optional<Frame> read(Clock::time_point deadline) {
    unsigned char h[2];
    if (!recvExactly(fd_, h, 2, deadline)) return std::nullopt;
    uint64_t n = h[1] & 0x7F;
    if (n == 126) {
      unsigned char e[2];
      if (!recvExactly(fd_, e, 2, deadline)) return std::nullopt;
      n = (e[0] << 8) | e[1];
    } else if (n == 127) {
      unsigned char e[8];
      if (!recvExactly(fd_, e, 8, deadline)) return std::nullopt;
      n = 0;
      for (unsigned char b : e) n = (n << 8) | b;
    }
    if (n > (64u << 20)) return std::nullopt;
    Frame f;
    f.opcode = h[0] & 0xF;
    f.payload.resize(n);
    if (n && !recvExactly(fd_, f.payload.data(), n, deadline)) return std::nullopt;
    return f;
  }
  /// The next text message of one of `types` within `seconds` (others are kept in `seen`);
  /// binary frames are kept in `binaries`, pings answered with a pong.
  std::optional<Json> nextOf(const std::vector<std::string>& types, double seconds = 30) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
    while (true) {
      std::optional<Frame> f = read(deadline);
      if (!f) return std::nullopt;
      if (f->opcode == 8) {
        closed_ = true;
        return std::nullopt;
      }
      if (f->opcode == 2) {
        if (keep_binaries) binaries.push_back(std::move(f->payload));
        continue;
      }
      if (f->opcode == 9) {  // a ping: answered as a browser does, or the server closes after 60 s
        sendFrame(10, f->payload);
        continue;
      }
      if (f->opcode != 1) continue;
      Json j = Json::parse(f->payload, nullptr, false);
      if (j.is_object())
        for (const std::string& t : types)
          if (j.value("type", "") == t) return j;
      if (keep_seen) seen.push_back(j);
    }
  }
  std::optional<Json> next(const std::string& type, double seconds = 30) { return nextOf({type}, seconds); }
  /// Whether the server closed the connection within `seconds` (a close frame or EOF).
  bool closedWithin(double seconds) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
    while (Clock::now() < deadline) {
      if (closed_) return true;
      pollfd pf{fd_, POLLIN, 0};
      if (poll(&pf, 1, 100) <= 0) continue;
      std::optional<Frame> f = read(deadline);
      if (!f || f->opcode == 8) return true;
    }
    return false;
  }
  std::vector<Json> seen;
  std::vector<std::string> binaries;
  bool keep_seen = true, keep_binaries = true;  ///< a long run keeps neither

 private:
  int fd_ = -1;
  bool closed_ = false;
};

}  // namespace tourgen::test
