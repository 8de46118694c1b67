// libFuzzer harness for tourgen serve's message checks and replies (serve/protocol.h) and its
// HTTP and WebSocket parsers (serve/http.h): any bytes as a WebSocket text message give one
// ClientMessage or one refusal with its reason, and the reply that refusal is sent as is
// well-formed UTF-8 and valid JSON (an ill-formed reply once aborted the server); any bytes
// as a request head or a frame header are parsed within their bounds. Never a crash, a hang
// or a sanitizer report.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "tourgen/serve/http.h"
#include "tourgen/serve/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tourgen::serve;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string why, field;
  const std::optional<ClientMessage> m = parseClientMessage(text, why, field);
  if (!m && why.empty()) std::abort();  // a refusal always says why
  if (m && !why.empty()) std::abort();
  if (!m) {
    if (!validUtf8(why) || !validUtf8(field)) std::abort();  // quoted text cut inside a character
    const std::string reply = errorReply(why, field);        // as the session sends it
    const nlohmann::json back = nlohmann::json::parse(reply, nullptr, false);
    if (!back.is_object() || back.value("type", "") != "error") std::abort();
  }
  // The reply of any bytes at all (a label, a name the page sent) and its clipping.
  const std::string any = errorReply(text, text);
  if (!validUtf8(any) || nlohmann::json::parse(any, nullptr, false).is_discarded()) std::abort();
  const std::string clipped = clipUtf8(text, 40);
  if (clipped.size() > 40 || !validUtf8(clipped)) std::abort();
  // The server's parsers on the same bytes.
  HttpRequest req;
  std::size_t head = 0;
  if (parseRequestHead(text, req, head, why) == HeadResult::Complete && (head > size || head > kMaxHeadBytes)) std::abort();
  if (const std::optional<std::string> p = decodeTargetPath(text))
    for (unsigned char c : *p)
      if (c < 0x20 || c == 0x7F) std::abort();
  FrameHeader fh;
  const std::size_t n = parseFrameHeader(data, size, fh);
  if (n > size || (n && (n < 2 || n > 14))) std::abort();
  return 0;
}
