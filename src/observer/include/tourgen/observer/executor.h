#pragma once
// On-line modification of the camera's motion (paper §3.3, §4.1, Figure 5): a found plan is
// executed one time step at a time while a user pushes the camera off it; every executed
// configuration stays legal, every move within v_max, and from every executed configuration
// a legal way to the end of the tour is kept (the safe path).
//
// Commands and the CT'' grid. step() is called at t_c = 0, 1, …, steps − 2 with the user's
// push u = (dl_m, dalpha_rad, dh_m) for t_n = t_c + 1. It is quantised to the nearest CT''
// index offset, di = lround(dl_m / l_step_m), dj = lround(dalpha_rad / alpha_step_rad),
// dh = lround(dh_m / h_step_m), and q'' = (i' + di, j' + dj, h' + dh) at t_n, where
// q' = (i', j', h') is the configuration executed at t_c (h: the height level; with one
// level any dh != 0 is OutOfRange). |di|, |dj| or |dh| > 1 is Speed (more than one CT''
// index step per execution step), as is a world move from q' to q'' over the step limit
// (moveWithinLimit, speed_limit.h: the planners'), or a climb over vz_max · dt
// (climbWithinLimit; one level step never is: the executor requires h_step <= vz_max · dt,
// as the planners do). A command that quantises to (0, 0, 0) is "no push": the camera
// follows the safe path (accepted, no search), which is why a held (l, α, h) needs a push,
// not a zero command.
// With height levels the moves are the planners' 27 (movesOf): a move that changes the level
// also needs each end's body free at the other end's level (Legality::bodyAt), for q' → q''
// (else Collision) and inside the safe paths and the viability table alike.
// The checks run in this order; the first that fails is the reason: NoPlan, Finished, Speed
// (index offset, or a non-finite command), OutOfRange, zero command (accepted), Speed
// (v_max, vz_max), Collision (q'' illegal, or the level change's bodies), NoReturn.
// A refused command is cancelled: the camera executes the safe path's configuration at t_n.
//
// Modes.
//  Paper — ExecuteSafePath as Figure 5: StartTime(q'') is the first t_s > t_c at which the
//   safe path's q(t_s) lies in the cone reachable from q'' (Chebyshev index distance <=
//   t_s − t_n, world distance <= v_max · dt · (t_s − t_n)); FindPath(q(t_s), q'') searches
//   backward in time, breadth-first, from q(t_s) down to t_n inside that cone until it
//   generates q'' (success: the safe path becomes the returning sub-path plus the old path
//   from t_s) or exhausts the cone (NoReturn). CT'' marks persist between steps (§4.1; what
//   and why in executor.cpp): a q'' an earlier search already connected is accepted from
//   its marks without a search (OnlineStepResult::settled), and no cell's legality is ever
//   computed twice. A legal q'' in the last slice needs no way back and is accepted.
//  Viability — beyond the paper: at construction, a forward sweep marks R_f (the cells a
//   legal path within v_max reaches from the start: every configuration an execution can be
//   in), evaluating each cell's legality once, and one backward dynamic-programming pass over
//   R_f (the step cost of equation (1) without f1, the params' f4 mode, the same v_max) marks
//   every viable cell (one from which the last slice is reachable) with its next move on a
//   path of least cost-to-go (one byte per cell). A command is accepted exactly when q'' is
//   viable (and passes the speed and range checks); the safe path is then the cheapest
//   continuation from q''. Each check is O(1): one table entry, which also tells Collision
//   from NoReturn. With compare_with_paper, every such command is also decided as Figure 5
//   would from the same state (q' and the safe path), to count the safe commands the
//   paper's mode refuses.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "tourgen/observer/observer.h"

namespace tourgen {

enum class OnlineMode { Paper, Viability };
const char* toString(OnlineMode m);

/// Why a command was refused (None: accepted).
///  Collision — q'' itself is illegal: the camera's disk touches an obstacle or leaves the
///   map, or the segment to the guide is blocked (Legality, exact); with height levels, its
///   body or its lines of sight in the height columns, or a level change q' → q'' whose
///   bodies are not free at both levels.
///  NoReturn — q'' is legal, but no safe way back: Paper, StartTime found no t_s or FindPath
///   exhausted its cone; Viability, q'' is not viable.
///  Speed — more than one CT'' index step in l, α or h, a world move q' → q'' above
///   v_max · dt, a climb above vz_max · dt, or a non-finite command.
///  OutOfRange — q'' lies outside CT''s l, α or height range.
///  Finished — step() at the last slice (or after it): there is no t_n; nothing is executed,
///   OnlineStepResult::t_n is -1 and `executed` is the last executed configuration.
///  NoPlan — the executor could not be built (ready() is false, message() says why).
enum class OnlineReason { None, Collision, NoReturn, Speed, OutOfRange, Finished, NoPlan };
const char* toString(OnlineReason r);

/// The user's push for the next execution step: dl [m], dα [rad], dh [m] (see the top of this file).
struct OnlineCommand {
  double dl_m = 0, dalpha_rad = 0;
  double dh_m = 0;  ///< the height change this step [m]; nearest level offset
};

struct OnlineStepResult {
  bool accepted = false;
  OnlineReason reason = OnlineReason::None;
  int t_n = -1;              ///< the slice executed (t_c + 1); -1 when nothing was executed
  CameraStep executed;       ///< the configuration executed at t_n (q'' when accepted)
  bool zero_command = false; ///< the command quantised to (0, 0): the safe path was followed
  bool settled = false;      ///< Paper: q'' was connected by an earlier search (no search now)
  int t_s = -1;              ///< Paper: StartTime's answer (-1: none, or no search ran)
  /// The mode's own work this step, the comparison's (below) not included. visited: CT''
  /// cells FindPath marked (Viability: 0, a table look-up); legality_checks: cells whose
  /// legality it computed; micros: wall time of this step() without the comparison [µs].
  std::size_t visited = 0;
  std::size_t legality_checks = 0;
  double micros = 0;
  /// Viability with compare_with_paper, for a legal q'' within speed and range: what
  /// Figure 5 decides from the same state (the same q' and safe path), and its own work:
  /// cells FindPath marked, legality computed, wall time [µs] (0 when not checked).
  bool paper_checked = false, paper_accepts = false;
  std::size_t paper_visited = 0, paper_legality_checks = 0;
  double paper_micros = 0;
};

/// Counts over all step() calls so far, by outcome.
struct OnlineCounts {
  int executed = 0;  ///< calls that executed a slice (accepted + refused below)
  int accepted = 0;  ///< of which accepted, zero commands included
  int zero = 0;      ///< of which zero commands
  int settled = 0;   ///< Paper: of the accepted, connected by an earlier search
  int collision = 0, no_return = 0, speed = 0, out_of_range = 0;  ///< refused, by reason
  int finished = 0, no_plan = 0;  ///< calls that executed nothing
  /// Viability with compare_with_paper: commands both decided on their merits (legal q''
  /// within speed and range); of those, the viable ones Figure 5 refuses from the same
  /// state ("refused by the paper's mode although safe"), and the ones it accepts that are
  /// not viable (0 unless something is wrong: Figure 5 only accepts safe commands).
  int paper_compared = 0, paper_refused_safe = 0, paper_accepted_unsafe = 0;
};

/// Executes a found camera plan under user commands (see the top of this file).
class OnlineExecutor {
 public:
  /// plan: found by best-first or optimal with these sight, target, params and prefs (its
  /// steps are checked: one per target step, inside CT'', legal, moves of one index step
  /// within v_max and vz_max, level changes with their bodies free). With height levels the
  /// sight index needs its height columns and h_step <= vz_max · dt. sight and target are
  /// not owned and must outlive the executor.
  /// compare_with_paper: Viability only, also run Figure 5 on every command (counts()).
  /// threads: Viability, the construction pass's team, 0 = automatic as the optimal planner
  /// (min(4, hardware threads) once a slice holds 1,024 cells, else 1), n >= 1 exactly n
  /// [Limit: 0..64]; the table does not depend on it. step() runs on the calling thread.
  /// When the inputs do not fit, ready() is false and message() says why.
  OnlineExecutor(const CameraPlan& plan, const SightIndex& sight, const std::vector<TargetState>& target,
                 const ObserverParams& params, const std::vector<ViewPreference>& prefs, OnlineMode mode,
                 bool compare_with_paper = false, int threads = 0);
  ~OnlineExecutor();
  OnlineExecutor(OnlineExecutor&&) noexcept;
  OnlineExecutor& operator=(OnlineExecutor&&) noexcept;
  OnlineExecutor(const OnlineExecutor&) = delete;
  OnlineExecutor& operator=(const OnlineExecutor&) = delete;

  /// A moved-from executor is not ready(): step() answers NoPlan, the paths are empty.
  bool ready() const;
  const std::string& message() const;
  OnlineMode mode() const;

  /// One execution step at t_c = currentStep(): decides the command, executes t_n, and
  /// advances t_c (unless Finished or NoPlan). Paper mode: ExecuteSafePath's loop body.
  OnlineStepResult step(const OnlineCommand& u);

  int currentStep() const;  ///< t_c: the slice executed last (0 before the first step)
  int steps() const;        ///< the tour's time steps (CT'' slices)
  /// The current safe path: one step per slice t_c … steps − 1 (its first is q').
  std::vector<CameraStep> safePath() const;
  /// The executed path so far: one step per slice 0 … t_c.
  const std::vector<CameraStep>& executedPath() const;
  const OnlineCounts& counts() const;

  /// Construction's own work [s]: checking the plan, and in Viability the two sweeps.
  double precomputeSeconds() const;
  /// The team that ran the viability pass [threads] (0 in Paper mode).
  int passThreads() const;
  /// Memory held per CT'' cell [bytes] (Paper: 2; Viability: 1, +2 with compare_with_paper),
  /// besides O(l × α) per slice while constructing.
  std::size_t bytesPerCell() const;
  /// Viability: whether (k, i, j) at level h can reach the last slice (O(1)), and its least summed step
  /// cost from there (infinity when not viable, or in Paper mode). The cost is not stored (it
  /// would take four more bytes per cell): it is summed with stepCost along the next moves,
  /// O(steps − k). Only cells of R_f (reachable from the plan's start by a legal path within
  /// v_max) are computed; the others, which no execution reaches, answer false.
  bool viable(int k, int i, int j, int h = 0) const;
  double costToGo(int k, int i, int j, int h = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tourgen
