// A camera that changes height, CT''(t, l, α, h): the goals, measured through the pipeline
// as `tourgen plan` runs it (readTour, planTour), each case in a child process so its peak
// memory is its own:
//  * one level: the tours as written (their camera.height a number) — the reference times;
//  * eight levels (camera.height {min 1.3, max 4.1, step 0.4, neutral 1.7}; the step at most
//    the camera's diameter; vertical_speed a level per step, h0 1.7 in every window,
//    smoothing off) on the demo tour: best-first <= 0.3 s,
//    optimal <= 2 s, peak memory <= 1 GB; on the paper scenario: best-first <= 20 ms;
//  * the generated hall (tours/hall-heights.yaml, seed 34 of tools/hall/make_hall.py) with
//    levels and with camera.height 1.7 instead: the mean |l − l0| and |α − α0| of each
//    (goal: the height-aware camera 2x closer), plan failures, and the exact 3D audit's counts.
// The camera's time is the pipeline's "camera" stage (the search alone); the median of
// kRuns runs. Deterministic inputs: the committed tours; no random seed is involved.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tourgen/base/units.h"
#include "tourgen/pipeline/pipeline.h"
#include "tourgen/pipeline/tour_setup.h"

namespace {

using namespace tourgen;

constexpr int kRuns = 5;

struct Case {
  const char* name;
  const char* tour;      ///< relative to the source tree
  const char* planner;   ///< best-first | optimal
  bool levels;           ///< the eight levels, or one height 1.7 m
};

struct Result {
  double camera_s = 0, peak_mb = 0;
  int status = 0;  ///< PipelineStatus as int
  double l_gap_m = 0, alpha_gap_deg = 0, h_gap_m = 0;
  int steps = 0, audit_fail = 0;
  std::size_t visited = 0;
};

/// The tour's camera given eight levels, or one height of 1.7 m (the tour is read as written).
void setHeights(Tour& tour, bool levels) {
  CameraSpec& c = tour.camera;
  if (!levels) {
    c.height_levels = false, c.height_m = c.height_min_m = c.height_max_m = c.height_neutral_m = 1.7;
    for (PreferenceWindow& w : tour.preferences) w.h0_m = 1.7, w.w5 = 1;
    return;
  }
  // Eight levels from 1.3 m, 0.4 m apart, or the camera's diameter when that is less (a
  // level may be no taller than the body: the paper scenario's camera has a 0.1 m radius).
  c.height_step_m = std::min(0.4, 2 * c.radius_m);
  c.height_levels = true, c.height_min_m = 1.3, c.height_max_m = 1.3 + 7 * c.height_step_m;
  c.height_neutral_m = 1.7;
  c.height_m = c.height_neutral_m;
  c.vertical_speed_mps = std::max(c.vertical_speed_mps, c.height_step_m / tour.time_step_s);
  c.smoothing = false;
}

/// Mean distance of the plan from the preference in force at each step.
void preferenceGaps(const PlannedTour& t, Result& r) {
  const std::vector<ViewPreference> prefs = preferencesOf(*t.tour);
  const std::vector<CameraStep>& s = t.camera_as_executed.steps;
  double l = 0, a = 0, h = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const ViewPreference p = preferenceAt(prefs, k * t.op.dt_s, t.op);
    l += std::fabs(s[k].l_m - p.l0_m), a += std::fabs(s[k].alpha_rad - p.alpha0_rad), h += std::fabs(s[k].h_m - p.h0_m);
  }
  const double n = std::max<std::size_t>(1, s.size());
  r.l_gap_m = l / n, r.alpha_gap_deg = degrees(a / n), r.h_gap_m = h / n, r.steps = static_cast<int>(s.size());
}

Result runOnce(const Case& c) {
  Result r;
  PlannedTour t;
  const std::string path = std::string(TOURGEN_SOURCE_DIR) + "/" + c.tour;
  if (readTour(path, t) != PipelineStatus::Ok) return r.status = 9, r;
  setHeights(*t.tour, c.levels);
  PipelineOptions o;
  o.planner = c.planner, o.smoothing = false;
  r.status = static_cast<int>(planTour(o, t));
  r.camera_s = t.stage_times.seconds("camera");
  if (r.status == 0) {
    preferenceGaps(t, r);
    r.visited = t.camera_as_executed.cells_visited;
    const Audit3dFigures& a = t.audit3d;
    r.audit_fail = a.occluded_steps + a.body_collisions + a.move_collisions + a.frame_occluded + a.frame_collisions;
  }
  return r;
}

/// kRuns runs in one child (the median camera time; its peak RSS), reported through a pipe.
Result runCase(const Case& c) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::vector<Result> runs;
    for (int n = 0; n < kRuns; ++n) runs.push_back(runOnce(c));
    std::sort(runs.begin(), runs.end(), [](const Result& a, const Result& b) { return a.camera_s < b.camera_s; });
    Result r = runs[kRuns / 2];
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    r.peak_mb = u.ru_maxrss / 1024.0;
    const ssize_t w = write(fd[1], &r, sizeof r);
    _exit(w == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fd[1]);
  Result r;
  r.status = 8;
  if (read(fd[0], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) r.status = 8;
  close(fd[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  return r;
}

}  // namespace

int main() {
  std::printf("bench_heights: camera height levels through the pipeline; %d runs a case (median camera time), "
              "each case in its own process (peak RSS); levels: 8 from 1.3 m, 0.4 m apart (at most the camera's diameter), a level per step vertically, smoothing off\n",
              kRuns);
  const Case cases[] = {
      {"demo, one height", "tours/factory-demo.yaml", "best-first", false},
      {"demo, one height", "tours/factory-demo.yaml", "optimal", false},
      {"demo, 8 levels", "tours/factory-demo.yaml", "best-first", true},
      {"demo, 8 levels", "tours/factory-demo.yaml", "optimal", true},
      {"paper, one height", "tours/paper-scenario.yaml", "best-first", false},
      {"paper, 8 levels", "tours/paper-scenario.yaml", "best-first", true},
      {"hall, one height 1.7 m", "tours/hall-heights.yaml", "best-first", false},
      {"hall, 8 levels", "tours/hall-heights.yaml", "best-first", true},
      {"hall, one height 1.7 m", "tours/hall-heights.yaml", "optimal", false},
      {"hall, 8 levels", "tours/hall-heights.yaml", "optimal", true},
  };
  std::printf("%-24s %-10s %7s %10s %9s %12s %9s %9s %9s %6s\n", "case", "planner", "status", "camera_s", "peak_MB",
              "cells", "|l-l0|_m", "|a-a0|_d", "|h-h0|_m", "audit");
  for (const Case& c : cases) {
    const Result r = runCase(c);
    std::printf("%-24s %-10s %7d %10.4f %9.1f %12zu %9.3f %9.2f %9.3f %6d\n", c.name, c.planner, r.status, r.camera_s,
                r.peak_mb, r.visited, r.l_gap_m, r.alpha_gap_deg, r.h_gap_m, r.audit_fail);
  }
  std::printf("goals: demo 8 levels best-first <= 0.3 s, optimal <= 2 s, <= 1024 MB; paper 8 levels best-first <= "
              "0.020 s; hall: 8 levels' |l-l0| and |a-a0| at most half the one height's, status 0, audit 0\n");
  return 0;
}
