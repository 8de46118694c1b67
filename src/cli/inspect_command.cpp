// tourgen inspect MODEL: what the loader found in a model file (tourgen/pipeline/model_summary.h).
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/units.h"
#include "tourgen/pipeline/model_summary.h"

namespace tourgen::cli {
namespace {

struct InspectOptions {
  std::string model;
  bool json = false;
  ModelArgs model_args;
};

void printAnimation(const AnimationSet& a) {
  if (a.empty()) {
    std::printf("  animations  none\n");
    return;
  }
  std::size_t moving = 0, materials = 0;
  for (int n : a.object_node) moving += n >= 0;
  for (const AnimRoute& r : a.routes) materials += r.field >= AnimField::DiffuseColor && r.field <= AnimField::AmbientIntensity;
  std::printf("  animations  %zu clock%s, %zu interpolator%s, %zu route%s: %zu moving transform%s (%zu object%s), "
              "%zu material route%s\n",
              a.clocks.size(), a.clocks.size() == 1 ? "" : "s", a.curves.size(), a.curves.size() == 1 ? "" : "s",
              a.routes.size(), a.routes.size() == 1 ? "" : "s", a.nodes.size(), a.nodes.size() == 1 ? "" : "s", moving,
              moving == 1 ? "" : "s", materials, materials == 1 ? "" : "s");
}

void printText(const Scene& s, const Diagnostics& diag, double load_s) {
  const Bounds3f b = s.bounds();
  const Vec3f sz = b.size();
  int counts[3] = {0, 0, 0};
  for (const Light& l : s.lights) ++counts[static_cast<int>(l.type)];
  std::printf("%s\n", s.source_path.c_str());
  std::printf("  format      %s\n", s.format.c_str());
  std::printf("  triangles   %zu\n", s.triangleCount());
  std::printf("  objects     %zu\n", s.objects.size());
  std::printf("  materials   %zu\n", s.materials.size());
  if (b.empty()) {  // a model of no triangles (a warning says so)
    std::printf("  bounds      none (no triangles)\n");
  } else {
    std::printf("  bounds      min (%.3f, %.3f, %.3f) m  max (%.3f, %.3f, %.3f) m\n", b.min.x, b.min.y,
                b.min.z, b.max.x, b.max.y, b.max.z);
    std::printf("  size        %.3f x %.3f x %.3f m (x, y up, z)\n", sz.x, sz.y, sz.z);
  }
  std::printf("  viewpoints  %zu\n", s.viewpoints.size());
  for (const Viewpoint& vp : s.viewpoints)
    std::printf("    \"%s\" at (%.2f, %.2f, %.2f) m, field of view %.1f deg\n", vp.description.c_str(),
                vp.position.x, vp.position.y, vp.position.z, degrees(vp.field_of_view_rad));
  std::printf("  lights      %zu (%d directional, %d point, %d spot)\n", s.lights.size(), counts[0],
              counts[1], counts[2]);
  printAnimation(s.animation);
  if (s.has_background)
    std::printf("  background  (%.2f, %.2f, %.2f)\n", s.background_color.x, s.background_color.y,
                s.background_color.z);
  else
    std::printf("  background  none (renderer default)\n");
  std::printf("  load time   %.3f s\n", load_s);
  if (s.skipped_geometry_nodes > 0)
    std::printf("  skipped     %d geometry node%s of unknown types: %s triangles are missing (see the warnings)\n",
                s.skipped_geometry_nodes, s.skipped_geometry_nodes == 1 ? "" : "s",
                s.skipped_geometry_nodes == 1 ? "its" : "their");
  const auto warnings = diag.warnings();
  std::printf("  warnings    %zu\n", warnings.size());
  for (const Diagnostic& d : warnings) std::printf("    %s\n", formatDiagnostic(d).c_str());
}

int runInspect(const InspectOptions& o) {
  Diagnostics diag;
  ModelInspection m;
  if (const int status = exitStatusOf(inspectModel(o.model, toLoadOptions(o.model_args), m, diag), diag)) return status;
  if (o.json)
    std::cout << jsonText(modelSummaryJson(*m.scene, diag, m.load_s), 2) << "\n";
  else
    printText(*m.scene, diag, m.load_s);
  return kExitOk;
}

}  // namespace

Run addInspectCommand(CLI::App& app) {
  auto opts = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand("inspect", "Load a model and report what it holds");
  cmd->add_option("MODEL", opts->model, "Model file (.wrl .wrz .gltf .glb .obj .dae .fbx .stl .ply .3ds .ifc …)")
      ->required();
  cmd->add_flag("--json", opts->json, "Print one JSON object instead of text");
  addModelOptions(cmd, opts->model_args);
  cmd->footer(
      "Reports format, triangle, object and material counts, the world bounding box (Y up, metres),\n"
      "viewpoints, lights, the model's own animation (clocks, interpolators, routes, moving parts)\n"
      "and every warning (what was skipped, how many, why). A model of no\n"
      "triangles (only lines, points, a Background, PROTO declarations) is reported too, with a\n"
      "warning: plan, render and run refuse it.\n\n"
      "Examples:\n"
      "  tourgen inspect models/factory.wrl\n"
      "  tourgen inspect --json models/factory.wrl > factory.json\n"
      "  tourgen inspect --up z --units 0.0254 part.wrl     # a Z-up file in inches\n"
      "  tourgen inspect scan.stl --up y                     # an STL that is Y-up after all");
  return [opts] { return runInspect(*opts); };
}

}  // namespace tourgen::cli
