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

}  // namespace tourgen
