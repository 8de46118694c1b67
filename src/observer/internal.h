#pragma once
// What the camera planners share inside src/observer (private: not part of the module's
// headers): the nine moves between CT'' slices, the dynamic programming's relax kernel
// (the optimal planner's forward pull and the executor's backward one), a rectangle of
// slice indices, and the team of worker threads. SliceTeam: run(f) calls f(w) for every
// member w (the caller is member 0) and returns when all are done. A slice of CT'' takes
// tens of microseconds, too short to put threads to sleep and wake them, so the members
// spin between slices (yielding after a while, so a busy machine is not starved).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "tourgen/observer/observer.h"
#include "tourgen/observer/speed_limit.h"

namespace tourgen {

/// The nine moves from slice k to k + 1: move m changes the l index by kDi[m] and the α
/// index by kDj[m]. Move 0 stays; the order is fixed (the planners keep the first of equals).
constexpr int kMoves = 9;
constexpr int kDi[kMoves] = {0, -1, 1, 0, 0, -1, -1, 1, 1};
constexpr int kDj[kMoves] = {0, 0, 0, -1, 1, -1, 1, -1, 1};

/// With height levels, 27 moves: move m changes the level by kDh[m / kMoves] and (l, α) as
/// move m % kMoves does; the first nine keep the level, so with one level only they exist
/// and the planners see the paper's CT''(t, l, α) unchanged.
constexpr int kMoves3 = 27;
constexpr int kDh[3] = {0, -1, 1};
/// The moves a CT'' of ct.n_h levels has: 9 or 27.
inline int movesOf(const CTSpace& ct) { return ct.n_h > 1 ? kMoves3 : kMoves; }
/// Move m's change of the row r = h·n_l + i (CTSpace), given n_l.
inline int rowStepOf(int m, int n_l) { return kDh[m / kMoves] * n_l + kDi[m % kMoves]; }

/// The move with index steps (di, dj); -1 when there is none (a step longer than one).
inline int moveOf(int di, int dj) {
  for (int m = 0; m < kMoves; ++m)
    if (kDi[m] == di && kDj[m] == dj) return m;
  return -1;
}

/// The Paper-mode f4 of every move, normalised: entry m * n_l + i is the move m into l
/// index i (from l index i − kDi[m % 9]; 0 where that lies outside the grid), for the
/// movesOf(ct) moves (a level change adds its height to the distance: f4Distance).
/// Heading-free, so one table serves every slice (planners.cpp).
std::vector<double> paperF4Table(const CTSpace& ct);

/// relaxMoveRow's f4 with F4Mode::World: w4 (already over v_max dt) times the distance moved.
struct WorldF4 {
  double w4;
  double operator()(double du_m, double dv_m) const { return w4 * std::sqrt(du_m * du_m + dv_m * dv_m); }
};
/// relaxMoveRow's f4 with F4Mode::World for a move that changes the level: dz2_m2 is the
/// level step squared.
struct WorldF4Z {
  double w4, dz2_m2;
  double operator()(double du_m, double dv_m) const { return w4 * std::sqrt(du_m * du_m + dv_m * dv_m + dz2_m2); }
};
/// relaxMoveRow's f4 with F4Mode::Paper: w4 f4, the same for the whole row (it depends on
/// the move and l only, paperF4Table).
struct PaperF4 {
  double w4f4;
  double operator()(double, double) const { return w4f4; }
};

/// One move m of the dynamic programming over a row of CT'': for every j in [ja, jb], the
/// other end's cost plus the move's f4 (F4: WorldF4 or PaperF4), kept in best / best_move
/// when the move from (from_u, from_v) in slice k to (to_u, to_v) in slice k + 1 is within
/// limit_m and strictly better (moves come in a fixed order, so ties keep the earlier one).
/// The caller's pointers, shifted by the move, choose the direction: the optimal planner
/// pulls from the predecessors, the executor's viability pass from the successors. The move
/// is a double so the loop stays in one lane width; no branch and no aliasing, so it vectorises.
template <class F4>
__attribute__((always_inline)) inline void relaxMoveRowKernel(
    const double* __restrict other_cost, const double* __restrict from_u, const double* __restrict from_v,
    const double* __restrict to_u, const double* __restrict to_v, double* __restrict best,
    double* __restrict best_move, int ja, int jb, F4 f4, double limit_m, int m) {
  const double move = m;
  for (int j = ja; j <= jb; ++j) {
    const double du = to_u[j] - from_u[j], dv = to_v[j] - from_v[j];
    const double cost = other_cost[j] + f4(du, dv);  // inf stays inf
    const bool better = moveWithinLimit(du, dv, limit_m) & (cost < best[j]);
    best[j] = better ? cost : best[j];
    best_move[j] = better ? move : best_move[j];
  }
}

/// relaxMoveRowKernel compiled for AVX2 (no FMA: moveWithinLimit rounds as in scalar code).
template <class F4>
__attribute__((target("avx2"))) void relaxMoveRowAvx2(const double* other_cost, const double* from_u,
                                                      const double* from_v, const double* to_u, const double* to_v,
                                                      double* best, double* best_move, int ja, int jb, F4 f4,
                                                      double limit_m, int m) {
  relaxMoveRowKernel(other_cost, from_u, from_v, to_u, to_v, best, best_move, ja, jb, f4, limit_m, m);
}

/// relaxMoveRowKernel for the build's default target.
template <class F4>
void relaxMoveRowDefault(const double* other_cost, const double* from_u, const double* from_v, const double* to_u,
                         const double* to_v, double* best, double* best_move, int ja, int jb, F4 f4, double limit_m,
                         int m) {
  relaxMoveRowKernel(other_cost, from_u, from_v, to_u, to_v, best, best_move, ja, jb, f4, limit_m, m);
}

/// relaxMoveRowKernel, its AVX2 build when the CPU has AVX2. (Chosen by hand: clang clones
/// no template with target_clones, nor calls a clone defined in another file.)
template <class F4>
void relaxMoveRow(const double* other_cost, const double* from_u, const double* from_v, const double* to_u,
                  const double* to_v, double* best, double* best_move, int ja, int jb, F4 f4, double limit_m, int m) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2)
    relaxMoveRowAvx2(other_cost, from_u, from_v, to_u, to_v, best, best_move, ja, jb, f4, limit_m, m);
  else
    relaxMoveRowDefault(other_cost, from_u, from_v, to_u, to_v, best, best_move, ja, jb, f4, limit_m, m);
}

/// A rectangle of CT'' slice indices, inclusive; empty when i0 > i1.
struct Box {
  int i0 = 0, i1 = -1, j0 = 0, j1 = -1;
  bool empty() const { return i0 > i1 || j0 > j1; }
  void add(int i, int j) {
    if (empty()) *this = {i, i, j, j};
    else i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
  }
  void merge(const Box& b) {
    if (!b.empty()) add(b.i0, b.j0), add(b.i1, b.j1);
  }
};

class SliceTeam {
 public:
  explicit SliceTeam(int members) {
    for (int w = 1; w < members; ++w) threads_.emplace_back([this, w] { serve(w); });
  }
  ~SliceTeam() {
    stop_.store(true, std::memory_order_release);
    for (std::thread& t : threads_) t.join();
  }
  int size() const { return static_cast<int>(threads_.size()) + 1; }
  template <class F>
  void run(const F& f) {
    const std::function<void(int)> job = f;
    job_ = &job;
    done_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    job(0);
    for (int spins = 0; done_.load(std::memory_order_acquire) < size() - 1; ++spins)
      if (spins > 4000) std::this_thread::yield();
  }

 private:
  void serve(int w) {
    unsigned seen = 0;
    for (;;) {
      for (int spins = 0; generation_.load(std::memory_order_acquire) == seen; ++spins) {
        if (stop_.load(std::memory_order_acquire)) return;
        if (spins > 4000) std::this_thread::yield();
      }
      seen = generation_.load(std::memory_order_acquire);
      (*job_)(w);
      done_.fetch_add(1, std::memory_order_release);
    }
  }
  std::vector<std::thread> threads_;
  std::atomic<unsigned> generation_{0};
  std::atomic<int> done_{0};
  std::atomic<bool> stop_{false};
  const std::function<void(int)>* job_ = nullptr;
};

}  // namespace tourgen
