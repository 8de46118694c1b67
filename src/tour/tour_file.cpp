// Tour files (YAML, yaml-cpp): every key checked, every error one message with the
// file and line, unknown keys answered with the nearest known one.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>
#include <functional>
#include <map>
#include <set>

#include "tourgen/base/line_reader.h"
#include "tourgen/base/paths.h"
#include "tourgen/tour/tour.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// Thrown inside the reader only; readTourFile turns it into the one diagnostic.
struct TourError {
  int line;
  std::string message;
};

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string join(const std::string& where, const std::string& key) { return where.empty() ? key : where + "." + key; }

class Reader {
 public:
  /// The node must be a mapping whose keys are all in `allowed`.
  void mapping(const YAML::Node& n, const std::string& where, std::initializer_list<const char*> allowed) {
    if (!n.IsMap())
      throw TourError{lineOf(n), (where.empty() ? std::string("the tour") : where) +
                                     " must be a mapping of keys (key: value)"};
    std::vector<std::string> seen;
    for (const auto& kv : n) {
      // A key is a word; yaml-cpp's as<std::string> throws "bad conversion" for the rest.
      if (!kv.first.IsScalar())
        throw TourError{lineOf(kv.first), std::string("a key ") + (where.empty() ? "at the top" : "in " + where) + " is " +
                                              (kv.first.IsMap() ? "a mapping" : kv.first.IsSequence() ? "a list" : "empty") +
                                              "; keys are plain words (key: value)"};
      const std::string key = kv.first.Scalar();
      // YAML keys are unique; yaml-cpp would keep the first and drop the second silently.
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        throw TourError{lineOf(kv.first), "duplicate key " + quoteUserText(join(where, key)) +
                                              " (a key may appear once in a mapping; remove one of them)"};
      seen.push_back(key);
      bool known = false;
      std::string best;
      std::size_t best_d = 1000;
      for (const char* a : allowed) {
        if (key == a) known = true;
        const std::size_t d = editDistance(key, a);
        if (d < best_d) best_d = d, best = a;
      }
      if (!known) {
        std::string msg = "unknown key " + quoteUserText(join(where, key));
        if (best_d <= std::max<std::size_t>(2, key.size() / 3)) msg += "; did you mean \"" + best + "\"?";
        else {
          msg += "; known keys here:";
          for (const char* a : allowed) msg += std::string(" ") + a;
        }
        throw TourError{lineOf(kv.first), msg};
      }
    }
  }

  double number(const YAML::Node& n, const std::string& what) {
    if (!n.IsScalar()) throw TourError{lineOf(n), what + " must be a number"};
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw TourError{lineOf(n), what + " must be a number (got " + quoteUserText(n.Scalar()) + ")"};
    }
    if (!std::isfinite(v)) throw TourError{lineOf(n), what + " must be a finite number (got " + n.Scalar() + ")"};
    return v;
  }

  /// Reads parent[key] into `out` if present; `check` returns an error text or "".
  void number(const YAML::Node& parent, const char* key, const std::string& where, double& out,
              const std::function<std::string(double)>& check = {}) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string what = join(where, key);
    const double v = number(n, what);
    if (check) {
      const std::string why = check(v);
      if (!why.empty()) throw TourError{lineOf(n), what + " must be " + why + " (got " + fmt(v) + ")"};
    }
    out = v;
  }

  /// Text: valid UTF-8 without control characters (labels and names end up in JSON, XML
  /// and VRML, which take neither).
  std::string text(const YAML::Node& n, const std::string& what) {
    if (!n.IsScalar()) throw TourError{lineOf(n), what + " must be text"};
    const std::string& v = n.Scalar();
    for (std::size_t i = 0; i < v.size();) {
      const unsigned char c = static_cast<unsigned char>(v[i]);
      if (c < 0x20 || c == 0x7F)
        throw TourError{lineOf(n), what + " must not hold control characters (byte " + std::to_string(c) + " at " +
                                       std::to_string(i + 1) + ")"};
      const int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
      bool ok = len > 0 && i + len <= v.size() && !(len == 2 && c < 0xC2) && !(len == 4 && c > 0xF4);
      for (int k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(v[i + k]) & 0xC0) == 0x80;
      if (ok && len == 3) {  // no overlong forms, no surrogates
        const unsigned char d = static_cast<unsigned char>(v[i + 1]);
        ok = !(c == 0xE0 && d < 0xA0) && !(c == 0xED && d >= 0xA0);
      }
      if (ok && len == 4) {
        const unsigned char d = static_cast<unsigned char>(v[i + 1]);
        ok = !(c == 0xF0 && d < 0x90) && !(c == 0xF4 && d >= 0x90);
      }
      if (!ok)
        throw TourError{lineOf(n), what + " is not valid UTF-8 (at byte " + std::to_string(i + 1) +
                                       "); save the tour file as UTF-8"};
      i += len;
    }
    return v;
  }

  void choice(const YAML::Node& parent, const char* key, const std::string& where, std::string& out,
              std::initializer_list<const char*> options) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string v = text(n, join(where, key));
    std::string list;
    for (const char* o : options) {
      if (v == o) {
        out = v;
        return;
      }
      list += std::string(list.empty() ? "" : ", ") + o;
    }
    throw TourError{lineOf(n), join(where, key) + " must be one of " + list + " (got " + quoteUserText(v) + ")"};
  }

  /// A list of exactly `count` numbers.
  std::vector<double> numbers(const YAML::Node& n, const std::string& what, std::size_t count) {
    if (!n.IsSequence() || n.size() != count)
      throw TourError{lineOf(n), what + " must be a list of " + std::to_string(count) + " numbers, e.g. [" +
                                     (count == 2 ? "0.1, 2.0" : count == 3 ? "0.5, 0.5, 0.5" : "1, 1, 1, 1") + "]"};
    std::vector<double> out;
    for (std::size_t k = 0; k < count; ++k) out.push_back(number(n[k], what + "[" + std::to_string(k) + "]"));
    return out;
  }
};

const auto nonNegative = [](double v) { return v >= 0 ? std::string() : std::string(">= 0"); };
std::function<std::string(double)> within(double lo, double hi) {
  return [lo, hi](double v) {
    return v >= lo && v <= hi ? std::string() : "between " + fmt(lo) + " and " + fmt(hi);
  };
}

void readLayout(Reader& r, const YAML::Node& n, Tour& t) {
  r.mapping(n, "layout", {"floor", "cell", "margin", "walk_band", "sight_band", "ceiling"});
  if (const YAML::Node c = n["ceiling"]) {
    t.ceiling_line = lineOf(c);
    double ceiling = 0;
    r.number(n, "ceiling", "layout", ceiling, within(0.1, 100));
    t.ceiling_m = ceiling;
  }
  if (n["cell"]) t.cell_line = lineOf(n["cell"]);
  if (const YAML::Node f = n["floor"]) {
    t.floor_line = lineOf(f);
    if (f.IsScalar() && f.Scalar() == "auto") t.floor_y_m.reset();
    else t.floor_y_m = r.number(f, "layout.floor");
  }
  r.number(n, "cell", "layout", t.cell_m, within(0.01, 2));
  r.number(n, "margin", "layout", t.margin_m, within(0, 100));
  for (auto [key, band] : {std::pair{"walk_band", t.walk_band_m}, std::pair{"sight_band", t.sight_band_m}}) {
    const YAML::Node b = n[key];
    if (!b) continue;
    const auto v = r.numbers(b, std::string("layout.") + key, 2);
    if (v[0] >= v[1])
      throw TourError{lineOf(b), std::string("layout.") + key + " must be [LO, HI] with LO < HI (got [" + fmt(v[0]) +
                                     ", " + fmt(v[1]) + "])"};
    band[0] = v[0], band[1] = v[1];
  }
}

std::pair<double, double> readXZ(Reader& r, const YAML::Node& n, const std::string& what) {
  const auto v = r.numbers(n, what, 2);
  return {v[0], v[1]};
}

void readGuide(Reader& r, const YAML::Node& n, Tour& t) {
  GuideSpec& g = t.guide;
  r.mapping(n, "guide", {"radius", "height", "speed", "acceleration", "turning_radius", "turn_rate", "start", "stops", "perturb"});
  r.number(n, "radius", "guide", g.radius_m, within(0.05, 5));
  r.number(n, "height", "guide", g.height_m, within(0.1, 10));
  r.number(n, "speed", "guide", g.speed_mps, within(0.05, 20));
  r.number(n, "acceleration", "guide", g.acceleration_mps2, within(0.05, 100));
  r.number(n, "turning_radius", "guide", g.turning_radius_m, within(0, 100));
  r.number(n, "turn_rate", "guide", g.turn_rate_degps, within(1, 3600));
  const YAML::Node start = n["start"];
  if (!start) throw TourError{lineOf(n), "guide.start is missing: give the guide's start, e.g. start: {position: [0, 19], heading: 90}"};
  r.mapping(start, "guide.start", {"position", "heading"});
  if (!start["position"]) throw TourError{lineOf(start), "guide.start.position is missing ([x, z] in metres)"};
  std::tie(g.start_x_m, g.start_z_m) = readXZ(r, start["position"], "guide.start.position");
  g.start_line = lineOf(start);
  r.number(start, "heading", "guide.start", g.start_heading_deg);
  g.start_heading_deg = std::remainder(g.start_heading_deg, 360.0);  // any finite heading, as an angle
  const YAML::Node stops = n["stops"];
  if (!stops || !stops.IsSequence() || stops.size() == 0)
    throw TourError{lineOf(stops ? stops : n), "guide.stops must be a list of at least one stop"};
  g.stops_line = lineOf(stops);
  if (stops.size() > kMaxTourStops)
    throw TourError{lineOf(stops), "guide.stops holds " + std::to_string(stops.size()) + " stops; a tour takes at most " +
                                       std::to_string(kMaxTourStops) + " (each leg is planned on its own): split the tour"};
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const YAML::Node s = stops[k];
    const std::string where = "guide.stops[" + std::to_string(k) + "]";
    r.mapping(s, where, {"position", "dwell", "label", "face"});
    TourStop stop;
    stop.line = lineOf(s);
    if (!s["position"]) throw TourError{lineOf(s), where + ".position is missing ([x, z] in metres)"};
    std::tie(stop.x_m, stop.z_m) = readXZ(r, s["position"], where + ".position");
    r.number(s, "dwell", where, stop.dwell_s, within(0, 3600));
    if (s["label"]) stop.label = r.text(s["label"], where + ".label");
    else stop.label = "Stop " + std::to_string(k + 1);
    if (s["face"]) stop.face_xz_m = readXZ(r, s["face"], where + ".face");
    g.stops.push_back(stop);
  }
  if (const YAML::Node p = n["perturb"]) {
    GuidePerturbSpec& q = g.perturb;
    q.line = lineOf(p);
    r.mapping(p, "guide.perturb", {"seed", "speed", "every", "pauses", "pause", "detour"});
    double seed = q.seed, pauses = q.pauses;
    r.number(p, "seed", "guide.perturb", seed,
             [](double v) { return v >= 0 && v <= 4294967295.0 && v == std::floor(v) ? "" : std::string("a whole number 0..4294967295"); });
    r.number(p, "speed", "guide.perturb", q.speed, within(0, 0.9));
    r.number(p, "every", "guide.perturb", q.every_s, within(0.1, 3600));
    r.number(p, "pauses", "guide.perturb", pauses,
             [](double v) { return v >= 0 && v <= 1000 && v == std::floor(v) ? "" : std::string("a whole number 0..1000"); });
    r.number(p, "pause", "guide.perturb", q.pause_s, within(0, 600));
    q.seed = static_cast<uint32_t>(seed), q.pauses = static_cast<int>(pauses);
    if (const YAML::Node d = p["detour"]) {
      r.mapping(d, "guide.perturb.detour", {"via", "before_stop"});
      q.detour = true, q.detour_line = lineOf(d);
      if (!d["via"]) throw TourError{lineOf(d), "guide.perturb.detour.via is missing ([x, z] in metres: the point walked via)"};
      std::tie(q.via_x_m, q.via_z_m) = readXZ(r, d["via"], "guide.perturb.detour.via");
      double before = 0;
      const double stops_n = static_cast<double>(g.stops.size());
      r.number(d, "before_stop", "guide.perturb.detour", before, [stops_n](double v) {
        return v >= 0 && v < stops_n && v == std::floor(v) ? "" : "the index of a stop, 0.." + fmt(stops_n - 1);
      });
      q.before_stop = static_cast<int>(before);
    }
  }
}

/// camera.height (a number, or the mapping of levels) and camera.vertical_speed.
void readCameraHeight(Reader& r, const YAML::Node& n, CameraSpec& c) {
  r.number(n, "vertical_speed", "camera", c.vertical_speed_mps, within(0.01, 100));
  if (n["vertical_speed"]) c.vertical_speed_line = lineOf(n["vertical_speed"]);
  const YAML::Node h = n["height"];
  if (!h) return;
  c.height_line = lineOf(h);
  if (h.IsScalar()) {
    r.number(n, "height", "camera", c.height_m, within(0.05, 100));
    c.height_min_m = c.height_max_m = c.height_neutral_m = c.height_m;
    return;
  }
  r.mapping(h, "camera.height", {"min", "max", "step", "neutral"});
  for (const char* key : {"min", "max", "step"})
    if (!h[key])
      throw TourError{lineOf(h), std::string("camera.height.") + key +
                                     " is missing (levels are {min: 1.3, max: 4.1, step: 0.4}, metres above the floor)"};
  r.number(h, "min", "camera.height", c.height_min_m, within(0.05, 100));
  r.number(h, "max", "camera.height", c.height_max_m, within(0.05, 100));
  r.number(h, "step", "camera.height", c.height_step_m, within(0.01, 100));
  if (c.height_max_m < c.height_min_m)
    throw TourError{lineOf(h), "camera.height.min must be <= camera.height.max (got " + fmt(c.height_min_m) + " > " +
                                   fmt(c.height_max_m) + ")"};
  // Counted in floating point before anything is made of them.
  const double levels = std::floor((c.height_max_m - c.height_min_m) / c.height_step_m + 1e-9) + 1;
  if (levels > kMaxCameraLevels)
    throw TourError{lineOf(h), "camera.height gives " + fmt(levels) + " levels; at most " + std::to_string(kMaxCameraLevels) +
                                   ": make camera.height.step larger"};
  const double top = c.height_min_m + (levels - 1) * c.height_step_m;
  if (top < c.height_max_m - 1e-9)
    throw TourError{lineOf(h), "camera.height.max " + fmt(c.height_max_m) + " is not a level: from min " +
                                   fmt(c.height_min_m) + " in steps of " + fmt(c.height_step_m) + " the levels end at " +
                                   fmt(top) + "; make max " + fmt(top) + " or change the step"};
  c.height_neutral_m = std::clamp(1.7, c.height_min_m, c.height_max_m);
  r.number(h, "neutral", "camera.height", c.height_neutral_m);
  if (c.height_neutral_m < c.height_min_m - 1e-9 || c.height_neutral_m > c.height_max_m + 1e-9)
    throw TourError{lineOf(h["neutral"]), "camera.height.neutral must lie between min and max (got " +
                                              fmt(c.height_neutral_m) + ")"};
  c.height_levels = levels > 1;
  c.height_m = c.height_neutral_m;  // what a single-height consumer takes
}

void readCamera(Reader& r, const YAML::Node& n, Tour& t) {
  CameraSpec& c = t.camera;
  r.mapping(n, "camera", {"height", "look_at_height", "fov", "framing", "radius", "v_max", "distance", "angle", "start", "f4",
                          "smoothing", "window", "budget_us", "vertical_speed"});
  if (const YAML::Node w = n["window"]) {
    if (w.IsScalar() && w.Scalar() == "whole") {
      c.window = 0;
    } else {
      double window = c.window;
      r.number(n, "window", "camera", window, [](double v) {
        return v >= 1 && v <= 100000 && v == std::floor(v) ? "" : std::string("a whole number of time steps 1..100000, or whole");
      });
      c.window = static_cast<int>(window);
    }
  }
  r.number(n, "budget_us", "camera", c.budget_us, within(0, 1e7));
  r.choice(n, "f4", "camera", c.f4, {"paper", "world"});
  if (const YAML::Node sm = n["smoothing"]) {
    c.smoothing_line = lineOf(sm);
    if (sm.IsScalar()) {
      std::string v = "on";
      r.choice(n, "smoothing", "camera", v, {"on", "off"});
      c.smoothing = v == "on";
    } else {
      r.mapping(sm, "camera.smoothing", {"max_accel", "max_jerk", "time_scale"});
      r.number(sm, "max_accel", "camera.smoothing", c.smooth_max_accel_mps2,
               [](double v) { return v > 0 && v <= 100 ? "" : std::string("in (0, 100] m/s^2"); });
      r.number(sm, "max_jerk", "camera.smoothing", c.smooth_max_jerk_mps3,
               [](double v) { return v > 0 && v <= 10000 ? "" : std::string("in (0, 10000] m/s^3"); });
      r.number(sm, "time_scale", "camera.smoothing", c.smooth_time_scale_s,
               [](double v) { return v >= 0.05 && v <= 10 ? "" : std::string("in [0.05, 10] s"); });
    }
  }
  readCameraHeight(r, n, c);
  r.number(n, "look_at_height", "camera", c.look_at_height_m, within(0.05, 100));
  r.number(n, "fov", "camera", c.fov_deg, [](double v) { return v > 0 && v < 180 ? "" : std::string("in (0, 180) degrees"); });
  r.number(n, "framing", "camera", c.framing_deg, [](double v) { return std::fabs(v) < 60 ? "" : std::string("in (-60, 60) degrees"); });
  r.number(n, "radius", "camera", c.radius_m, within(0, 10));
  r.number(n, "v_max", "camera", c.v_max_mps, within(0.01, 100));
  if (const YAML::Node d = n["distance"]) {
    r.mapping(d, "camera.distance", {"min", "neutral", "max"});
    c.distance_line = lineOf(d);
    // At most 1 km: a view across any factory hall (the planners' CT'' grows with it).
    r.number(d, "min", "camera.distance", c.l_min_m, within(0.01, 1000));
    r.number(d, "neutral", "camera.distance", c.l_neutral_m, within(0.01, 1000));
    r.number(d, "max", "camera.distance", c.l_max_m, within(0.01, 1000));
    if (c.l_min_m > c.l_max_m)
      throw TourError{lineOf(d), "camera.distance.min must be <= camera.distance.max (got " + fmt(c.l_min_m) + " > " +
                                     fmt(c.l_max_m) + ")"};
    if (c.l_neutral_m < c.l_min_m || c.l_neutral_m > c.l_max_m)
      throw TourError{lineOf(d), "camera.distance.neutral must lie between min and max (got " + fmt(c.l_neutral_m) + ")"};
  }
  if (const YAML::Node a = n["angle"]) {
    r.mapping(a, "camera.angle", {"range", "step"});
    r.number(a, "range", "camera.angle", c.angle_range_deg, [](double v) { return v > 0 && v <= 180 ? "" : std::string("in (0, 180] degrees"); });
    r.number(a, "step", "camera.angle", c.angle_step_deg, [](double v) { return v >= 0.1 && v <= 90 ? "" : std::string("in [0.1, 90] degrees"); });
  }
  if (const YAML::Node s = n["start"]) {
    r.mapping(s, "camera.start", {"distance", "angle"});
    r.number(s, "distance", "camera.start", c.start_l_m, within(0.01, 1000));
    r.number(s, "angle", "camera.start", c.start_alpha_deg);
  } else {
    c.start_l_m = c.l_neutral_m;
  }
  if (c.start_l_m < c.l_min_m || c.start_l_m > c.l_max_m)
    throw TourError{lineOf(n["start"] ? n["start"] : n), "camera.start.distance must lie between camera.distance.min and max (got " + fmt(c.start_l_m) + ")"};
  if (std::fabs(c.start_alpha_deg) > c.angle_range_deg)
    throw TourError{lineOf(n["start"] ? n["start"] : n), "camera.start.angle must lie within ±camera.angle.range (got " + fmt(c.start_alpha_deg) + ")"};
}

void readPreferences(Reader& r, const YAML::Node& n, Tour& t) {
  if (!n.IsSequence()) throw TourError{lineOf(n), "preferences must be a list of windows"};
  for (std::size_t k = 0; k < n.size(); ++k) {
    const YAML::Node p = n[k];
    const std::string where = "preferences[" + std::to_string(k) + "]";
    r.mapping(p, where, {"from", "to", "l0", "alpha0", "h0", "w"});
    PreferenceWindow w;
    w.line = lineOf(p);
    w.l0_m = t.camera.l_neutral_m;
    w.h0_m = t.camera.height_neutral_m;
    r.number(p, "from", where, w.from_s, nonNegative);
    r.number(p, "to", where, w.to_s, nonNegative);
    if (!p["to"]) throw TourError{lineOf(p), where + ".to is missing (the window's end time in seconds)"};
    if (w.to_s <= w.from_s)
      throw TourError{lineOf(p), where + " must have from < to (got " + fmt(w.from_s) + " .. " + fmt(w.to_s) + ")"};
    r.number(p, "l0", where, w.l0_m, within(0.01, 1000));
    r.number(p, "alpha0", where, w.alpha0_deg, within(-180, 180));
    const CameraSpec& c = t.camera;
    if (const YAML::Node h0 = p["h0"]) {
      if (!c.height_levels)
        throw TourError{lineOf(h0), where + ".h0 is a preferred camera height: it needs camera.height levels "
                                            "({min, max, step}); remove it or give the levels"};
      r.number(p, "h0", where, w.h0_m);
      if (w.h0_m < c.height_min_m - 1e-9 || w.h0_m > c.height_max_m + 1e-9)
        throw TourError{lineOf(h0), where + ".h0 must lie within camera.height's levels, " + fmt(c.height_min_m) + " .. " +
                                        fmt(c.height_max_m) + " m (got " + fmt(w.h0_m) + ")"};
    }
    if (const YAML::Node ws = p["w"]) {
      // Four weights, or five with camera.height levels (the fifth weighs |h - h0|).
      const std::size_t count = ws.IsSequence() && ws.size() == 5 && c.height_levels ? 5 : 4;
      if (ws.IsSequence() && ws.size() == 5 && !c.height_levels)
        throw TourError{lineOf(ws), where + ".w[4] weighs the camera height term: it needs camera.height levels "
                                            "({min, max, step}); give four weights or the levels"};
      const auto v = r.numbers(ws, where + ".w", count);
      for (std::size_t i = 0; i < count; ++i) {
        const std::string at = where + ".w[" + std::to_string(i) + "]";
        if (v[i] < 0) throw TourError{lineOf(ws), at + " must be >= 0 (got " + fmt(v[i]) + ")"};
        if (v[i] > 1e6) throw TourError{lineOf(ws), at + " must be at most 1e6 (got " + fmt(v[i]) + ")"};
        if (i < 4) w.w[i] = v[i];
        else w.w5 = v[i];
      }
    }
    t.preferences.push_back(w);
  }
}

/// The bounds of a mover: a vehicle's size, a floor's extent, a speed no plant vehicle
/// exceeds, a path the animation's float keys resolve to its shortest segment (1 mm in 5 km).
constexpr double kMaxMoverSize_m = 50, kMaxMoverCoordinate_m = 100000, kMaxMoverSpeed_mps = 20;
constexpr double kMinMoverSegment_m = 1e-3, kMaxMoverPath_m = 5000;

/// world.movers[k].shape: {box: [length, height, width]} or {cylinder: [radius, height]}.
void readMoverShape(Reader& r, const YAML::Node& n, const std::string& where, MoverSpec& m) {
  r.mapping(n, where, {"box", "cylinder"});
  if (n.size() != 1)
    throw TourError{lineOf(n), where + " must be one of {box: [length, height, width]} or {cylinder: [radius, height]} "
                                       "(metres)"};
  const bool box = static_cast<bool>(n["box"]);
  const YAML::Node dims = box ? n["box"] : n["cylinder"];
  const std::string what = where + (box ? ".box" : ".cylinder");
  if (!dims.IsSequence() || dims.size() != (box ? 3u : 2u))
    throw TourError{lineOf(dims), what + (box ? " must be [length, height, width] in metres, e.g. [1.2, 0.5, 0.8]"
                                              : " must be [radius, height] in metres, e.g. [0.4, 1.2]")};
  m.shape = box ? MoverSpec::Shape::Box : MoverSpec::Shape::Cylinder;
  m.size_m[2] = 0;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const double v = r.number(dims[k], what + "[" + std::to_string(k) + "]");
    if (!(v > 0) || v > kMaxMoverSize_m)
      throw TourError{lineOf(dims[k]), what + "[" + std::to_string(k) + "] must be in (0, " + fmt(kMaxMoverSize_m) +
                                           "] m (got " + fmt(v) + ")"};
    m.size_m[k] = v;
  }
}

/// world.movers[k].path: [[x, z], ...], at least 2 points, no segment shorter than 1 mm (the
/// closing one of a loop too), `budget` points left for this mover (counted before reading).
void readMoverPath(Reader& r, const YAML::Node& p, const std::string& where, std::size_t& budget, MoverSpec& m) {
  const std::string what = where + ".path";
  if (!p.IsSequence() || p.size() < 2)
    throw TourError{lineOf(p), what + " must be a list of at least 2 points [x, z] in metres, e.g. [[-20, 3], [20, 3]]"};
  if (p.size() > budget)
    throw TourError{lineOf(p), what + " holds " + std::to_string(p.size()) + " points; world.movers take at most " +
                                   std::to_string(kMaxMoverPathPoints) + " path points in all (" + std::to_string(budget) +
                                   " left for this one): simplify the path"};
  budget -= p.size();
  double length_m = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::string at = what + "[" + std::to_string(k) + "]";
    const auto [x, z] = readXZ(r, p[k], at);
    if (std::fabs(x) > kMaxMoverCoordinate_m || std::fabs(z) > kMaxMoverCoordinate_m)
      throw TourError{lineOf(p[k]), at + " must lie within " + fmt(kMaxMoverCoordinate_m) + " m of the origin (got [" +
                                        fmt(x) + ", " + fmt(z) + "])"};
    if (k > 0) {
      const double d = std::hypot(x - m.path_xz_m.back().first, z - m.path_xz_m.back().second);
      if (d < kMinMoverSegment_m)
        throw TourError{lineOf(p[k]), at + " is " + (d == 0 ? std::string("the same point as") : fmt(d) + " m from") +
                                          " the point before it; a segment must be at least 1 mm long: remove one"};
      length_m += d;
    }
    m.path_xz_m.push_back({x, z});
  }
  if (m.loop) {
    const double d = std::hypot(m.path_xz_m.front().first - m.path_xz_m.back().first,
                                m.path_xz_m.front().second - m.path_xz_m.back().second);
    if (d < kMinMoverSegment_m)
      throw TourError{lineOf(p[p.size() - 1]), what + "'s last point is the first one again (" + fmt(d) +
                                                   " m away); a loop closes by itself: remove the last point"};
    length_m += d;
  }
  if (length_m > kMaxMoverPath_m)
    throw TourError{lineOf(p), what + " is " + fmt(length_m) + " m long" + (m.loop ? " round the loop" : "") +
                                   "; at most " + fmt(kMaxMoverPath_m) + " m: split it into movers"};
}

void readMovers(Reader& r, const YAML::Node& n, Tour& t) {
  if (!n.IsSequence()) throw TourError{lineOf(n), "world.movers must be a list of movers ({label, shape, path, speed, ...})"};
  if (n.size() > kMaxMovers)
    throw TourError{lineOf(n), "world.movers holds " + std::to_string(n.size()) + " movers; at most " +
                                   std::to_string(kMaxMovers) + " are taken"};
  std::size_t budget = kMaxMoverPathPoints;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const YAML::Node e = n[k];
    const std::string where = "world.movers[" + std::to_string(k) + "]";
    r.mapping(e, where, {"label", "shape", "path", "speed", "loop", "start", "colour"});
    MoverSpec m;
    m.line = lineOf(e);
    m.label = e["label"] ? r.text(e["label"], where + ".label") : "mover " + std::to_string(k + 1);
    if (m.label.empty()) throw TourError{lineOf(e["label"]), where + ".label is empty; give the mover a name"};
    for (const MoverSpec& o : t.world.movers)
      if (o.label == m.label)
        throw TourError{lineOf(e["label"] ? e["label"] : e), where + ".label " + quoteUserText(m.label) +
                                                                  " is the label of the mover at line " +
                                                                  std::to_string(o.line) + " too; give each mover its own"};
    if (!e["shape"])
      throw TourError{lineOf(e), where + ".shape is missing: {box: [length, height, width]} or {cylinder: [radius, height]}"};
    readMoverShape(r, e["shape"], where + ".shape", m);
    r.number(e, "speed", where, m.speed_mps, [](double v) {
      return v > 0 && v <= kMaxMoverSpeed_mps ? "" : "in (0, " + fmt(kMaxMoverSpeed_mps) + "] m/s";
    });
    r.number(e, "start", where, m.start_s, within(-86400, 86400));
    if (const YAML::Node l = e["loop"]) {
      std::string v = "false";
      r.choice(e, "loop", where, v, {"true", "false"});
      m.loop = v == "true";
    }
    if (!e["path"]) throw TourError{lineOf(e), where + ".path is missing: a list of points [x, z] in metres"};
    readMoverPath(r, e["path"], where, budget, m);
    if (const YAML::Node c = e["colour"]) {
      const auto v = r.numbers(c, where + ".colour", 3);
      for (std::size_t i = 0; i < 3; ++i) {
        if (v[i] < 0 || v[i] > 1)
          throw TourError{lineOf(c), where + ".colour[" + std::to_string(i) + "] must be in [0, 1] (got " + fmt(v[i]) + ")"};
        m.colour[i] = v[i];
      }
      m.has_colour = true;
    }
    t.world.movers.push_back(std::move(m));
  }
}

void readWorld(Reader& r, const YAML::Node& n, Tour& t) {
  r.mapping(n, "world", {"time_offset", "movers"});
  t.world.line = lineOf(n);
  // A day either way: a model's clocks start at its own times (startTime), often 0.
  r.number(n, "time_offset", "world", t.world.time_offset_s, within(-86400, 86400));
  if (n["movers"]) readMovers(r, n["movers"], t);
}

void readOnline(Reader& r, const YAML::Node& n, Tour& t) {
  r.mapping(n, "online", {"mode", "edits", "commands"});
  t.online_line = n["mode"] ? lineOf(n["mode"]) : lineOf(n);
  r.choice(n, "mode", "online", t.online_mode, {"none", "safe-path", "viability"});
  if (const YAML::Node e = n["edits"]) {
    if (!e.IsSequence()) throw TourError{lineOf(e), "online.edits must be a list"};
    // Each box keeps its own copy of the layouts and of the scene to render: a bound.
    if (e.size() > kMaxOnlineEdits)
      throw TourError{lineOf(e), "online.edits holds " + std::to_string(e.size()) + " boxes; at most " +
                                     std::to_string(kMaxOnlineEdits) + " are taken"};
    for (std::size_t k = 0; k < e.size(); ++k) {
      const std::string where = "online.edits[" + std::to_string(k) + "]";
      r.mapping(e[k], where, {"at", "box", "height", "label"});
      OnlineEdit ed;
      ed.line = lineOf(e[k]);
      if (!e[k]["at"]) throw TourError{lineOf(e[k]), where + ".at is missing: the time (seconds) the box appears"};
      r.number(e[k], "at", where, ed.at_s, nonNegative);
      r.number(e[k], "height", where, ed.height_m, within(0.01, 100));
      ed.label = e[k]["label"] ? r.text(e[k]["label"], where + ".label") : "box " + std::to_string(k + 1);
      if (!e[k]["box"]) throw TourError{lineOf(e[k]), where + ".box is missing ([min_x, min_z, max_x, max_z] in metres)"};
      const auto b = r.numbers(e[k]["box"], where + ".box", 4);
      if (b[0] >= b[2] || b[1] >= b[3])
        throw TourError{lineOf(e[k]["box"]), where + ".box must be [min_x, min_z, max_x, max_z] with min < max"};
      ed.min_x_m = b[0], ed.min_z_m = b[1], ed.max_x_m = b[2], ed.max_z_m = b[3];
      t.online_edits.push_back(ed);
    }
  }
  if (const YAML::Node c = n["commands"]) {
    if (!c.IsSequence()) throw TourError{lineOf(c), "online.commands must be a list of {from, to, distance, angle}"};
    for (std::size_t k = 0; k < c.size(); ++k) {
      const std::string where = "online.commands[" + std::to_string(k) + "]";
      r.mapping(c[k], where, {"from", "to", "distance", "angle", "height"});
      OnlineCommandWindow w;
      w.line = lineOf(c[k]);
      if (!c[k]["from"] || !c[k]["to"])
        throw TourError{lineOf(c[k]), where + " needs from and to (seconds): the time window of the push"};
      r.number(c[k], "from", where, w.from_s, nonNegative);
      r.number(c[k], "to", where, w.to_s, nonNegative);
      if (w.to_s <= w.from_s) throw TourError{lineOf(c[k]), where + ".to must be after from (got " + fmt(w.from_s) + " .. " + fmt(w.to_s) + ")"};
      r.number(c[k], "distance", where, w.dl_m, [](double v) { return std::fabs(v) <= 10 ? "" : std::string("in -10 .. 10 m per step"); });
      r.number(c[k], "angle", where, w.dalpha_deg, [](double v) { return std::fabs(v) <= 180 ? "" : std::string("in -180 .. 180 degrees per step"); });
      r.number(c[k], "height", where, w.dh_m, [](double v) { return std::fabs(v) <= 10 ? "" : std::string("in -10 .. 10 m per step"); });
      t.online_commands.push_back(w);
    }
  }
}

void readRender(Reader& r, const YAML::Node& n, Tour& t) {
  r.mapping(n, "render", {"size", "fps", "samples", "avatar"});
  t.render.line = n["size"] ? lineOf(n["size"]) : n["samples"] ? lineOf(n["samples"]) : lineOf(n);
  if (const YAML::Node s = n["size"]) {
    const auto v = r.numbers(s, "render.size", 2);
    for (double d : v)
      if (d < 1 || d > 8192 || d != std::floor(d))
        throw TourError{lineOf(s), "render.size must be [WIDTH, HEIGHT], whole pixels in 1..8192 (got " + fmt(d) + ")"};
    t.render.width_px = static_cast<int>(v[0]), t.render.height_px = static_cast<int>(v[1]);
  }
  r.number(n, "fps", "render", t.render.fps, within(1, 240));
  double samples = t.render.samples;
  r.number(n, "samples", "render", samples, [](double v) { return v == 1 || v == 2 || v == 4 || v == 8 ? "" : std::string("1, 2, 4 or 8"); });
  t.render.samples = static_cast<int>(samples);
  if (n["avatar"]) t.render.avatar = r.text(n["avatar"], "render.avatar");
}

/// Empty when `name` is a plain file name (letters, digits, '-', '_', '.', not starting
/// with a dot, at most 100 characters); else what is wrong with it.
std::string plainNameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > 100) return "is longer than 100 characters";
  if (name[0] == '.') return "starts with a dot";
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.')
      return "holds " + quoteUserText(std::string(1, c)) + ", which a plain file name does not";
  return "";
}

Tour readTour(const YAML::Node& root, const std::string& path) {
  Reader r;
  Tour t;
  t.file = path;
  t.name = fs::path(path).stem().string();
  r.mapping(root, "", {"name", "model", "units", "up", "time_step", "layout", "guide", "camera", "preferences",
                       "planner", "online", "render", "world"});
  if (root["name"]) t.name = r.text(root["name"], "name");
  // The name is the default output folder (output/<name>): a plain file name only.
  if (const std::string bad = plainNameProblem(t.name); !bad.empty())
    throw TourError{root["name"] ? lineOf(root["name"]) : 1,
                    (root["name"] ? "name " + quoteUserText(t.name) : "the tour's name, from its file name " + quoteUserText(t.name) +
                                                                                  ",") +
                        " " + bad + "; give the tour a name of letters, digits, '-', '_' and '.', not starting with a dot"};
  const YAML::Node model = root["model"];
  if (!model) throw TourError{1, "model is missing: name the model file, relative to this tour file"};
  const std::string model_rel = r.text(model, "model");
  t.model_line = lineOf(model);
  const fs::path dir = fs::path(path).parent_path();
  t.model = (fs::path(model_rel).is_absolute() ? fs::path(model_rel) : dir / model_rel).lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(t.model, ec)) {
    const std::string kind = fileKind(t.model);
    if (kind == "nothing" || kind == "a broken symbolic link")
      throw TourError{t.model_line, "model file " + quoteUserText(model_rel) + " not found (looked for " + t.model +
                                        "); the path is relative to the tour file"};
    throw TourError{t.model_line, "model " + quoteUserText(model_rel) + " is " + kind + ", not a model file"};
  }
  r.number(root, "units", "", t.units_m, within(1e-6, 1e6));
  r.choice(root, "up", "", t.up, {"auto", "y", "z"});
  r.number(root, "time_step", "", t.time_step_s, within(0.001, 10));
  if (root["time_step"]) t.time_step_line = lineOf(root["time_step"]);
  if (root["layout"]) readLayout(r, root["layout"], t);
  if (!root["guide"]) throw TourError{1, "guide is missing: the tour needs a guide with a start and stops"};
  readGuide(r, root["guide"], t);
  if (root["camera"]) readCamera(r, root["camera"], t);
  if (root["preferences"]) readPreferences(r, root["preferences"], t);
  r.choice(root, "planner", "", t.planner, {"best-first", "optimal", "reactive", "receding"});
  if (root["online"]) readOnline(r, root["online"], t);
  if (root["render"]) readRender(r, root["render"], t);
  if (root["world"]) readWorld(r, root["world"], t);
  return t;
}

}  // namespace

std::optional<std::vector<OnlineCommandRow>> readCommandsFile(const std::string& path, Diagnostics& diag) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    diag.error(path, 0, fs::exists(path, ec) ? "is " + fileKind(path) + ", not a commands file" : "no such commands file");
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<OnlineCommandRow> rows;
  std::string text;
  int line = 0;
  auto fail = [&](const std::string& why) {
    diag.error(path, line, why);
    return std::nullopt;
  };
  BoundedLineReader lines(in, kMaxCsvLineBytes);  // a 1.5 GB line costs 4 kB, not 1.5 GB
  for (;;) {
    const BoundedLineReader::Result got = lines.next(text);
    line = lines.lineNumber();
    if (got == BoundedLineReader::Result::TooLong)
      return fail("the line is longer than " + std::to_string(kMaxCsvLineBytes) +
                  " bytes (comments too); a row is t,dl,dalpha[,dh]: is it the right file?");
    if (got == BoundedLineReader::Result::Error) {
      line = 0;
      return fail("cannot be read");
    }
    if (got == BoundedLineReader::Result::End) break;
    // strtod stops at a NUL: "1,2,3\0junk" would be taken as 1,2,3 and the rest dropped.
    if (text.find('\0') != std::string::npos) return fail("holds a NUL byte; a commands file is text, rows t,dl,dalpha[,dh]");
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const std::size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') continue;
    if (rows.empty() && text.compare(first, 11, "t,dl,dalpha") == 0) continue;  // the header (t,dl,dalpha,dh too)
    if (text.size() > 256) return fail("the row is longer than 256 characters; a row is t,dl,dalpha[,dh]");
    if (rows.size() >= kMaxCommandRows)
      return fail("more than " + std::to_string(kMaxCommandRows) + " rows; split the drag or use online.commands windows");
    double v[4] = {0, 0, 0, 0};  // t, dl, dalpha and the optional dh
    const char* p = text.c_str();
    for (int k = 0; k < 4; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(p, &end);
      // Overflow is ±HUGE_VAL (not finite: refused); an underflow's ERANGE comes with the
      // denormal or 0 it rounds to, a finite number taken as it is.
      if (end == p || !std::isfinite(v[k]))
        return fail("column " + std::to_string(k + 1) + " is not a finite number; a row is t,dl,dalpha[,dh] (seconds, "
                    "metres, degrees and metres per step), got " + quoteUserText(text));
      p = end;
      while (*p == ' ' || *p == '\t') ++p;
      if (k == 2 && *p == '\0') break;  // no dh: 0
      if (k < 3) {
        if (*p != ',') return fail("expected 3 or 4 comma-separated values t,dl,dalpha[,dh], got " + quoteUserText(text));
        ++p;
      }
    }
    if (*p != '\0') return fail("more than 4 values; a row is t,dl,dalpha[,dh], got " + quoteUserText(text));
    if (v[0] < 0) return fail("t must be >= 0 (got " + fmt(v[0]) + ")");
    if (!rows.empty() && v[0] <= rows.back().t_s)
      return fail("t must increase from row to row (got " + fmt(v[0]) + " after " + fmt(rows.back().t_s) + ")");
    if (std::fabs(v[1]) > 10) return fail("dl must be within -10 .. 10 m per step (got " + fmt(v[1]) + ")");
    if (std::fabs(v[2]) > 180) return fail("dalpha must be within -180 .. 180 degrees per step (got " + fmt(v[2]) + ")");
    if (std::fabs(v[3]) > 10) return fail("dh must be within -10 .. 10 m per step (got " + fmt(v[3]) + ")");
    rows.push_back({v[0], v[1], v[2], line, v[3]});
  }
  if (in.bad()) {
    line = 0;
    return fail("cannot be read");
  }
  return rows;
}

/// The first line where the YAML nests deeper than `limit` levels: flow brackets ([ {)
/// outside quotes and comments, plus block levels (deeper indentation, "- " items), 0 when
/// it does not. yaml-cpp recurses once per level and gives up deep down with "bad file".
int lineBeyondYamlNesting(const std::string& text, int limit) {
  int line = 1, flow = 0;
  std::vector<int> indents;  // block levels open on the way to this line
  std::size_t i = 0;
  while (i < text.size()) {
    // Start of a line: its indentation and leading "- " items open block levels.
    std::size_t k = i;
    while (k < text.size() && text[k] == ' ') ++k;
    const bool blank = k >= text.size() || text[k] == '\n' || text[k] == '\r' || text[k] == '#';
    if (!blank && flow == 0) {
      int indent = static_cast<int>(k - i);
      while (!indents.empty() && indents.back() >= indent) indents.pop_back();
      indents.push_back(indent);
      while (k + 1 < text.size() && text[k] == '-' && text[k + 1] == ' ') {
        k += 2;
        while (k < text.size() && text[k] == ' ') ++k;
        indents.push_back(static_cast<int>(k - i));
      }
      if (static_cast<int>(indents.size()) > limit) return line;
    }
    // The rest of the line: flow brackets outside quotes and comments.
    char quote = 0;
    char before = 0;  // the last character before this one that is not a blank (0: none on this line)
    for (; k < text.size() && text[k] != '\n'; before = text[k] == ' ' || text[k] == '\t' ? before : text[k], ++k) {
      const char c = text[k];
      if (quote) {
        if (c == '\\' && quote == '"') ++k;
        else if (c == quote) quote = 0;
        continue;
      }
      // A quote begins a quoted scalar only where a scalar begins (it's, x'y, -'y are plain
      // text, whose brackets after them count).
      const bool blank_before = k > 0 && (text[k - 1] == ' ' || text[k - 1] == '\t');
      if ((c == '"' || c == '\'') &&
          (before == 0 || std::strchr("[{,", before) || (std::strchr(":-?", before) && blank_before)))
        quote = c;
      else if (c == '#' && (k == 0 || text[k - 1] == ' ' || text[k - 1] == '\t')) break;
      else if (c == '[' || c == '{') {
        if (++flow + static_cast<int>(indents.size()) > limit) return line;
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
    }
    while (k < text.size() && text[k] != '\n') ++k;
    i = k + 1;
    ++line;
  }
  return 0;
}

std::optional<Tour> readTourFile(const std::string& path, Diagnostics& diag) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    diag.error(path, 0, "no such tour file");
    return std::nullopt;
  }
  if (!fs::is_regular_file(path, ec)) {
    diag.error(path, 0, "is " + fileKind(path) + ", not a tour file");
    return std::nullopt;
  }
  // A tour is a few kilobytes; the parser builds the whole document before a key is checked.
  constexpr std::uintmax_t kMaxTourBytes = 4u << 20;
  if (const std::uintmax_t bytes = fs::file_size(path, ec); !ec && bytes > kMaxTourBytes) {
    diag.error(path, 0, "is " + std::to_string(bytes >> 20) + " MB; a tour file is at most 4 MB (is it the right file?)");
    return std::nullopt;
  }
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) {
      diag.error(path, 0, "cannot be read");
      return std::nullopt;
    }
  }
  constexpr int kMaxYamlNesting = 32;
  if (const int deep = lineBeyondYamlNesting(text, kMaxYamlNesting)) {
    diag.error(path, deep, "the YAML nests more than " + std::to_string(kMaxYamlNesting) +
                               " levels deep here (a tour needs 5); tourgen refuses it before parsing");
    return std::nullopt;
  }
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) {
      diag.error(path, 1, "the tour file is empty; see tours/README.md for its keys");
      return std::nullopt;
    }
    return readTour(root, path);
  } catch (const TourError& e) {
    diag.error(path, e.line, e.message);
  } catch (const YAML::ParserException& e) {
    // The parser may notice a problem only past the last line; name the last line then.
    int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    if (e.msg == YAML::ErrorMsg::BAD_FILE) {
      // yaml-cpp's words for its recursion limit (DeepRecursion), for nesting the pre-check
      // above does not count: said in ours.
      diag.error(path, line, "the YAML nests too deep here for the parser (a tour needs 5 levels); flatten it");
      return std::nullopt;
    }
    std::ifstream in(path);
    int lines = 0, last_content = 0;
    for (std::string l; std::getline(in, l);) {
      ++lines;
      if (l.find_first_not_of(" \t\r") != std::string::npos) last_content = lines;
    }
    if (line > last_content) line = last_content;
    diag.error(path, line, "not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    // Not expected (every value is checked before it is converted); still one message with
    // the line, in words rather than yaml-cpp's ("bad conversion", "bad file").
    diag.error(path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
               "cannot read the tour here: a value is not of the kind its key takes (yaml-cpp: " + quoteUserText(e.msg) +
                   "); see tours/README.md for the keys");
  }
  return std::nullopt;
}

}  // namespace tourgen
