// tourgen slice MODEL: the walk and sight layouts, their files and the map picture
// (tourgen/pipeline/slice_model.h).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/pipeline/slice_model.h"

namespace fs = std::filesystem;

namespace tourgen::cli {
namespace {

struct SliceOptions {
  std::string model;
  ModelArgs model_args;
  std::string floor = "auto";
  std::string walk_band = "0.1:2.0";
  std::string sight_band = "1.25:1.75";
  double cell_m = 0.1;
  std::string out;
};

bool parseBand(const std::string& text, const char* option, Band& band, Diagnostics& diag) {
  const std::size_t colon = text.find(':');
  char* end = nullptr;
  bool ok = colon != std::string::npos;
  if (ok) {
    const std::string lo = text.substr(0, colon), hi = text.substr(colon + 1);
    band.lo_m = std::strtod(lo.c_str(), &end);
    ok = !lo.empty() && *end == '\0';
    band.hi_m = std::strtod(hi.c_str(), &end);
    ok = ok && !hi.empty() && *end == '\0';
  }
  if (!ok) {
    diag.error("", 0, std::string(option) + " must be LO:HI in metres above the floor, e.g. 0.1:2.0 (got " +
                          quoteUserText(text) + ")");
    return false;
  }
  return true;
}

bool parseFloor(const std::string& text, std::optional<double>& floor, Diagnostics& diag) {
  if (text == "auto") return true;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    diag.error("", 0, "--floor must be a height in metres or auto (got " + quoteUserText(text) + ")");
    return false;
  }
  floor = v;
  return true;
}

int runSlice(const SliceOptions& o) {
  Diagnostics diag;
  LayoutOptions lo;
  lo.cell_m = o.cell_m;
  if (!parseFloor(o.floor, lo.floor_y_m, diag) || !parseBand(o.walk_band, "--walk-band", lo.walk, diag) ||
      !parseBand(o.sight_band, "--sight-band", lo.sight, diag)) {
    printError(diag, "bad option");
    return kExitBadInput;
  }
  const std::string out = o.out.empty() ? "output/" + fs::path(o.model).stem().string() : o.out;
  SlicedModel sliced;
  if (const int status = exitStatusOf(sliceModel(o.model, toLoadOptions(o.model_args), lo, out, sliced, diag), diag))
    return status;
  const std::optional<Layout>& layout = sliced.layout;
  const double load_s = sliced.load_s;
  const OccupancyGrid& g = layout->walk_grid;
  const double cells = static_cast<double>(g.width) * g.height;
  std::printf("%s -> %s/\n", o.model.c_str(), out.c_str());
  if (layout->floor_auto)
    std::printf("  floor        y = %.3f m (auto: %.0f m2 facing up there)\n", layout->floor_y_m, layout->floor_area_m2);
  else
    std::printf("  floor        y = %.3f m (given)\n", layout->floor_y_m);
  std::printf("  grid         %d x %d cells of %.3f m, origin (%.2f, %.2f) m\n", g.width, g.height, g.cell_m,
              g.origin_u_m, g.origin_v_m);
  std::printf("  walk band    floor + %.2f .. %.2f m: %zu cells blocked (%.1f %%), %zu polygons\n", lo.walk.lo_m,
              lo.walk.hi_m, layout->walk_grid.blockedCount(), 100.0 * layout->walk_grid.blockedCount() / cells,
              layout->walk_polygons.size());
  std::printf("  sight band   floor + %.2f .. %.2f m: %zu cells blocked (%.1f %%), %zu polygons\n", lo.sight.lo_m,
              lo.sight.hi_m, layout->sight_grid.blockedCount(), 100.0 * layout->sight_grid.blockedCount() / cells,
              layout->sight_polygons.size());
  const auto& comps = layout->walk_free.components;
  std::printf("  free space   %zu walkable component%s", comps.size(), comps.size() == 1 ? "" : "s");
  for (std::size_t k = 0; k < comps.size() && k < 4; ++k)
    std::printf("%s #%d %.1f m2 at (%.1f, %.1f)", k ? "," : ":", comps[k].id, comps[k].area_m2,
                g.centreU(comps[k].sample_i), g.centreV(comps[k].sample_j));
  std::printf("%s\n", comps.size() > 4 ? ", ..." : "");
  std::printf("  files        walk.pgm walk.yaml sight.pgm sight.yaml layout.json obstacles.json map.svg map.png\n");
  std::printf("  times        load %.3f s, slice %.3f s, components %.3f s, polygons %.3f s\n", load_s,
              layout->slice_s, layout->components_s, layout->polygons_s);
  for (const Diagnostic& d : diag.warnings()) std::printf("  %s\n", formatDiagnostic(d).c_str());
  return kExitOk;
}

}  // namespace

Run addSliceCommand(CLI::App& app) {
  auto opts = std::make_shared<SliceOptions>();
  CLI::App* cmd = app.add_subcommand("slice", "Slice a model into 2D walk and sight layouts and draw the map");
  cmd->add_option("MODEL", opts->model, "Model file")->required();
  addModelOptions(cmd, opts->model_args);
  cmd->add_option("--floor", opts->floor, "Floor height in world metres, or auto")->default_val("auto");
  cmd->add_option("--walk-band", opts->walk_band, "LO:HI above the floor [m] that stops the guide")
      ->default_val("0.1:2.0");
  cmd->add_option("--sight-band", opts->sight_band, "LO:HI above the floor [m] that blocks a line of sight")
      ->default_val("1.25:1.75");
  cmd->add_option("--cell", opts->cell_m, "Grid cell size [m]")->check(finiteIn(-1e300, 1e300))->default_val(0.1);  // the layout says what is wrong with a finite one
  cmd->add_option("--out", opts->out, "Output folder (default output/<model name>)");
  cmd->footer(
      "Writes walk.pgm/.yaml and sight.pgm/.yaml (ROS map_server maps: 0 blocked, 254 free),\n"
      "layout.json (frame, floor, bands, free-space components), obstacles.json (polygons)\n"
      "and map.svg + map.png. The folder is replaced only when everything is written.\n\n"
      "Examples:\n"
      "  tourgen slice models/factory.wrl\n"
      "  tourgen slice models/factory.wrl --cell 0.05 --out output/factory-fine\n"
      "  tourgen slice hall.ifc --floor 0 --walk-band 0.05:1.9 --sight-band 1.2:1.8\n"
      "  tourgen slice plant.stl --up z --units 0.001                 # a Z-up STL in millimetres");
  return [opts] { return runSlice(*opts); };
}

}  // namespace tourgen::cli
