#pragma once
// Internal: time parameterisation of a planned guide path.
#include "tourgen/guide/guide.h"

namespace tourgen {

/// Fills plan.samples, arrival_s, departure_s and duration_s from plan.pieces: speed
/// <= the walking speed, |acceleration| <= the limit (also sideways in arcs, so tight
/// turns are slower), rest at every stop for its dwell (turning in place to face its
/// point, then towards the next leg), and at every pivot. The end is held until a
/// whole number of time steps.
void timeParameterise(GuidePlan& plan, const GuideParams& params, double start_heading_rad);

}  // namespace tourgen
