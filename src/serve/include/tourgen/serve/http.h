#pragma once
// The HTTP/1.1 and WebSocket (RFC 6455) pieces of tourgen serve's server, as pure functions
// over bytes (no I/O), so that each is tested and fuzzed on its own: a request's head, the
// path it names, whether it is addressed to this server, the WebSocket handshake's key and
// a frame's header.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tourgen::serve {

inline constexpr std::size_t kMaxHeadBytes = 8 * 1024;  ///< a longer request head is refused (431)
inline constexpr std::size_t kMaxHeaders = 64;

struct HttpRequest {
  std::string method;  ///< "GET", as sent
  std::string target;  ///< the request target as sent ("/files/a.yaml?x")
  std::vector<std::pair<std::string, std::string>> headers;  ///< names as sent, values trimmed
  /// The first header of that name (ASCII case-insensitive); nullptr when absent.
  const std::string* header(std::string_view name) const;
};

enum class HeadResult { Incomplete, Complete, Bad };

/// Parses the request head at the start of `bytes` (request line and header lines up to the
/// empty line; CRLF, LF alone accepted). Complete: `out` filled and `head_bytes` = the head's
/// length. Incomplete: no empty line yet (and fewer than kMaxHeadBytes bytes). Bad: `why` says
/// what (a malformed request line, not HTTP/1.x, a header without a name, control bytes, obs-fold,
/// more than kMaxHeaders headers, a head longer than kMaxHeadBytes).
HeadResult parseRequestHead(std::string_view bytes, HttpRequest& out, std::size_t& head_bytes, std::string& why);

/// The path a request target names, percent-decoded: nullopt unless it starts with '/', every
/// '%' is followed by two hex digits, and the decoded path holds no byte below 0x20 or 0x7F (so
/// "%00" never truncates a name). The query ("?…") and fragment are dropped.
std::optional<std::string> decodeTargetPath(std::string_view target);

/// The Host values this server answers to (DNS rebinding: a page of another site that resolves
/// its own name to 127.0.0.1 still sends its own name): "127.0.0.1:PORT", "localhost:PORT",
/// "[::1]:PORT" and "HOST:PORT" for the --host it listens on (an IPv6 address in brackets); each
/// also without ":PORT" when PORT is 80. Lower case.
std::vector<std::string> allowedHosts(const std::string& listen_host, int port);
/// Whether a request's Host header value is one of `allowed` (ASCII case-insensitive).
bool hostAllowed(std::string_view host, const std::vector<std::string>& allowed);
/// Whether an Origin header value is "http://" + one of `allowed` (case-insensitive).
bool originAllowed(std::string_view origin, const std::vector<std::string>& allowed);

/// SHA-1 of `bytes` (FIPS 180-4; the WebSocket handshake needs it, nothing secret does).
std::array<uint8_t, 20> sha1(std::string_view bytes);
std::string base64(const uint8_t* data, std::size_t n);
/// Sec-WebSocket-Accept for a Sec-WebSocket-Key (RFC 6455 §4.2.2).
std::string websocketAccept(std::string_view key);
/// Whether a Sec-WebSocket-Key is 16 bytes in base64 (24 characters ending "==").
bool validWebsocketKey(std::string_view key);

/// A WebSocket frame's header (RFC 6455 §5.2).
struct FrameHeader {
  bool fin = false;
  int opcode = 0;
  bool masked = false;
  uint8_t mask[4] = {0, 0, 0, 0};
  uint64_t payload_bytes = 0;
  std::size_t header_bytes = 0;  ///< 2 .. 14
  bool reserved_bits = false;    ///< RSV1-3 set (no extension is negotiated: an error)
};
/// Reads a frame header from the first `n` bytes: the header's length when complete (`h`
/// filled), 0 when more bytes are needed. The payload's length is read, never trusted: the
/// caller compares it with its bound before it reads (or allocates) anything.
std::size_t parseFrameHeader(const uint8_t* bytes, std::size_t n, FrameHeader& h);
/// A server frame (unmasked) holding `payload`, final, of `opcode`.
std::string frameOf(int opcode, std::string_view payload);

}  // namespace tourgen::serve
