#pragma once
// The map picture (map.svg + map.png): obstacles of the walk and sight layouts in two
// shades, a metre grid, axis labels, a scale bar and object names at their footprints.
// One drawing routine (cairo) serves both files.
#include <array>
#include <string>
#include <utility>

#include "tourgen/layout/layout.h"

namespace tourgen {

struct MapStopMarker {
  double u_m, v_m;
  std::string label;
  int number;  ///< 1-based; 0 = the start
};

/// An obstacle that appears during the tour (online.edits): drawn as an orange crate with
/// its label ("forklift from 40.0 s").
struct MapBox {
  double u0_m, v0_m, u1_m, v1_m;
  std::string label;
};

/// A mover's path (world.movers): its lane, the path widened by its footprint's half width,
/// shaded translucent blue (the area it sweeps), its centre line dashed, its label at the start.
struct MapLane {
  std::vector<MapPoint> path;  ///< closed when the mover loops (the first point again at the end)
  double half_width_m = 0.5;
  std::string label;
};

/// Where the guide waited for a mover: a pause mark with "waited 2.7 s for AGV_1".
struct MapWait {
  double u_m, v_m;
  std::string label;
};

struct MapPicture {
  std::string title;             ///< first line above the map
  double max_size_px = 1600;     ///< the longer side of the map area [px]
  double min_label_area_m2 = 1.0;  ///< objects with a smaller footprint get no label
  std::vector<MapPoint> guide_path;    ///< drawn as a line, when given
  std::vector<MapStopMarker> stops;    ///< numbered circles with labels
  std::vector<MapPoint> camera_path;   ///< drawn as a thin line, when given (green)
  /// The camera's height above the floor at each point of camera_path [m]: none, or one per
  /// point [Limit: finite]. When they are not all equal (mapShowsHeights) the camera's path
  /// is coloured by height (mapHeightColour) and a legend below the map gives the metres
  /// of the ramp's ends; otherwise the path is green as without them.
  std::vector<double> camera_heights_m;
  /// The camera's path as planned, when on-line commands changed it (camera_path is then
  /// the executed one): drawn dashed, in blue (grey when the path is coloured by height),
  /// under it — the paper's Figures 6 and 7.
  std::vector<MapPoint> planned_camera_path;
  std::vector<std::pair<MapPoint, MapPoint>> sight_lines;  ///< camera -> guide, every few seconds
  std::vector<MapBox> boxes;  ///< obstacles that appear, under the paths
  std::vector<MapLane> lanes;  ///< movers' lanes, under the paths
  std::vector<MapWait> waits;  ///< the guide's waits, over the paths
};

/// True when the picture colours the camera's path by height: camera_heights_m holds one
/// finite height per point of camera_path and not all of them are equal.
bool mapShowsHeights(const MapPicture& picture);
/// The height ramp at f in [0, 1] (clamped) as RGB in [0, 1]: blue at the path's lowest
/// height (f = 0), violet at the middle, orange at its highest (f = 1), linear between
/// them (the guide's path is red, the lines of sight green).
std::array<double, 3> mapHeightColour(double f);
/// The legend's labels of the ramp's ends, the camera path's lowest and highest heights to
/// the centimetre ("1.3 m", "4.1 m"); empty strings when !mapShowsHeights(picture).
std::pair<std::string, std::string> mapHeightLegendLabels(const MapPicture& picture);

/// Where the map lies in its picture: pixel (x, y) = (left + (u - u0) scale, top + (v_top - v) scale),
/// map frame (u, v) [m]; the picture is width x height pixels.
struct MapView {
  double scale_px_per_m = 1, left_px = 0, top_px = 0, u0_m = 0, v_top_m = 0, width_px = 0, height_px = 0;
};
MapView mapViewOf(const Layout& layout, const MapPicture& picture);

/// The SVG picture as text (tourgen serve's map). False with a reason in `why` (an
/// internal error for camera_heights_m out of its limits).
bool mapSvg(const Layout& layout, const MapPicture& picture, std::string& svg, std::string& why);

/// A tile of a large map: a part of it drawn at a scale where labels, paths and lines of
/// sight read (map_tiles/<name>.png), named like a street map's squares: column letter,
/// row number from the top ("B3").
struct MapTile {
  std::string name;
  double u0_m = 0, v0_m = 0, u1_m = 0, v1_m = 0;  ///< the part of the map it shows
};
/// Maps whose overview is coarser than this are tiled [px per m] (a 160 m hall is not; a
/// 700 m plant is, at 2.3 px/m).
constexpr double kMapTilesBelowPxPerM = 4;
constexpr double kMapTilePxPerM = 8;     ///< a tile's scale, at most
constexpr double kMapTileSideM = 200;    ///< a tile's side, at most, up to ...
constexpr int kMaxMapTilesPerSide = 8;   ///< ... this many along a side (larger tiles then)

/// The tiles of the map that the tour's paths or stops touch; none when the overview reads
/// at its own scale.
std::vector<MapTile> mapTilesOf(const Layout& layout, const MapPicture& picture);

/// Writes both pictures, and with `tiles_dir` (a folder to make) the tiles of a large map
/// along the route as PNGs there, outlined and named on the overview (listed in `tiles`).
/// False with a reason in `why` on failure (an internal error, writing nothing, for
/// camera_heights_m out of its limits).
bool writeMapPictures(const Layout& layout, const MapPicture& picture, const std::string& svg_path,
                      const std::string& png_path, std::string& why, const std::string& tiles_dir = "",
                      std::vector<MapTile>* tiles = nullptr);

}  // namespace tourgen
