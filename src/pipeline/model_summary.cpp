// What a model file holds: see model_summary.h.
#include "tourgen/pipeline/model_summary.h"

#include <chrono>

#include "tourgen/base/units.h"

namespace tourgen {
namespace {

nlohmann::json vec(const Vec3f& v) { return {v.x, v.y, v.z}; }

const char* lightType(Light::Type t) {
  switch (t) {
    case Light::Type::Directional: return "directional";
    case Light::Type::Point: return "point";
    case Light::Type::Spot: return "spot";
  }
  return "?";
}

}  // namespace

nlohmann::json modelSummaryJson(const Scene& s, const Diagnostics& diag, double load_s) {
  const Bounds3f b = s.bounds();
  std::size_t textured = 0;
  for (const Material& m : s.materials) textured += !m.texture_file.empty();
  nlohmann::json j;
  j["file"] = s.source_path;
  j["format"] = s.format;
  j["triangles"] = s.triangleCount();
  j["objects"] = s.objects.size();
  j["materials"] = s.materials.size();
  j["textured_materials"] = textured;
  // No triangles (inspect reports such a model): no bounds.
  j["bounds_m"] = b.empty() ? nlohmann::json(nullptr)
                            : nlohmann::json{{"min", vec(b.min)}, {"max", vec(b.max)}, {"size", vec(b.size())}};
  j["viewpoints"] = nlohmann::json::array();
  for (const Viewpoint& vp : s.viewpoints)
    j["viewpoints"].push_back({{"description", vp.description},
                               {"position_m", vec(vp.position)},
                               {"orientation_axis", vec(vp.axis)},
                               {"orientation_angle_rad", vp.angle_rad},
                               {"field_of_view_deg", degrees(vp.field_of_view_rad)}});
  j["lights"] = nlohmann::json::array();
  for (const Light& l : s.lights) {
    nlohmann::json lj = {{"type", lightType(l.type)}, {"color", vec(l.color)},
                         {"intensity", l.intensity}, {"on", l.on}};
    if (l.type != Light::Type::Directional) lj["position_m"] = vec(l.position);
    if (l.type != Light::Type::Point) lj["direction"] = vec(l.direction);
    j["lights"].push_back(lj);
  }
  j["background"] = s.has_background ? vec(s.background_color) : nlohmann::json(nullptr);
  j["skipped_geometry_nodes"] = s.skipped_geometry_nodes;
  {  // the model's own animation (scene/animation.h): what moves, counted
    const AnimationSet& a = s.animation;
    std::size_t moving = 0;
    for (int n : a.object_node) moving += n >= 0;
    j["animation"] = {{"clocks", a.clocks.size()},     {"interpolators", a.curves.size()},
                      {"routes", a.routes.size()},     {"moving_transforms", a.nodes.size()},
                      {"moving_objects", moving}};
  }
  j["warnings"] = nlohmann::json::array();
  for (const Diagnostic& d : diag.warnings())
    j["warnings"].push_back({{"file", d.file}, {"line", d.line}, {"message", d.message}});
  j["load_time_s"] = load_s;
  return j;
}

PipelineStatus inspectModel(const std::string& path, const LoadOptions& options, ModelInspection& result, Diagnostics& diag) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadOptions reported = options;
  reported.allow_empty = true;  // a file of no triangles is reported, with a warning
  result.scene = loadScene(path, reported, diag);
  result.load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.scene) return PipelineStatus::Ok;
  if (!diag.hasErrors()) diag.error("", 0, "the model could not be loaded");
  return PipelineStatus::BadInput;
}

}  // namespace tourgen
