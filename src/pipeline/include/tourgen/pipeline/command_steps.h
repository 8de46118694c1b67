#pragma once
// The user's commands (the paper's mouse drag, §5) per execution step: from a recorded drag
// (--commands FILE.csv, readCommandsFile) or from the tour's online.commands windows.
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

/// The command of every execution step t_c = 0 .. steps-2 (pushes per step, in the tour's
/// units: metres and degrees) into `per_step` (steps - 1 rows, row k at t = k dt_s; 0 rows
/// for steps < 2). With `commands_file`: each of its rows on the step nearest its time,
/// compared with the last step before it is rounded (a row at 1e300 is past the tour, never
/// step 0); `source` becomes the file. Else the windows: the last one listed that holds
/// the step's time; `source` "online.commands" or "none".
/// dt_s [Limit: > 0]. False with one error naming the file and the row's line for a file
/// that readCommandsFile refuses, a row past the tour's last step, or two rows on one step.
bool commandsPerStep(const std::string& commands_file, const std::vector<OnlineCommandWindow>& windows, double dt_s,
                     int steps, std::vector<OnlineCommandRow>& per_step, std::string& source, Diagnostics& diag);

}  // namespace tourgen
