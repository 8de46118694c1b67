#pragma once
// What the optimal planner and the executor's viability pass share inside src/observer
// (private: not part of the module's headers): a rectangle of slice indices, and the team
// of worker threads. SliceTeam: run(f) calls f(w) for every member w (the caller is
// member 0) and returns when all are done. A slice of CT'' takes tens of microseconds, too
// short to put threads to sleep and wake them, so the members spin between slices
// (yielding after a while, so a busy machine is not starved).
#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <vector>

namespace tourgen {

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
