// HTTP/1.1 request heads, paths, Host/Origin checks and WebSocket framing (http.h).
#include "tourgen/serve/http.h"

#include <cstring>

namespace tourgen::serve {
namespace {

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

bool equalNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

/// RFC 9110 token characters (a header name, a method).
bool tokenChar(unsigned char c) {
  if (c >= '0' && c <= '9') return true;
  if ((c | 0x20) >= 'a' && (c | 0x20) <= 'z') return true;
  return std::strchr("!#$%&'*+-.^_`|~", c) != nullptr && c != 0;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

uint32_t rotl(uint32_t v, int k) { return (v << k) | (v >> (32 - k)); }

}  // namespace

const std::string* HttpRequest::header(std::string_view name) const {
  for (const auto& [k, v] : headers)
    if (equalNoCase(k, name)) return &v;
  return nullptr;
}

HeadResult parseRequestHead(std::string_view bytes, HttpRequest& out, std::size_t& head_bytes, std::string& why) {
  out = HttpRequest{};
  head_bytes = 0;
  // The end of the head: the first empty line.
  std::size_t end = std::string_view::npos, line_start = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] != '\n') continue;
    const std::size_t len = i - line_start - (i > line_start && bytes[i - 1] == '\r' ? 1 : 0);
    if (len == 0 && line_start > 0) {
      end = i + 1;
      break;
    }
    line_start = i + 1;
  }
  if (end == std::string_view::npos) {
    if (bytes.size() >= kMaxHeadBytes) return why = "the request head is longer than " + std::to_string(kMaxHeadBytes) + " bytes", HeadResult::Bad;
    return HeadResult::Incomplete;
  }
  if (end > kMaxHeadBytes) return why = "the request head is longer than " + std::to_string(kMaxHeadBytes) + " bytes", HeadResult::Bad;
  const std::string_view head = bytes.substr(0, end);
  std::size_t pos = 0;
  bool first = true;
  while (pos < head.size()) {
    std::size_t nl = head.find('\n', pos);
    std::string_view line = head.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) break;
    for (unsigned char c : line)
      if ((c < 0x20 && c != '\t') || c == 0x7F) return why = "the request holds control bytes", HeadResult::Bad;
    if (first) {
      first = false;
      const std::size_t a = line.find(' ');
      const std::size_t b = a == std::string_view::npos ? a : line.find(' ', a + 1);
      if (a == std::string_view::npos || b == std::string_view::npos || line.find(' ', b + 1) != std::string_view::npos)
        return why = "a request line is METHOD TARGET HTTP/1.1", HeadResult::Bad;
      const std::string_view method = line.substr(0, a), target = line.substr(a + 1, b - a - 1), version = line.substr(b + 1);
      if (method.empty() || target.empty()) return why = "a request line is METHOD TARGET HTTP/1.1", HeadResult::Bad;
      for (unsigned char c : method)
        if (!tokenChar(c)) return why = "the method is not a token", HeadResult::Bad;
      if (version != "HTTP/1.1" && version != "HTTP/1.0") return why = "only HTTP/1.0 and HTTP/1.1 are spoken", HeadResult::Bad;
      out.method = method, out.target = target;
      continue;
    }
    if (line.front() == ' ' || line.front() == '\t') return why = "folded header lines are refused", HeadResult::Bad;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) return why = "a header line is NAME: VALUE", HeadResult::Bad;
    for (unsigned char c : line.substr(0, colon))
      if (!tokenChar(c)) return why = "a header name is not a token", HeadResult::Bad;
    if (out.headers.size() >= kMaxHeaders) return why = "more than " + std::to_string(kMaxHeaders) + " headers", HeadResult::Bad;
    out.headers.emplace_back(std::string(line.substr(0, colon)), std::string(trim(line.substr(colon + 1))));
  }
  if (first) return why = "an empty request", HeadResult::Bad;
  head_bytes = end;
  return HeadResult::Complete;
}

std::optional<std::string> decodeTargetPath(std::string_view target) {
  if (target.empty() || target.front() != '/') return std::nullopt;
  const std::size_t cut = target.find_first_of("?#");
  if (cut != std::string_view::npos) target = target.substr(0, cut);
  std::string path;
  path.reserve(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) {
    char c = target[i];
    if (c == '%') {
      if (i + 2 >= target.size()) return std::nullopt;
      const int h = hexValue(target[i + 1]), l = hexValue(target[i + 2]);
      if (h < 0 || l < 0) return std::nullopt;
      c = static_cast<char>(h * 16 + l);
      i += 2;
    }
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) return std::nullopt;
    path += c;
  }
  return path;
}

std::vector<std::string> allowedHosts(const std::string& listen_host, int port) {
  std::vector<std::string> names = {"127.0.0.1", "localhost", "[::1]"};
  std::string h;
  for (char c : listen_host) h += lower(c);
  if (h.find(':') != std::string::npos && h.front() != '[') h = "[" + h + "]";  // an IPv6 address
  // 0.0.0.0 / :: are where the server listens, never what a browser sends.
  if (!h.empty() && h != "0.0.0.0" && h != "[::]") {
    bool known = false;
    for (const std::string& n : names) known = known || n == h;
    if (!known) names.push_back(h);
  }
  std::vector<std::string> out;
  for (const std::string& n : names) {
    out.push_back(n + ":" + std::to_string(port));
    if (port == 80) out.push_back(n);
  }
  return out;
}

bool hostAllowed(std::string_view host, const std::vector<std::string>& allowed) {
  for (const std::string& a : allowed)
    if (equalNoCase(host, a)) return true;
  return false;
}

bool originAllowed(std::string_view origin, const std::vector<std::string>& allowed) {
  const std::string_view scheme = "http://";
  if (origin.size() <= scheme.size() || !equalNoCase(origin.substr(0, scheme.size()), scheme)) return false;
  return hostAllowed(origin.substr(scheme.size()), allowed);
}

std::array<uint8_t, 20> sha1(std::string_view bytes) {
  uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
  // The message padded: 0x80, zeros, the length in bits (big-endian 64-bit).
  std::string m(bytes);
  const uint64_t bits = static_cast<uint64_t>(bytes.size()) * 8;
  m += static_cast<char>(0x80);
  while (m.size() % 64 != 56) m += '\0';
  for (int k = 7; k >= 0; --k) m += static_cast<char>((bits >> (8 * k)) & 0xFF);
  for (std::size_t block = 0; block < m.size(); block += 64) {
    uint32_t w[80];
    for (int t = 0; t < 16; ++t) {
      const auto* p = reinterpret_cast<const unsigned char*>(m.data() + block + 4 * t);
      w[t] = (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
    }
    for (int t = 16; t < 80; ++t) w[t] = rotl(w[t - 3] ^ w[t - 8] ^ w[t - 14] ^ w[t - 16], 1);
    uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int t = 0; t < 80; ++t) {
      uint32_t f, k;
      if (t < 20) f = (b & c) | (~b & d), k = 0x5A827999u;
      else if (t < 40) f = b ^ c ^ d, k = 0x6ED9EBA1u;
      else if (t < 60) f = (b & c) | (b & d) | (c & d), k = 0x8F1BBCDCu;
      else f = b ^ c ^ d, k = 0xCA62C1D6u;
      const uint32_t tmp = rotl(a, 5) + f + e + k + w[t];
      e = d, d = c, c = rotl(b, 30), b = a, a = tmp;
    }
    h[0] += a, h[1] += b, h[2] += c, h[3] += d, h[4] += e;
  }
  std::array<uint8_t, 20> out{};
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 4; ++k) out[static_cast<std::size_t>(4 * i + k)] = static_cast<uint8_t>(h[i] >> (24 - 8 * k));
  return out;
}

std::string base64(const uint8_t* data, std::size_t n) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < n; i += 3) {
    const uint32_t v = (uint32_t(data[i]) << 16) | (i + 1 < n ? uint32_t(data[i + 1]) << 8 : 0) | (i + 2 < n ? uint32_t(data[i + 2]) : 0);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < n ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < n ? abc[v & 63] : '=';
  }
  return out;
}

std::string websocketAccept(std::string_view key) {
  const std::array<uint8_t, 20> d = sha1(std::string(key) + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11");
  return base64(d.data(), d.size());
}

bool validWebsocketKey(std::string_view key) {
  if (key.size() != 24 || key.substr(22) != "==") return false;
  for (std::size_t i = 0; i < 22; ++i) {
    const char c = key[i];
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' || c == '/';
    if (!ok) return false;
  }
  return true;
}

std::size_t parseFrameHeader(const uint8_t* b, std::size_t n, FrameHeader& h) {
  if (n < 2) return 0;
  h = FrameHeader{};
  h.fin = (b[0] & 0x80) != 0;
  h.reserved_bits = (b[0] & 0x70) != 0;
  h.opcode = b[0] & 0x0F;
  h.masked = (b[1] & 0x80) != 0;
  const unsigned len7 = b[1] & 0x7F;
  std::size_t at = 2;
  if (len7 == 126) {
    if (n < 4) return 0;
    h.payload_bytes = (uint64_t(b[2]) << 8) | b[3];
    at = 4;
  } else if (len7 == 127) {
    if (n < 10) return 0;
    h.payload_bytes = 0;
    for (int k = 0; k < 8; ++k) h.payload_bytes = (h.payload_bytes << 8) | b[2 + k];
    at = 10;
  } else {
    h.payload_bytes = len7;
  }
  if (h.masked) {
    if (n < at + 4) return 0;
    std::memcpy(h.mask, b + at, 4);
    at += 4;
  }
  h.header_bytes = at;
  return at;
}

std::string frameOf(int opcode, std::string_view payload) {
  std::string f;
  f += static_cast<char>(0x80 | (opcode & 0x0F));
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(n);
  } else if (n < 65536) {
    f += static_cast<char>(126);
    f += static_cast<char>(n >> 8), f += static_cast<char>(n & 0xFF);
  } else {
    f += static_cast<char>(127);
    for (int k = 7; k >= 0; --k) f += static_cast<char>((static_cast<uint64_t>(n) >> (8 * k)) & 0xFF);
  }
  f.append(payload.data(), payload.size());
  return f;
}

}  // namespace tourgen::serve
