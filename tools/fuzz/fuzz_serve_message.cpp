// libFuzzer harness for tourgen serve's message checks (serve/protocol.h): any bytes as a
// WebSocket text message give one ClientMessage or one refusal with its reason, never a
// crash, a hang or a sanitizer report.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tourgen/serve/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string why, field;
  const std::optional<tourgen::serve::ClientMessage> m =
      tourgen::serve::parseClientMessage(std::string_view(reinterpret_cast<const char*>(data), size), why, field);
  if (!m && why.empty()) std::abort();  // a refusal always says why
  if (m && !why.empty()) std::abort();
  return 0;
}
