// Map pictures with cairo: the blocked cells of each shade are traced into outline
// polygons (layout's traceBlockedRegions) and filled even-odd, so the SVG holds a few
// paths instead of one rectangle per cell.
#include "tourgen/export/map_image.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <unordered_map>

#include "tourgen/base/safe_write.h"
#include "tourgen/base/threads.h"

namespace tourgen {

bool mapShowsHeights(const MapPicture& pic) {
  const std::vector<double>& h = pic.camera_heights_m;
  if (h.size() != pic.camera_path.size() || h.size() < 2) return false;
  bool varies = false;
  for (const double x : h) {
    if (!std::isfinite(x)) return false;
    varies |= x != h.front();
  }
  return varies;
}

namespace {
/// The ramp's stops: blue, violet, orange (not the guide's red, not the lines' green).
constexpr std::array<double, 3> kRampStops[3] = {{0.10, 0.35, 0.95}, {0.60, 0.25, 0.75}, {0.98, 0.55, 0.05}};
}  // namespace

std::array<double, 3> mapHeightColour(double f) {
  f = std::clamp(f, 0.0, 1.0);
  const int s = f < 0.5 ? 0 : 1;  // linear between neighbouring stops, as cairo's gradient
  const double g = 2 * f - s;
  const std::array<double, 3>&a = kRampStops[s], &b = kRampStops[s + 1];
  return {a[0] + g * (b[0] - a[0]), a[1] + g * (b[1] - a[1]), a[2] + g * (b[2] - a[2])};
}

namespace {

/// The camera path's lowest and highest heights [m] (precondition: mapShowsHeights).
std::pair<double, double> heightRange(const MapPicture& pic) {
  const auto [lo, hi] = std::minmax_element(pic.camera_heights_m.begin(), pic.camera_heights_m.end());
  return {*lo, *hi};
}

/// The picture's extra height for the height legend's row below the others [px].
double heightLegendPx(const MapPicture& pic) { return mapShowsHeights(pic) ? 20 : 0; }

/// "" when camera_heights_m is within its limits (MapPicture), else the internal error.
std::string heightsError(const MapPicture& pic) {
  const std::vector<double>& h = pic.camera_heights_m;
  if (!h.empty() && h.size() != pic.camera_path.size())
    return "internal error: the map has " + std::to_string(h.size()) + " camera heights for " +
           std::to_string(pic.camera_path.size()) + " points of the camera's path";
  for (std::size_t k = 0; k < h.size(); ++k)
    if (!std::isfinite(h[k]))
      return "internal error: the camera's height at point " + std::to_string(k) + " of its path on the map is not a number";
  return "";
}

}  // namespace

std::pair<std::string, std::string> mapHeightLegendLabels(const MapPicture& pic) {
  if (!mapShowsHeights(pic)) return {};
  const auto [lo, hi] = heightRange(pic);
  auto label = [](double h_m) {
    char b[48];
    std::snprintf(b, sizeof b, "%g m", std::round(h_m * 100) / 100 + 0.0);
    return std::string(b);
  };
  return {label(lo), label(hi)};
}

namespace {

struct View {
  double scale_px_per_m;
  double left_px, top_px;
  double u0, v_top;
  double map_w_px, map_h_px;
  bool clip = false;  ///< a tile: clip the drawing to the map's rectangle
  double x(double u) const { return left_px + (u - u0) * scale_px_per_m; }
  double y(double v) const { return top_px + (v_top - v) * scale_px_per_m; }
  double u1() const { return u0 + map_w_px / scale_px_per_m; }
  double v0() const { return v_top - map_h_px / scale_px_per_m; }
};

/// The obstacles in their three shades, traced once for every picture drawn of them.
struct Shades {
  std::vector<MapPolygon> both, walk_only, sight_only;
};

Shades shadesOf(const Layout& L) {
  auto combined = [&](int mode) {
    OccupancyGrid g = L.walk_grid;
    for (std::size_t k = 0; k < g.blocked.size(); ++k) {
      const bool w = L.walk_grid.blocked[k] != 0, s = L.sight_grid.blocked[k] != 0;
      g.blocked[k] = mode == 0 ? (w && s) : mode == 1 ? (w && !s) : (!w && s);
    }
    return traceBlockedRegions(g);
  };
  return {combined(0), combined(1), combined(2)};
}

void fillRegions(cairo_t* cr, const View& view, const std::vector<MapPolygon>& polys, double r, double gr, double b) {
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
  cairo_new_path(cr);
  auto ringPath = [&](const std::vector<MapPoint>& pts) {
    if (pts.empty()) return;
    cairo_move_to(cr, view.x(pts[0].u_m), view.y(pts[0].v_m));
    for (std::size_t k = 1; k < pts.size(); ++k) cairo_line_to(cr, view.x(pts[k].u_m), view.y(pts[k].v_m));
    cairo_close_path(cr);
  };
  const double u0 = view.u0, u1 = view.u1(), v0 = view.v0(), v1 = view.v_top;
  for (const MapPolygon& p : polys) {
    if (view.clip) {  // a tile: only the polygons that reach into it
      double a = 1e300, b2 = -1e300, c = 1e300, d = -1e300;
      for (const MapPoint& q : p.outer) a = std::min(a, q.u_m), b2 = std::max(b2, q.u_m), c = std::min(c, q.v_m), d = std::max(d, q.v_m);
      if (b2 < u0 || a > u1 || d < v0 || c > v1) continue;
    }
    ringPath(p.outer);
    for (const auto& h : p.holes) ringPath(h);
  }
  cairo_set_source_rgb(cr, r, gr, b);
  cairo_fill(cr);
}

double niceStep(double span_m, int wanted_lines) {
  const double raw = span_m / wanted_lines;
  for (double s : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0})
    if (s >= raw) return s;
  return 1000.0;
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, double align_x = 0.0) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - align_x * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

bool autoName(const std::string& name) {  // "Shape#3", "node#12": no label
  return name.empty() || name.find('#') != std::string::npos;
}

/// Tiles: the map's contents stay in its rectangle (on: from now, off: no longer).
void clipToMap(cairo_t* cr, const View& view, bool on) {
  if (!view.clip) return;
  if (!on) return cairo_restore(cr);
  cairo_save(cr);
  cairo_rectangle(cr, view.left_px, view.top_px, view.map_w_px, view.map_h_px);
  cairo_clip(cr);
}

/// Obstacles: both layouts darkest, walk only (under the line of sight) mid, sight only light.
void drawObstacles(cairo_t* cr, const Shades& shades, const View& view) {
  fillRegions(cr, view, shades.both, 0.22, 0.24, 0.28);
  fillRegions(cr, view, shades.walk_only, 0.45, 0.60, 0.80);
  fillRegions(cr, view, shades.sight_only, 0.85, 0.72, 0.55);
}

/// Metre grid: fine lines every metre when they are at least 6 px apart, bold every 10 m.
void drawGrid(cairo_t* cr, const View& view) {
  const double u0 = view.u0, v0 = view.v0();
  const double u1 = view.u1(), v1 = view.v_top;
  auto gridLines = [&](double step_m, double width_px, double grey) {
    cairo_set_line_width(cr, width_px);
    cairo_set_source_rgba(cr, grey, grey, grey, 0.6);
    for (double u = std::ceil(u0 / step_m) * step_m; u <= u1; u += step_m) {
      cairo_move_to(cr, view.x(u), view.y(v0));
      cairo_line_to(cr, view.x(u), view.y(v1));
    }
    for (double v = std::ceil(v0 / step_m) * step_m; v <= v1; v += step_m) {
      cairo_move_to(cr, view.x(u0), view.y(v));
      cairo_line_to(cr, view.x(u1), view.y(v));
    }
    cairo_stroke(cr);
  };
  if (view.scale_px_per_m >= 6) gridLines(1.0, 0.4, 0.75);
  gridLines(10.0, 0.9, 0.55);
}

/// The map's frame, the axes' ticks and numbers, and their names.
void drawFrameAndAxes(cairo_t* cr, const View& view) {
  const double u0 = view.u0, v0 = view.v0();
  const double u1 = view.u1(), v1 = view.v_top;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, view.left_px, view.top_px, view.map_w_px, view.map_h_px);
  cairo_stroke(cr);

  const double tick_m = niceStep(std::max(u1 - u0, v1 - v0), 8);
  cairo_set_source_rgb(cr, 0, 0, 0);
  for (double u = std::ceil(u0 / tick_m) * tick_m; u <= u1; u += tick_m) {
    cairo_move_to(cr, view.x(u), view.top_px + view.map_h_px);
    cairo_line_to(cr, view.x(u), view.top_px + view.map_h_px + 5);
    cairo_stroke(cr);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", u + 0.0 == 0 ? 0.0 : u);  // no "-0"
    text(cr, view.x(u), view.top_px + view.map_h_px + 18, buf, 11, 0.5);
  }
  for (double v = std::ceil(v0 / tick_m) * tick_m; v <= v1; v += tick_m) {
    cairo_move_to(cr, view.left_px - 5, view.y(v));
    cairo_line_to(cr, view.left_px, view.y(v));
    cairo_stroke(cr);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v + 0.0 == 0 ? 0.0 : v);
    text(cr, view.left_px - 8, view.y(v) + 4, buf, 11, 1.0);
  }
  text(cr, view.left_px + view.map_w_px / 2, view.top_px + view.map_h_px + 36, "u = world x  [m]", 12, 0.5);
  cairo_save(cr);
  cairo_translate(cr, 16, view.top_px + view.map_h_px / 2);
  cairo_rotate(cr, -M_PI / 2);
  text(cr, 0, 0, "v = world -z  [m]", 12, 0.5);
  cairo_restore(cr);
}

/// Object names at their footprints (largest first; no overlapping labels): the named
/// objects of at least min_label_area_m2 and at most a quarter of the map's area.
void drawObjectLabels(cairo_t* cr, const Layout& L, const MapPicture& pic, const View& view) {
  const double u0 = view.u0, v0 = view.v0();
  const double u1 = view.u1(), v1 = view.v_top;
  std::vector<const ObjectFootprint*> fps;
  const double map_area = (u1 - u0) * (v1 - v0);
  for (const ObjectFootprint& f : L.footprints) {
    const double area = (f.max_u_m - f.min_u_m) * (f.max_v_m - f.min_v_m);
    if (autoName(f.name) || area < pic.min_label_area_m2 || area > 0.25 * map_area) continue;
    const double cu = 0.5 * (f.min_u_m + f.max_u_m), cv = 0.5 * (f.min_v_m + f.max_v_m);
    if (view.clip && (cu < u0 || cu > u1 || cv < v0 || cv > v1)) continue;
    fps.push_back(&f);
  }
  std::stable_sort(fps.begin(), fps.end(), [](const ObjectFootprint* a, const ObjectFootprint* b) {
    return (a->max_u_m - a->min_u_m) * (a->max_v_m - a->min_v_m) > (b->max_u_m - b->min_u_m) * (b->max_v_m - b->min_v_m);
  });
  struct Box {
    double x0, y0, x1, y1;
  };
  // Placed labels by 64 px square of the picture, so each new one is checked against its
  // neighbours only (a plant has thousands of labels).
  std::vector<Box> placed;
  std::unordered_map<long long, std::vector<int>> near;
  auto squares = [](const Box& b, auto each) {
    for (long long y = static_cast<long long>(std::floor(b.y0 / 64)); y <= static_cast<long long>(std::floor(b.y1 / 64)); ++y)
      for (long long x = static_cast<long long>(std::floor(b.x0 / 64)); x <= static_cast<long long>(std::floor(b.x1 / 64)); ++x)
        each(y * 1000003 + x);
  };
  cairo_set_font_size(cr, 10);
  for (const ObjectFootprint* f : fps) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, f->name.c_str(), &e);
    const double cx = view.x(0.5 * (f->min_u_m + f->max_u_m)), cy = view.y(0.5 * (f->min_v_m + f->max_v_m));
    Box b{cx - e.x_advance / 2 - 2, cy - 9, cx + e.x_advance / 2 + 2, cy + 4};
    bool overlaps = false;
    squares(b, [&](long long key) {
      const auto it = near.find(key);
      if (it == near.end()) return;
      for (int k : it->second) {
        const Box& p = placed[static_cast<std::size_t>(k)];
        overlaps |= !(b.x1 < p.x0 || b.x0 > p.x1 || b.y1 < p.y0 || b.y0 > p.y1);
      }
    });
    if (overlaps) continue;
    squares(b, [&](long long key) { near[key].push_back(static_cast<int>(placed.size())); });
    placed.push_back(b);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.75);
    cairo_rectangle(cr, b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, cx, cy, f->name, 10, 0.5);
  }
}

/// Obstacles that appear during the tour: orange, hatched, with their time.
void drawBoxes(cairo_t* cr, const std::vector<MapBox>& boxes, const View& view) {
  for (const MapBox& b : boxes) {
    const double x0 = view.x(std::min(b.u0_m, b.u1_m)), x1 = view.x(std::max(b.u0_m, b.u1_m));
    const double ya = view.y(b.v0_m), yb = view.y(b.v1_m), y0 = std::min(ya, yb), y1 = std::max(ya, yb);
    cairo_new_path(cr);
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_set_source_rgba(cr, 0.95, 0.55, 0.1, 0.55);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.75, 0.35, 0.0);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
    cairo_save(cr);
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_clip(cr);
    cairo_set_line_width(cr, 0.8);
    for (double d = -(y1 - y0); d < x1 - x0; d += 6) {
      cairo_move_to(cr, x0 + d, y1);
      cairo_line_to(cr, x0 + d + (y1 - y0), y0);
    }
    cairo_stroke(cr);
    cairo_restore(cr);
    cairo_set_source_rgb(cr, 0.55, 0.25, 0.0);
    text(cr, x0, y0 - 4, b.label, 11);
  }
}

/// Movers' lanes: the swept band translucent blue, the centre line dashed, the label.
void drawLanes(cairo_t* cr, const std::vector<MapLane>& lanes, const View& view) {
  for (const MapLane& l : lanes) {
    if (l.path.size() < 2) continue;
    cairo_save(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_new_path(cr);
    cairo_move_to(cr, view.x(l.path[0].u_m), view.y(l.path[0].v_m));
    for (std::size_t k = 1; k < l.path.size(); ++k) cairo_line_to(cr, view.x(l.path[k].u_m), view.y(l.path[k].v_m));
    cairo_set_source_rgba(cr, 0.15, 0.45, 0.85, 0.22);
    cairo_set_line_width(cr, 2 * l.half_width_m * view.scale_px_per_m);
    cairo_stroke_preserve(cr);
    const double dash[2] = {6, 4};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgb(cr, 0.1, 0.35, 0.75);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
    cairo_restore(cr);
    cairo_set_source_rgb(cr, 0.1, 0.3, 0.65);
    text(cr, view.x(l.path[0].u_m) + 4, view.y(l.path[0].v_m) - 4, l.label, 11);
  }
}

/// The guide's waits: a pause mark (two bars in a white disk) and its text.
void drawWaits(cairo_t* cr, const std::vector<MapWait>& waits, const View& view) {
  for (const MapWait& w : waits) {
    const double x = view.x(w.u_m), y = view.y(w.v_m);
    cairo_new_path(cr);
    cairo_arc(cr, x, y, 7, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.1, 0.3, 0.65);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
    cairo_rectangle(cr, x - 3.5, y - 4, 2.5, 8);
    cairo_rectangle(cr, x + 1, y - 4, 2.5, 8);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.05, 0.2, 0.5);
    text(cr, x + 10, y + 4, w.label, 11);
  }
}

/// A path as a line of colour (r, g, b) and `width_px`; nothing for fewer than two points.
void polyline(cairo_t* cr, const View& view, const std::vector<MapPoint>& pts, double r, double g, double b,
              double width_px) {
  if (pts.size() < 2) return;
  cairo_set_source_rgba(cr, r, g, b, 0.9);
  cairo_set_line_width(cr, width_px);
  cairo_move_to(cr, view.x(pts[0].u_m), view.y(pts[0].v_m));
  for (std::size_t k = 1; k < pts.size(); ++k) cairo_line_to(cr, view.x(pts[k].u_m), view.y(pts[k].v_m));
  cairo_stroke(cr);
}

/// The camera's path coloured by height (mapHeightColour of each segment's mean height
/// between the path's lowest and highest): runs of segments of one shade (the ramp in 64
/// shades) as one line each, so the SVG holds a few lines, not one per step.
void heightPath(cairo_t* cr, const View& view, const MapPicture& pic) {
  const std::vector<MapPoint>& pts = pic.camera_path;
  const std::vector<double>& h = pic.camera_heights_m;
  const std::pair<double, double> range = heightRange(pic);
  const double lo = range.first, hi = range.second;  // not a structured binding: lambdas capture these
  constexpr int kShades = 64;
  auto shade = [&](std::size_t k) {  // of the segment k -> k + 1
    return static_cast<int>(std::lround((0.5 * (h[k] + h[k + 1]) - lo) / (hi - lo) * kShades));
  };
  cairo_set_line_width(cr, 1.8);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t a = 0; a + 1 < pts.size();) {
    const int q = shade(a);
    std::size_t b = a + 1;  // the run's last point
    while (b + 1 < pts.size() && shade(b) == q) ++b;
    const std::array<double, 3> c = mapHeightColour(static_cast<double>(q) / kShades);
    cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.95);
    cairo_move_to(cr, view.x(pts[a].u_m), view.y(pts[a].v_m));
    for (std::size_t k = a + 1; k <= b; ++k) cairo_line_to(cr, view.x(pts[k].u_m), view.y(pts[k].v_m));
    cairo_stroke(cr);
    a = b;
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
}

/// The height legend, at baseline y from x: "camera height", the lowest height, the ramp,
/// the highest.
void drawHeightLegend(cairo_t* cr, const MapPicture& pic, double x, double y) {
  const auto [lo_label, hi_label] = mapHeightLegendLabels(pic);
  cairo_set_source_rgb(cr, 0, 0, 0);
  const char* what = "camera height";
  text(cr, x, y, what, 11);
  cairo_text_extents_t e;
  cairo_text_extents(cr, what, &e);
  x += e.x_advance + 10;
  text(cr, x, y, lo_label, 11);
  cairo_text_extents(cr, lo_label.c_str(), &e);
  x += e.x_advance + 6;
  const double ramp_px = 120;
  cairo_pattern_t* ramp = cairo_pattern_create_linear(x, 0, x + ramp_px, 0);
  for (int k = 0; k < 3; ++k)
    cairo_pattern_add_color_stop_rgb(ramp, 0.5 * k, kRampStops[k][0], kRampStops[k][1], kRampStops[k][2]);
  cairo_rectangle(cr, x, y - 10, ramp_px, 12);
  cairo_set_source(cr, ramp);
  cairo_fill(cr);
  cairo_pattern_destroy(ramp);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, x + ramp_px + 6, y, hi_label, 11);
}

/// The camera's lines of sight and paths (the planned one dashed, under the executed one;
/// like the paper's Figure 3), then the guide's path.
void drawPaths(cairo_t* cr, const MapPicture& pic, const View& view) {
  cairo_set_line_width(cr, 0.8);
  cairo_set_source_rgba(cr, 0.1, 0.55, 0.2, 0.8);
  for (const auto& [a, b] : pic.sight_lines) {
    cairo_move_to(cr, view.x(a.u_m), view.y(a.v_m));
    cairo_line_to(cr, view.x(b.u_m), view.y(b.v_m));
  }
  cairo_stroke(cr);
  if (pic.planned_camera_path.size() >= 2) {
    const double dash[2] = {6, 4};
    cairo_set_dash(cr, dash, 2, 0);
    if (mapShowsHeights(pic))  // grey: blue is the ramp's low end
      polyline(cr, view, pic.planned_camera_path, 0.35, 0.35, 0.35, 1.4);
    else
      polyline(cr, view, pic.planned_camera_path, 0.15, 0.3, 0.85, 1.4);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (mapShowsHeights(pic))
    heightPath(cr, view, pic);
  else
    polyline(cr, view, pic.camera_path, 0.05, 0.45, 0.15, 1.4);
  polyline(cr, view, pic.guide_path, 0.85, 0.1, 0.1, 2.0);
}

/// The stops: numbered circles (the start green, "S"), with their labels beside them.
void drawStops(cairo_t* cr, const std::vector<MapStopMarker>& stops, const View& view) {
  for (const MapStopMarker& m : stops) {
    const double x = view.x(m.u_m), y = view.y(m.v_m);
    cairo_new_path(cr);  // show_text leaves a current point that cairo_arc would join
    cairo_arc(cr, x, y, 9, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, m.number == 0 ? 0.1 : 0.85, m.number == 0 ? 0.55 : 0.1, 0.1);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
    const std::string num = m.number == 0 ? "S" : std::to_string(m.number);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    text(cr, x, y + 4, num, 11, 0.5);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    if (!m.label.empty()) {
      cairo_set_font_size(cr, 12);
      cairo_text_extents_t e;
      cairo_text_extents(cr, m.label.c_str(), &e);
      cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
      cairo_rectangle(cr, x + 12, y - 20, e.x_advance + 6, 16);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.55, 0.05, 0.05);
      text(cr, x + 15, y - 8, m.label, 12);
    }
  }
}

/// The tiles of a large map, outlined and named on the overview.
void drawTileOutlines(cairo_t* cr, const std::vector<MapTile>& tiles, const View& view) {
  if (tiles.empty()) return;
  const double dash[2] = {8, 5};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1.2);
  cairo_set_source_rgba(cr, 0.35, 0.1, 0.6, 0.9);
  for (const MapTile& t : tiles) {
    cairo_rectangle(cr, view.x(t.u0_m), view.y(t.v1_m), (t.u1_m - t.u0_m) * view.scale_px_per_m,
                    (t.v1_m - t.v0_m) * view.scale_px_per_m);
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  for (const MapTile& t : tiles) {
    cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    cairo_rectangle(cr, view.x(t.u0_m) + 3, view.y(t.v1_m) + 3, 30, 17);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.35, 0.1, 0.6);
    text(cr, view.x(t.u0_m) + 6, view.y(t.v1_m) + 16, t.name, 13);
  }
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
}

/// The title above the map, the legend of the shades and the scale bar below it.
void drawTitleLegendAndScale(cairo_t* cr, const MapPicture& pic, const View& view, double width_px, double height_px) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, view.left_px, 22, pic.title, 14);
  struct Swatch {
    double r, g, b;
    const char* what;
  } swatches[] = {{0.22, 0.24, 0.28, "blocks walking and sight"},
                  {0.45, 0.60, 0.80, "blocks walking only"},
                  {0.85, 0.72, 0.55, "blocks sight only"}};
  double lx = view.left_px;
  const double ly = height_px - 18 - heightLegendPx(pic);  // the height legend's row below
  for (const Swatch& s : swatches) {
    cairo_set_source_rgb(cr, s.r, s.g, s.b);
    cairo_rectangle(cr, lx, ly - 10, 14, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 18, ly, s.what, 11);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.what, &e);
    lx += 18 + e.x_advance + 20;
  }
  const double bar_m = niceStep(view.u1() - view.u0, 5);
  const double bx1 = width_px - 20, bx0 = bx1 - bar_m * view.scale_px_per_m;
  cairo_set_line_width(cr, 3);
  cairo_move_to(cr, bx0, ly - 4);
  cairo_line_to(cr, bx1, ly - 4);
  cairo_stroke(cr);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", bar_m);
  text(cr, 0.5 * (bx0 + bx1), ly - 9, buf, 11, 0.5);
  if (mapShowsHeights(pic)) drawHeightLegend(cr, pic, view.left_px, height_px - 16);
}

/// Draws the map of view's region (the whole layout, or a tile of it) with what `pic` shows;
/// `tiles` (the overview of a tiled map) are outlined and named. The layers, bottom up:
/// obstacles and grid, frame and axes, object names, appearing obstacles, paths, stops,
/// tiles, then title, legend and scale bar.
void draw(cairo_t* cr, const Layout& L, const Shades& shades, const MapPicture& pic, const View& view, double width_px,
          double height_px, const std::vector<MapTile>& tiles) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  clipToMap(cr, view, true);
  drawObstacles(cr, shades, view);
  drawGrid(cr, view);
  clipToMap(cr, view, false);
  drawFrameAndAxes(cr, view);
  clipToMap(cr, view, true);
  drawObjectLabels(cr, L, pic, view);
  drawBoxes(cr, pic.boxes, view);
  drawLanes(cr, pic.lanes, view);
  drawPaths(cr, pic, view);
  drawStops(cr, pic.stops, view);
  drawWaits(cr, pic.waits, view);
  drawTileOutlines(cr, tiles, view);
  clipToMap(cr, view, false);
  drawTitleLegendAndScale(cr, pic, view, width_px, height_px);
}

}  // namespace

namespace {
View viewOf(const Layout& L, const MapPicture& pic, double& width_px, double& height_px) {
  const OccupancyGrid& g = L.walk_grid;
  const double w_m = g.width * g.cell_m, h_m = g.height * g.cell_m;
  View view;
  view.scale_px_per_m = std::clamp(pic.max_size_px / std::max(w_m, h_m), 0.5, 60.0);
  view.left_px = 70, view.top_px = 36;
  view.u0 = g.origin_u_m, view.v_top = g.origin_v_m + h_m;
  view.map_w_px = w_m * view.scale_px_per_m, view.map_h_px = h_m * view.scale_px_per_m;
  width_px = std::ceil(view.left_px + view.map_w_px + 24);
  height_px = std::ceil(view.top_px + view.map_h_px + 80 + heightLegendPx(pic));
  return view;
}

cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

/// Draws the map on an SVG surface, finishes and frees it: the surface's status.
cairo_status_t drawSvg(cairo_surface_t* svg, const Layout& L, const Shades& shades, const MapPicture& pic,
                       const View& view, double width_px, double height_px, const std::vector<MapTile>& tiles) {
  cairo_t* cr = cairo_create(svg);
  draw(cr, L, shades, pic, view, width_px, height_px, tiles);
  cairo_destroy(cr);
  cairo_surface_finish(svg);
  const cairo_status_t status = cairo_surface_status(svg);
  cairo_surface_destroy(svg);
  return status;
}

/// Draws the map as a PNG into `path` (through a unique temporary renamed over it,
/// safe_write.h). False with `why`.
bool drawPng(const std::string& path, const Layout& L, const Shades& shades, const MapPicture& pic, const View& view,
             double width_px, double height_px, const std::vector<MapTile>& tiles, std::string& why) {
  cairo_surface_t* png = cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(width_px), static_cast<int>(height_px));
  cairo_t* cr = cairo_create(png);
  draw(cr, L, shades, pic, view, width_px, height_px, tiles);
  cairo_destroy(cr);
  std::string bytes;
  const cairo_status_t status = cairo_surface_write_to_png_stream(png, appendToString, &bytes);
  cairo_surface_destroy(png);
  if (status != CAIRO_STATUS_SUCCESS) return why = "cannot write " + path + ": " + cairo_status_to_string(status), false;
  return writeFileAtomically(path, bytes, why);
}

/// Column names of tiles: A .. Z, then AA, AB, ...
std::string columnName(int c) {
  std::string s;
  for (++c; c > 0; c = (c - 1) / 26) s.insert(s.begin(), static_cast<char>('A' + (c - 1) % 26));
  return s;
}
}  // namespace

std::vector<MapTile> mapTilesOf(const Layout& L, const MapPicture& pic) {
  double width_px = 0, height_px = 0;
  const View overview = viewOf(L, pic, width_px, height_px);
  if (overview.scale_px_per_m >= kMapTilesBelowPxPerM) return {};
  const OccupancyGrid& g = L.walk_grid;
  const double w_m = g.width * g.cell_m, h_m = g.height * g.cell_m;
  const double side_m = std::max(kMapTileSideM, std::max(w_m, h_m) / kMaxMapTilesPerSide);
  const int cols = std::max(1, static_cast<int>(std::ceil(w_m / side_m - 1e-9)));
  const int rows = std::max(1, static_cast<int>(std::ceil(h_m / side_m - 1e-9)));
  const double tw = w_m / cols, th = h_m / rows;
  std::vector<uint8_t> used(static_cast<std::size_t>(cols) * rows, 0);
  auto mark = [&](double u, double v) {
    const int c = static_cast<int>(std::floor((u - g.origin_u_m) / tw));
    const int r = static_cast<int>(std::floor((g.origin_v_m + h_m - v) / th));  // rows from the top
    if (c >= 0 && c < cols && r >= 0 && r < rows) used[static_cast<std::size_t>(r) * cols + c] = 1;
  };
  // Where the tour goes: the paths (samples a few metres apart at most) and the stops.
  for (const std::vector<MapPoint>* path : {&pic.guide_path, &pic.camera_path, &pic.planned_camera_path})
    for (std::size_t k = 0; k < path->size(); ++k) {
      const MapPoint& a = (*path)[k];
      mark(a.u_m, a.v_m);
      if (k + 1 < path->size()) {  // and between samples, every half tile
        const MapPoint& b = (*path)[k + 1];
        const int n = static_cast<int>(std::ceil(std::hypot(b.u_m - a.u_m, b.v_m - a.v_m) / (0.5 * std::min(tw, th))));
        for (int q = 1; q < n; ++q) mark(a.u_m + (b.u_m - a.u_m) * q / n, a.v_m + (b.v_m - a.v_m) * q / n);
      }
    }
  for (const MapStopMarker& m : pic.stops) mark(m.u_m, m.v_m);
  std::vector<MapTile> tiles;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (!used[static_cast<std::size_t>(r) * cols + c]) continue;
      MapTile t;
      t.name = columnName(c) + std::to_string(r + 1);
      t.u0_m = g.origin_u_m + c * tw, t.u1_m = g.origin_u_m + (c + 1) * tw;
      t.v1_m = g.origin_v_m + h_m - r * th, t.v0_m = g.origin_v_m + h_m - (r + 1) * th;
      tiles.push_back(t);
    }
  return tiles;
}

MapView mapViewOf(const Layout& L, const MapPicture& pic) {
  MapView m;
  const View v = viewOf(L, pic, m.width_px, m.height_px);
  m.scale_px_per_m = v.scale_px_per_m, m.left_px = v.left_px, m.top_px = v.top_px, m.u0_m = v.u0, m.v_top_m = v.v_top;
  return m;
}

bool mapSvg(const Layout& L, const MapPicture& pic, std::string& svg_text, std::string& why) {
  if (const std::string bad = heightsError(pic); !bad.empty()) return why = bad, false;
  double width_px = 0, height_px = 0;
  const View view = viewOf(L, pic, width_px, height_px);
  svg_text.clear();
  const cairo_status_t status = drawSvg(cairo_svg_surface_create_for_stream(appendToString, &svg_text, width_px, height_px),
                                        L, shadesOf(L), pic, view, width_px, height_px, {});
  if (status != CAIRO_STATUS_SUCCESS) return why = std::string("cannot draw the map: ") + cairo_status_to_string(status), false;
  return true;
}

bool writeMapPictures(const Layout& L, const MapPicture& pic, const std::string& svg_path, const std::string& png_path,
                      std::string& why, const std::string& tiles_dir, std::vector<MapTile>* tiles_out) {
  if (const std::string bad = heightsError(pic); !bad.empty()) return why = bad, false;  // before any file
  double width_px = 0, height_px = 0;
  const View view = viewOf(L, pic, width_px, height_px);
  const Shades shades = shadesOf(L);
  const std::vector<MapTile> tiles = tiles_dir.empty() ? std::vector<MapTile>{} : mapTilesOf(L, pic);
  if (tiles_out) *tiles_out = tiles;
  std::string svg_text;
  const cairo_status_t svg_status = drawSvg(cairo_svg_surface_create_for_stream(appendToString, &svg_text, width_px, height_px),
                                            L, shades, pic, view, width_px, height_px, tiles);
  if (svg_status != CAIRO_STATUS_SUCCESS) {
    why = std::string("cannot write ") + svg_path + ": " + cairo_status_to_string(svg_status);
    return false;
  }
  if (!writeFileAtomically(svg_path, svg_text, why)) return false;
  if (!drawPng(png_path, L, shades, pic, view, width_px, height_px, tiles, why)) return false;
  if (tiles.empty()) return true;

  // The tiles along the route, at a scale where the labels, paths and lines of sight read.
  std::error_code ec;
  if (!std::filesystem::create_directory(tiles_dir, ec) || ec) {
    why = "cannot make " + tiles_dir + (ec ? ": " + ec.message() : std::string(": it exists"));
    return false;
  }
  std::vector<std::string> failed(tiles.size());  // why, per tile ("" when written)
  inParts(static_cast<int>(tiles.size()), workerThreads(4), 1, [&](int, int first, int last) {
    for (int k = first; k < last; ++k) {
      const MapTile& t = tiles[static_cast<std::size_t>(k)];
      View tv;
      tv.scale_px_per_m = std::min(kMapTilePxPerM, pic.max_size_px / std::max(t.u1_m - t.u0_m, t.v1_m - t.v0_m));
      tv.left_px = 70, tv.top_px = 36;
      tv.u0 = t.u0_m, tv.v_top = t.v1_m;
      tv.map_w_px = (t.u1_m - t.u0_m) * tv.scale_px_per_m, tv.map_h_px = (t.v1_m - t.v0_m) * tv.scale_px_per_m;
      tv.clip = true;
      MapPicture tp = pic;
      char buf[160];
      std::snprintf(buf, sizeof buf, "tile %s (x %.0f .. %.0f m, z %.0f .. %.0f m) of ", t.name.c_str(), t.u0_m, t.u1_m,
                    -t.v1_m, -t.v0_m);
      tp.title = buf + pic.title;
      std::string tile_why;
      if (!drawPng(tiles_dir + "/" + t.name + ".png", L, shades, tp, tv, std::ceil(tv.left_px + tv.map_w_px + 24),
                   std::ceil(tv.top_px + tv.map_h_px + 80 + heightLegendPx(pic)), {}, tile_why))
        failed[static_cast<std::size_t>(k)] = tile_why.empty() ? "cannot write " + tiles_dir + "/" + t.name + ".png" : tile_why;
    }
  });
  for (const std::string& f : failed)
    if (!f.empty()) return why = f, false;
  return true;
}

}  // namespace tourgen
