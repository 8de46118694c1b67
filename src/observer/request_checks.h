#pragma once
// The request checks planCamera (planners.cpp) and planReceding (receding.cpp) share
// (private to src/observer): each is made once, before anything is allocated, so the
// searches can take the request for granted.
#include <string>
#include <vector>

#include "tourgen/observer/observer.h"

namespace tourgen {

/// "%g" of x: how the checks print a value.
std::string requestNumber(double x);

/// One limit of a request's field: `ok` false names it, "<name> must be <rule> (got <value>)".
struct RequestLimit {
  const char* name;
  double value;
  bool ok;
  const char* rule;
};

/// The first failing limit among `extra` (the caller's own fields) and ObserverParams' own
/// (l range and step, α range and step, v_max, dt, camera radius, start configuration), then
/// the f4 mode, then the guide states (finite) and the preferences (finite, w >= 0). Empty
/// when all hold, else the message of the first failure (a BadRequest).
std::string observerRequestProblem(const ObserverParams& p, const std::vector<RequestLimit>& extra,
                                   const std::vector<TargetState>& target, const std::vector<ViewPreference>& prefs);

/// CT'''s axes for `p`, counted in floating point before anything is cast or allocated:
/// n_l distances and n_alpha angles. Empty when each is at most kMaxAxisCells, else the
/// message (a TooLarge). Precondition: observerRequestProblem(p, ...) is empty.
std::string axisSizeProblem(const ObserverParams& p, double& n_l, double& n_alpha);
/// The same with the height levels n_h counted too, and the level step checked against the
/// vertical speed limit (a step the camera cannot climb in dt makes the levels unreachable).
std::string axisSizeProblem(const ObserverParams& p, double& n_l, double& n_alpha, double& n_h);

/// Empty when the sight index was built for the request's camera radius (max(radius, 1e-9),
/// within 1e-12 m), else the message saying both.
std::string cameraRadiusProblem(double index_radius_m, double camera_radius_m);

}  // namespace tourgen
