// libFuzzer harness for the render part reports `tourgen encode` reads back (make fuzz;
// .ci/run). Any bytes as a part's .json: renderPartReportError either names what is wrong
// or guarantees that encode's reads of it (frames_total, size[0], size[1], fps as it takes
// them) cannot throw and are in range. And the other way: every report renderReport writes
// for valid settings (taken from the bytes) passes the check and reads back the same.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "tourgen/pipeline/render_frames.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "property broken: %s (%s)\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json info = nlohmann::json::parse(text, nullptr, false);
  const std::string why = tourgen::renderPartReportError(info);
  if (why.empty()) {
    try {  // exactly as encode reads a part that passed
      const int total = info.value("frames_total", 0);
      const int w = info["size"][0], h = info["size"][1];
      const double fps = info.value("fps", 30.0);
      if (total < 1 || total > 1000000000 || w < 1 || w > 8192 || h < 1 || h > 8192 || !(fps >= 1 && fps <= 240))
        fail("a report that passes is in range", info.dump());
    } catch (const std::exception& e) {
      fail("a report that passes reads without an exception", e.what());
    }
  } else {
    for (char c : why)
      if (static_cast<unsigned char>(c) < 0x20) fail("one line of text", why);
    if (why.find(':') == std::string::npos && why.rfind("is not the JSON report", 0) != 0) fail("names the field", why);
  }
  // The writer's side: settings from the first bytes, within what render takes.
  if (size >= 8) {
    tourgen::RenderSettings rs;
    rs.width = 1 + ((data[0] << 8 | data[1]) % 8192), rs.height = 1 + ((data[2] << 8 | data[3]) % 8192);
    rs.fps = 1 + (data[4] % 240);
    rs.samples = 1 << (data[5] % 4);
    const int total = 1 + ((data[6] << 8 | data[7]) % 100000);
    tourgen::RenderResult r;
    const nlohmann::json rep = tourgen::renderReport(rs, total, 0, total, r);
    const nlohmann::json back = nlohmann::json::parse(rep.dump(1), nullptr, false);
    if (const std::string e = tourgen::renderPartReportError(back); !e.empty()) fail("what render writes, encode takes", e);
    if (back["size"][0] != rs.width || back["size"][1] != rs.height || back.value("frames_total", 0) != total ||
        back.value("fps", 0.0) != rs.fps)
      fail("what render writes reads back the same", back.dump());
  }
  return 0;
}
