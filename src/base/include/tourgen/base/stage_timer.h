#pragma once
// Wall times of named stages (as Recast's rcScopedTimer and its labels): a StageTimes holds
// label -> seconds in the order the stages began, and a ScopedStageTimer adds the wall time
// of its scope under its label, also when the scope is left by a return or an exception.
// Header only.
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace tourgen {

/// Seconds per stage label, in the order each label was first recorded; recording a label
/// again adds to it (a stage run once per edit, say).
class StageTimes {
 public:
  /// Adds `seconds` to `label` (a new label goes last).
  void add(const std::string& label, double seconds) { slot(label) += seconds; }

  /// The seconds recorded under `label`, 0 when none were.
  double seconds(const std::string& label) const {
    for (const auto& e : entries_)
      if (e.first == label) return e.second;
    return 0;
  }

  bool has(const std::string& label) const {
    for (const auto& e : entries_)
      if (e.first == label) return true;
    return false;
  }

  /// (label, seconds) in order.
  const std::vector<std::pair<std::string, double>>& entries() const { return entries_; }

  void clear() { entries_.clear(); }

  /// The seconds of `label`, created at 0 (last) when new.
  double& slot(const std::string& label) {
    for (auto& e : entries_)
      if (e.first == label) return e.second;
    entries_.emplace_back(label, 0.0);
    return entries_.back().second;
  }

 private:
  std::vector<std::pair<std::string, double>> entries_;
};

/// Adds the wall time from its construction to its end to `times` under `label`. The label
/// takes its place when the timer starts, so an enclosing stage comes before the stages
/// nested in it. `times` must outlive the timer.
class ScopedStageTimer {
 public:
  ScopedStageTimer(StageTimes& times, std::string label)
      : times_(times), label_(std::move(label)), t0_(std::chrono::steady_clock::now()) {
    times_.slot(label_);
  }
  ~ScopedStageTimer() { times_.add(label_, elapsedSeconds()); }
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

  /// The seconds since the timer started.
  double elapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  StageTimes& times_;
  std::string label_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace tourgen
