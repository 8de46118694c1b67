#include "model_args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tourgen::cli {

CLI::Validator finiteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0') return "must be a number (got " + text + ")";
        if (!std::isfinite(v)) return "must be a finite number (got " + text + ")";
        if (v < lo || v > hi)
          return "must be a finite number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) +
                 "] (got " + text + ")";
        return std::string();
      },
      "NUMBER in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

bool givenAtMostOnce(const CLI::Option* pair, const char* yes, const char* no) {
  if (pair->count() <= 1) return true;
  std::fprintf(stderr, "%s / %s: error: give one of them, once\n", yes, no);
  return false;
}

void addModelOptions(CLI::App* cmd, ModelArgs& args) {
  cmd->add_option("--up", args.up, "Up axis of the file: y, z, or auto (the format's convention)")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->default_val("auto");
  cmd->add_option("--units", args.units, "Metres per model unit (0.0254 for inches, 0.01 for cm)")
      ->check(finiteIn(1e-6, 1e6))
      ->default_val(1.0);
}

LoadOptions toLoadOptions(const ModelArgs& a) {
  LoadOptions lo;
  lo.up = a.up == "y" ? UpAxis::Y : a.up == "z" ? UpAxis::Z : UpAxis::Auto;
  lo.metres_per_unit = a.units;
  return lo;
}

void printError(const Diagnostics& diag, const std::string& fallback) {
  const Diagnostic* e = diag.firstError();
  std::fprintf(stderr, "%s\n", e ? formatDiagnostic(*e).c_str() : ("error: " + fallback).c_str());
}

std::optional<Scene> loadModel(const std::string& path, const ModelArgs& args, Diagnostics& diag) {
  std::optional<Scene> scene = loadScene(path, toLoadOptions(args), diag);
  if (!scene) printError(diag, "the model could not be loaded");
  return scene;
}

}  // namespace tourgen::cli
