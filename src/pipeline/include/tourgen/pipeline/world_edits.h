#pragma once
// Obstacles that appear during the tour (online.edits, issue 19): a box that appears at a
// time (a forklift parks in the aisle) and is part of both layouts from then on. The guide
// re-plans the rest of its walk from where it is; the known-motion cameras re-plan from their
// configuration then; the receding camera simply sees it; the frames show it as a crate and
// the map draws it with its time. Part of the pipeline (pipeline.h calls these).
#include <string>
#include <vector>

#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

/// The tour's edits checked and applied to the walk planned in `t` (planWalk's last stage):
/// t.edits, the layouts after each, the walks known after each (t.known_targets) and the
/// final walk in t.walk. A box outside the map, or appearing after the tour's end, is
/// BadInput at its line; one that appears on the guide, or leaves it no stop to walk to, is
/// Infeasible (where and when). A stop that became unreachable is skipped with a warning.
PipelineStatus applyWorldEdits(PlannedTour& t);

/// The camera re-planned at each edit (planCameraOf, known-motion planners): from the
/// configuration `cam` has at the edit's step, over the rest of the walk known then, on the
/// layout after it; `cam` is that plan spliced. Infeasible (where and when) when the box
/// takes the camera's view at that step or no path follows.
PipelineStatus replanCameraAtEdits(PlannedTour& t, const CameraRequest& base, CameraPlan& cam);

/// The exact audit of a plan across the edits: each step against the layout in force at it.
void auditAcrossEdits(const PlannedTour& t, CameraPlan& cam);

/// The receding camera across the edits (observer/receding.h's guarantee), after
/// planReceding: a box that appeared over the camera and shut it in (t.receding.caught_step)
/// is Infeasible naming the box, the time and the camera's place; each box it left is a
/// warning with the steps it was inside. Internal when an escape does not begin at a step a
/// box appeared (the camera was in an obstacle it had not been caught by).
PipelineStatus reportRecedingEscapes(PlannedTour& t);

/// A copy of `scene` with the crates of the edits [0, count) added (an object each, named by
/// its label), standing on the floor at floor_y_m.
Scene sceneWithCrates(const Scene& scene, const std::vector<PlannedTour::AppearingBox>& edits, std::size_t count,
                      double floor_y_m);

}  // namespace tourgen
