// A model sliced into its layouts and their files: see slice_model.h.
#include "tourgen/pipeline/slice_model.h"

#include <chrono>
#include <cstdio>

#include "tourgen/base/output_folder.h"
#include "tourgen/export/layout_files.h"
#include "tourgen/export/map_image.h"

namespace tourgen {
namespace {

/// BadInput, with `fallback` as the error when `diag` has none.
PipelineStatus badInput(Diagnostics& diag, const std::string& fallback) {
  if (!diag.hasErrors()) diag.error("", 0, fallback);
  return PipelineStatus::BadInput;
}

}  // namespace

PipelineStatus sliceModel(const std::string& model, const LoadOptions& load, const LayoutOptions& lo, const std::string& out,
                          SlicedModel& result, Diagnostics& diag) {
  if (!checkOutputTarget(out, {model}, diag)) return badInput(diag, "");
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<Scene> scene = loadScene(model, load, diag);
  if (!scene) return badInput(diag, "the model could not be loaded");
  result.load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.layout = buildLayout(*scene, lo, diag);
  if (!result.layout) return badInput(diag, "the model could not be sliced");
  OutputFolder folder;
  if (!folder.begin(out, {model}, diag)) return badInput(diag, "");
  const bool files_ok = writeLayoutFiles(*result.layout, model, folder.path());
  std::string why;
  MapPicture pic;
  char title[256];
  std::snprintf(title, sizeof title, "%s: walk band floor + %.2f-%.2f m, sight band floor + %.2f-%.2f m, %.2f m cells",
                model.c_str(), lo.walk.lo_m, lo.walk.hi_m, lo.sight.lo_m, lo.sight.hi_m, lo.cell_m);
  pic.title = title;
  if (!files_ok || !writeMapPictures(*result.layout, pic, folder.file("map.svg"), folder.file("map.png"), why)) {
    diag.error(out, 0, "cannot write the layout files" + (why.empty() ? std::string() : " (" + why + ")") +
                           "; is the disk full or the folder read-only?");
    return PipelineStatus::BadInput;
  }
  if (!folder.commit(diag)) return badInput(diag, "");
  return PipelineStatus::Ok;
}

}  // namespace tourgen
