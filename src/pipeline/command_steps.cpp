// The user's commands per execution step (see command_steps.h).
#include "tourgen/pipeline/command_steps.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tourgen {

bool commandsPerStep(const std::string& commands_file, const std::vector<OnlineCommandWindow>& windows, double dt_s,
                     int steps, std::vector<OnlineCommandRow>& per_step, std::string& source, Diagnostics& diag) {
  const double dt = dt_s;
  per_step.assign(static_cast<std::size_t>(std::max(steps - 1, 0)), OnlineCommandRow{});
  for (int k = 0; k + 1 < steps; ++k) per_step[k].t_s = k * dt;
  if (!commands_file.empty()) {
    std::optional<std::vector<OnlineCommandRow>> rows = readCommandsFile(commands_file, diag);
    if (!rows) return false;
    std::vector<int> line_of(per_step.size(), 0);
    for (const OnlineCommandRow& r : *rows) {
      // Compared with the last step before it is rounded: lround of 1e300 / dt overflows
      // (to a negative index). t >= 0 and finite (readCommandsFile).
      const double q = r.t_s / dt;
      if (!(q < steps - 1.5)) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "t = %g s is past the tour's last execution step (t = %.1f s; the tour lasts %.1f s)",
                      r.t_s, std::max(steps - 2, 0) * dt, std::max(steps - 1, 0) * dt);
        diag.error(commands_file, r.line, buf);
        return false;
      }
      const long k = std::lround(q);  // 0 .. steps - 2
      if (line_of[k]) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "falls on the same time step as line %d (steps are %g s apart); keep one row per step",
                      line_of[k], dt);
        diag.error(commands_file, r.line, buf);
        return false;
      }
      line_of[k] = r.line;
      per_step[k].dl_m = r.dl_m, per_step[k].dalpha_deg = r.dalpha_deg, per_step[k].dh_m = r.dh_m;
      per_step[k].line = r.line;
    }
    source = commands_file;
    return true;
  }
  for (std::size_t k = 0; k < per_step.size(); ++k)
    for (const OnlineCommandWindow& w : windows)
      if (per_step[k].t_s >= w.from_s - 1e-9 && per_step[k].t_s < w.to_s - 1e-9)
        per_step[k].dl_m = w.dl_m, per_step[k].dalpha_deg = w.dalpha_deg, per_step[k].dh_m = w.dh_m,
        per_step[k].line = w.line;
  source = windows.empty() ? "none" : "online.commands";
  return true;
}

}  // namespace tourgen
