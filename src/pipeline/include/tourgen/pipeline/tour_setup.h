#pragma once
// From a Tour (plain data of the tour file) to each stage's parameters, in the map frame
// (u = x, v = -z, angles in radians). One place, so plan and bench read a tour alike.
#include <string>
#include <vector>

#include "tourgen/guide/guide.h"
#include "tourgen/layout/layout.h"
#include "tourgen/observer/observer.h"
#include "tourgen/observer/smoothing.h"
#include "tourgen/scene/load.h"
#include "tourgen/tour/tour.h"

namespace tourgen {

LoadOptions loadOptionsOf(const Tour& t);
/// What the scene and layouts of `t` are made from (model file, load and layout settings) as
/// one string: two tours with equal keys slice the same layouts (re-planning keeps them).
std::string worldKeyOf(const Tour& t);
LayoutOptions layoutOptionsOf(const Tour& t);
GuideParams guideParamsOf(const Tour& t);
std::vector<GuideStop> guideStopsOf(const Tour& t);
ObserverParams observerParamsOf(const Tour& t);
std::vector<ViewPreference> preferencesOf(const Tour& t);
/// camera.smoothing's limits, checking the camera at every frame between steps at `fps`
/// (0: the tour's render.fps).
SmoothingParams smoothingParamsOf(const Tour& t, double fps = 0);
std::vector<TargetState> targetOf(const GuidePlan& walk);

/// The least time the guide's walk can take [s]: the dwells plus the straight lines from
/// the start through every stop (and guide.perturb's detour), each less two cells (a leg on
/// the walk grid may end a cell's diagonal short), at guide.speed. The planned walk is never
/// shorter (it walks round obstacles, turns, accelerates and dwells at least each dwell).
double walkLowerBound_s(const Tour& t);

/// The tour's work estimated before any leg is planned (issue 31): from walkLowerBound_s,
/// the guide's steps (against kMaxGuideSteps and the memory budget at kBytesPerStep) and,
/// for the best-first and optimal planners (`planner`: "" for the tour's), the
/// least CT'' (those steps x distances x angles, against kMaxCTCells and the budget).
/// `recorded_guide`: the walk comes from --guide, so only the planned walk's steps count.
/// Since every figure is a lower bound, a tour refused here would be refused by the
/// planners too, only later. False with one error naming the tour file, the figure and
/// what to change.
bool checkTourWork(const Tour& t, const std::string& planner, bool recorded_guide, Diagnostics& diag);

}  // namespace tourgen
