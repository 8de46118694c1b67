// libFuzzer harness for the CSV readers and what they feed (make fuzz; .ci/run). The first
// byte picks the reader, the next ones its parameters, the rest is the file:
//   0  readCommandsFile (--commands) and commandsPerStep on its rows
//   1  readGuideCsv (--guide)
//   2  readPlanCsv (render --camera): guide.csv and camera.csv, split at the first NUL byte
// Asserted, not only "no crash": a refusal is exactly one error, at a line the file has (0:
// the file as a whole), in a message without control characters; what is taken holds what
// the readers promise (plan_csv.h, tour.h, command_steps.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "tourgen/pipeline/command_steps.h"
#include "tourgen/pipeline/plan_csv.h"
#include "tourgen/tour/tour.h"

namespace {

[[noreturn]] void fail(const char* what, const tourgen::Diagnostics& diag) {
  std::fprintf(stderr, "property broken: %s\n", what);
  if (const tourgen::Diagnostic* e = diag.firstError()) std::fprintf(stderr, "%s\n", tourgen::formatDiagnostic(*e).c_str());
  std::abort();
}

int linesOf(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n + (!text.empty() && text.back() != '\n');
}

/// A refusal: one error, at a line of the file (or 0), its message one line of text.
void checkRefusal(const tourgen::Diagnostics& diag, int lines) {
  if (diag.errorCount() != 1) fail("a refusal is exactly one error", diag);
  const tourgen::Diagnostic& e = *diag.firstError();
  // An empty file has a line 1 (where its header should be), as an editor shows it.
  if (e.line < 0 || e.line > std::max(lines, 1)) fail("the error's line is one of the file's", diag);
  if (e.message.empty()) fail("the error says something", diag);
  for (char c : e.message)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) fail("no control character in a message", diag);
}

void checkWalk(const tourgen::GuidePlan& walk, double dt_s, const tourgen::Diagnostics& diag) {
  if (diag.hasErrors()) fail("taken without errors", diag);
  if (walk.samples.size() < 2) fail("a walk has at least two samples", diag);
  for (std::size_t k = 0; k < walk.samples.size(); ++k) {
    const tourgen::GuideSample& s = walk.samples[k];
    if (s.t_s != static_cast<double>(k) * dt_s) fail("sample k is at t = k dt", diag);
    if (!(std::fabs(s.u_m) <= 1e6 && std::fabs(s.v_m) <= 1e6)) fail("positions within 10^6 m", diag);
    if (!std::isfinite(s.heading_rad) || !std::isfinite(s.speed_mps) || s.speed_mps < 0) fail("heading and speed finite", diag);
  }
  if (walk.duration_s != walk.samples.back().t_s) fail("the duration is the last sample's time", diag);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const int which = data[0] % 3;
  // dt in 0.001 .. 10 s (the tour's range), steps 0 .. 4095.
  const double dt_s = 0.001 * (1 + (data[1] * 37 % 10000));
  const int steps = ((data[2] << 8) | data[3]) % 4096;
  const std::string text(reinterpret_cast<const char*>(data + 4), size - 4);
  tourgen::Diagnostics diag;
  if (which == 0) {
    const std::string path = tourgen::fuzz::writeInput("csv", data + 4, size - 4);
    if (path.empty()) return 0;
    const auto rows = tourgen::readCommandsFile(path, diag);
    if (!rows) {
      checkRefusal(diag, linesOf(text));
      return 0;
    }
    if (diag.hasErrors()) fail("taken without errors", diag);
    for (std::size_t k = 0; k < rows->size(); ++k) {
      const tourgen::OnlineCommandRow& r = (*rows)[k];
      if (!(r.t_s >= 0) || !std::isfinite(r.t_s)) fail("t finite and >= 0", diag);
      if (k > 0 && !(r.t_s > (*rows)[k - 1].t_s)) fail("t increases", diag);
      if (k > 0 && !(r.line > (*rows)[k - 1].line)) fail("lines increase", diag);
      if (!(std::fabs(r.dl_m) <= 10) || !(std::fabs(r.dalpha_deg) <= 180) || !(std::fabs(r.dh_m) <= 10))
        fail("dl, dalpha and dh in range", diag);
      if (r.line < 1 || r.line > linesOf(text)) fail("a row's line is one of the file's", diag);
    }
    std::vector<tourgen::OnlineCommandRow> per_step;
    std::string source;
    tourgen::Diagnostics steps_diag;
    if (!tourgen::commandsPerStep(path, {}, dt_s, steps, per_step, source, steps_diag)) {
      checkRefusal(steps_diag, linesOf(text));
      return 0;
    }
    if (per_step.size() != static_cast<std::size_t>(std::max(steps - 1, 0))) fail("one command per execution step", steps_diag);
    // Every row of the file is on exactly one step: the one nearest its time.
    std::size_t placed = 0;
    for (std::size_t k = 0; k < per_step.size(); ++k) {
      if (per_step[k].t_s != static_cast<double>(k) * dt_s) fail("step k at t = k dt", steps_diag);
      placed += per_step[k].line != 0;
    }
    if (placed != rows->size()) fail("every row on one step", steps_diag);
    for (const tourgen::OnlineCommandRow& r : *rows) {
      const long k = std::lround(r.t_s / dt_s);
      if (k < 0 || k >= static_cast<long>(per_step.size()) || per_step[k].line != r.line || per_step[k].dl_m != r.dl_m ||
          per_step[k].dalpha_deg != r.dalpha_deg || per_step[k].dh_m != r.dh_m)
        fail("a row is on the step nearest its time, as it was written", steps_diag);
    }
    if (source != path) fail("the source is the file", steps_diag);
    return 0;
  }
  if (which == 1) {
    const std::string path = tourgen::fuzz::writeInput("csv", data + 4, size - 4);
    if (path.empty()) return 0;
    tourgen::GuidePlan walk;
    if (!tourgen::readGuideCsv(path, dt_s, walk, diag)) checkRefusal(diag, linesOf(text));
    else checkWalk(walk, dt_s, diag);
    return 0;
  }
  // A plan folder: guide.csv before the first NUL, camera.csv after it.
  const std::size_t nul = text.find('\0');
  const std::string guide = text.substr(0, nul), camera = nul == std::string::npos ? std::string() : text.substr(nul + 1);
  const std::string dir = tourgen::fuzz::inputFolder() + "/plan";
  std::filesystem::create_directories(dir);
  for (const auto& [name, bytes] : {std::pair{"guide.csv", &guide}, std::pair{"camera.csv", &camera}}) {
    std::FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
    if (!f) return 0;
    std::fwrite(bytes->data(), 1, bytes->size(), f);
    std::fclose(f);
  }
  tourgen::GuidePlan walk;
  tourgen::CameraPlan cam;
  if (!tourgen::readPlanCsv(dir, dt_s, walk, cam, diag)) {
    const std::string& file = diag.firstError() ? diag.firstError()->file : "";
    checkRefusal(diag, linesOf(file == dir + "/camera.csv" ? camera : guide));
    return 0;
  }
  checkWalk(walk, dt_s, diag);
  if (cam.steps.size() != walk.samples.size()) fail("a camera step per guide sample", diag);
  for (const tourgen::CameraStep& s : cam.steps)
    if (!(std::fabs(s.u_m) <= 1e6 && std::fabs(s.v_m) <= 1e6 && std::fabs(s.l_m) <= 1e6) || !std::isfinite(s.alpha_rad) ||
        !std::isfinite(s.beta_rad))
      fail("camera steps within range", diag);
  return 0;
}
