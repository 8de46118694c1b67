#pragma once
// An edit of a tour as the page sends it (tourgen serve's edit message, LiveTour::edit).
#include <optional>
#include <string>
#include <vector>

namespace tourgen {

/// The parts of the tour an edit replaces (each only when given), in the tour's units.
struct TourEdit {
  struct Stop {
    double x_m = 0, z_m = 0, dwell_s = 0;
    std::string label;  ///< "" = "Stop k"
  };
  struct Start {
    double x_m = 0, z_m = 0, heading_deg = 0;
    bool heading_given = false;
  };
  struct Preference {
    double from_s = 0, to_s = 0;
    std::optional<double> l0_m, alpha0_deg;  ///< unset: camera.l_neutral, 0
    double w[4] = {1, 1, 1, 1};
    /// camera.height levels: the preferred height and its weight (unset: the levels' neutral, 1).
    std::optional<double> h0_m, w5;
  };
  std::optional<std::vector<Stop>> stops;
  std::optional<Start> start;
  std::optional<std::vector<Preference>> preferences;
  std::optional<std::string> planner;
  std::optional<std::string> online;  ///< the drag's executor: none | safe-path | viability
};

}  // namespace tourgen
