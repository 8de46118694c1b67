#pragma once
// The guide's real motion when it is not the planned walk (issue 19): the same path walked
// with seeded speed changes and pauses, so that a camera which does not know the motion in
// advance (observer/receding.h) can be tested and measured on many different walks. The
// path is the planned one (a detour is planned as an extra stop, tour.h's guide.perturb),
// so every perturbed walk is as legal in the walk layout as the plan.
#include <cstdint>

#include "tourgen/guide/guide.h"

namespace tourgen {

struct GuidePerturbation {
  uint32_t seed = 1;
  /// Speed factors are drawn uniformly in [1 − speed_change, 1 + speed_change] [Limit: 0..0.9].
  double speed_change = 0;
  /// Every speed factor times this: the same walk, faster (> 1) or slower [Limit: 0.1..10].
  double speed_scale = 1;
  /// Mean time between two speed changes [s] (each stretch lasts 0.5..1.5 times it) [Limit: > 0].
  double change_every_s = 4;
  int pauses = 0;        ///< pauses at seeded times of the walk [Limit: 0..1000]
  double pause_s = 2;    ///< each pause's length [s] [Limit: 0..600]
  bool any() const { return speed_change > 0 || speed_scale != 1 || (pauses > 0 && pause_s > 0); }
};

/// `walk` re-timed: its path and headings as planned, its clock warped by the seeded speed
/// factors and pauses; new samples every walk's time step, speeds the planned ones times the
/// factor (0 in a pause); stops' arrival and departure times mapped. Deterministic for a
/// seed. The walk must have samples (planGuide's Ok result). A walk that would last more
/// steps than a plan takes (kMaxGuideSteps, or the memory budget at kBytesPerStep) is not
/// sampled: status TooLong, too_long says how long.
GuidePlan perturbWalk(const GuidePlan& walk, const GuidePerturbation& perturbation, double time_step_s);

}  // namespace tourgen
