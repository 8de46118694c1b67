#include "model_args.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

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

namespace {
/// The bytes of `text`, or -1 when it is not a byte count.
double bytesOf(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || !std::isfinite(v) || v < 0 || text[0] == '-' || text[0] == '+') return -1;
  std::string unit(end);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  static const std::pair<const char*, double> kUnits[] = {
      {"", 1.0}, {"B", 1.0}, {"K", 1024.0}, {"M", 1048576.0}, {"G", 1073741824.0}, {"T", 1099511627776.0}};
  for (const auto& [name, k] : kUnits) {
    const std::string n(name);
    if (unit == n || (!n.empty() && n != "B" && (unit == n + "B" || unit == n + "IB"))) return v * k;
  }
  return -1;
}
constexpr double kMinBudget = 64.0 * 1048576.0, kMaxBudget = 1125899906842624.0;
}  // namespace

CLI::Validator byteSize() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const double b = bytesOf(text);
        if (b < 0) return "must be a size such as 4G, 512M or 2GiB (got " + text + ")";
        if (b < kMinBudget || b > kMaxBudget) return "must be between 64M and 1P (got " + text + ")";
        return std::string();
      },
      "SIZE (4G, 512M)");
}

std::uint64_t parseByteSize(const std::string& text) { return static_cast<std::uint64_t>(bytesOf(text)); }


bool givenAtMostOnce(const CLI::Option* pair, const char* yes, const char* no) {
  if (pair->count() <= 1) return true;
  std::fprintf(stderr, "%s / %s: error: give one of them, once\n", yes, no);
  return false;
}

CLI::Validator existingFolder() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::error_code ec;
        if (text.empty()) return "must name a folder (got an empty name)";
        if (!std::filesystem::is_directory(text, ec))
          return "must be an existing folder, the one a model's referenced files (Inline, EXTERNPROTO, textures, "
                 "buffers) may come from (got " + text + (std::filesystem::exists(text, ec) ? ", not a folder)" : ", which does not exist)");
        return std::string();
      },
      "DIR");
}

void addAssetRootOption(CLI::App& app) {
  if (app.get_option_no_throw("--asset-root")) return;
  app.add_option_function<std::string>(
         "--asset-root", [](const std::string& dir) { setAssetRoot(dir); },
         "Folder a model's Inline, EXTERNPROTO, texture, Inventor File and glTF buffer files may come from, "
         "instead of the model's own folder (default); files elsewhere are skipped with a warning")
      ->check(existingFolder());
}

void addModelOptions(CLI::App* cmd, ModelArgs& args) {
  CLI::App* top = cmd;
  while (top->get_parent()) top = top->get_parent();
  addAssetRootOption(*top);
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
  lo.asset_root = assetRoot();
  return lo;
}

void printError(const Diagnostics& diag, const std::string& fallback) {
  const Diagnostic* e = diag.firstError();
  std::fprintf(stderr, "%s\n", e ? formatDiagnostic(*e).c_str() : ("error: " + fallback).c_str());
}

}  // namespace tourgen::cli
