#pragma once
// Layout files (DESIGN.md output contract): occupancy grids in the ROS map_server
// convention and layout.json / obstacles.json.
#include <string>

#include "tourgen/layout/layout.h"

namespace tourgen {

/// PGM (P5): 0 = blocked, 254 = free, row 0 at the top (largest v). False on I/O error.
bool writePgm(const OccupancyGrid& grid, const std::string& path);

/// map_server YAML: image (file name, relative), resolution, origin of the lower-left
/// pixel [u, v, yaw = 0], negate 0, occupied_thresh 0.65, free_thresh 0.196.
bool writeMapYaml(const OccupancyGrid& grid, const std::string& image_name, const std::string& path);

/// layout.json: frame, origin, cell size, width, height, floor, bands, free-space
/// components, blocked counts, polygon counts, stage times.
bool writeLayoutJson(const Layout& layout, const std::string& model, const std::string& path);

/// obstacles.json: the simplified obstacle polygons of both layouts [m].
bool writeObstaclesJson(const Layout& layout, const std::string& path);

/// All of the above into the folder `dir`: walk.pgm/.yaml, sight.pgm/.yaml, layout.json,
/// obstacles.json. False when any of them cannot be written.
bool writeLayoutFiles(const Layout& layout, const std::string& model, const std::string& dir);

}  // namespace tourgen
