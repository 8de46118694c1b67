#include "tourgen/base/json_text.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/export/layout_files.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

namespace tourgen {

bool writePgm(const OccupancyGrid& g, const std::string& path) {
  AtomicFile file;  // a unique temporary renamed over path (safe_write.h)
  std::string why;
  if (!file.open(path, why)) return false;
  std::FILE* f = file.file();
  std::fprintf(f, "P5\n# tourgen occupancy grid, %.4f m cells, origin (%.4f, %.4f) m\n%d %d\n255\n", g.cell_m,
               g.origin_u_m, g.origin_v_m, g.width, g.height);
  std::vector<unsigned char> row(static_cast<std::size_t>(g.width));
  for (int j = g.height - 1; j >= 0; --j) {  // top row first
    for (int i = 0; i < g.width; ++i) row[i] = g.isBlocked(i, j) ? 0 : 254;
    std::fwrite(row.data(), 1, row.size(), f);
  }
  return file.commit(why);  // checks every write
}

bool writeMapYaml(const OccupancyGrid& g, const std::string& image_name, const std::string& path) {
  AtomicFile file;  // a unique temporary renamed over path (safe_write.h)
  std::string why;
  if (!file.open(path, why)) return false;
  std::FILE* f = file.file();
  std::fprintf(f,
               "# ROS map_server map (tourgen); map frame u = world X, v = world -Z\n"
               "image: %s\nresolution: %.6f\norigin: [%.6f, %.6f, 0.0]\nnegate: 0\n"
               "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
               image_name.c_str(), g.cell_m, g.origin_u_m, g.origin_v_m);
  return file.commit(why);  // checks every write
}

namespace {

bool writeJson(const nlohmann::json& j, const std::string& path) {
  std::string why;
  return writeFileAtomically(path, jsonText(j, 1) + "\n", why);
}

nlohmann::json ring(const std::vector<MapPoint>& pts) {
  nlohmann::json a = nlohmann::json::array();
  for (const MapPoint& p : pts) a.push_back({std::round(p.u_m * 1e4) / 1e4, std::round(p.v_m * 1e4) / 1e4});
  return a;
}

nlohmann::json polygons(const std::vector<MapPolygon>& polys) {
  nlohmann::json a = nlohmann::json::array();
  for (const MapPolygon& p : polys) {
    nlohmann::json holes = nlohmann::json::array();
    for (const auto& h : p.holes) holes.push_back(ring(h));
    a.push_back({{"outer", ring(p.outer)}, {"holes", holes}});
  }
  return a;
}

}  // namespace

bool writeLayoutJson(const Layout& L, const std::string& model, const std::string& path) {
  const OccupancyGrid& g = L.walk_grid;
  nlohmann::json j;
  j["model"] = model;
  j["frame"] = "map u = world X, v = world -Z (seen from above); cell (i, j) covers "
               "[origin_u + i*cell, origin_u + (i+1)*cell) x [origin_v + j*cell, ...)";
  j["origin_m"] = {g.origin_u_m, g.origin_v_m};
  j["cell_m"] = g.cell_m;
  j["width"] = g.width;
  j["height"] = g.height;
  j["floor_y_m"] = L.floor_y_m;
  j["floor"] = L.floor_auto ? "auto" : "given";
  if (L.floor_auto) j["floor_area_m2"] = L.floor_area_m2;
  j["walk_band_m"] = {L.walk.lo_m, L.walk.hi_m};
  j["sight_band_m"] = {L.sight.lo_m, L.sight.hi_m};
  j["walk_blocked_cells"] = L.walk_grid.blockedCount();
  j["sight_blocked_cells"] = L.sight_grid.blockedCount();
  j["walk_polygons"] = L.walk_polygons.size();
  j["sight_polygons"] = L.sight_polygons.size();
  nlohmann::json comps = nlohmann::json::array();
  for (const FreeComponent& c : L.walk_free.components)
    comps.push_back({{"id", c.id},
                     {"cells", c.cells},
                     {"area_m2", c.area_m2},
                     {"sample_m", {g.centreU(c.sample_i), g.centreV(c.sample_j)}}});
  j["walk_components"] = comps;
  j["stage_times_s"] = {{"slice", L.slice_s}, {"components", L.components_s}, {"polygons", L.polygons_s}};
  return writeJson(j, path);
}

bool writeObstaclesJson(const Layout& L, const std::string& path) {
  nlohmann::json j;
  j["frame"] = "map u = world X, v = world -Z [m]; outer rings counter-clockwise, holes clockwise";
  j["simplified_within_m"] = 0.5 * L.walk_grid.cell_m;
  j["walk"] = polygons(L.walk_polygons);
  j["sight"] = polygons(L.sight_polygons);
  return writeJson(j, path);
}

bool writeLayoutFiles(const Layout& L, const std::string& model, const std::string& dir) {
  return writePgm(L.walk_grid, dir + "/walk.pgm") && writeMapYaml(L.walk_grid, "walk.pgm", dir + "/walk.yaml") &&
         writePgm(L.sight_grid, dir + "/sight.pgm") && writeMapYaml(L.sight_grid, "sight.pgm", dir + "/sight.yaml") &&
         writeLayoutJson(L, model, dir + "/layout.json") && writeObstaclesJson(L, dir + "/obstacles.json");
}

}  // namespace tourgen
