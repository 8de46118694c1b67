#pragma once
// Options every command that loads a model shares (--up, --units), and the load
// itself with its one-line error.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "tourgen/scene/load.h"

namespace tourgen::cli {

struct ModelArgs {
  std::string up = "auto";
  double units = 1.0;
};

void addModelOptions(CLI::App* cmd, ModelArgs& args);
LoadOptions toLoadOptions(const ModelArgs& args);

/// Loads `path`; on bad input prints the one error to stderr and returns nullopt.
/// Warnings stay in `diag` for the caller to report.
std::optional<Scene> loadModel(const std::string& path, const ModelArgs& args, Diagnostics& diag);

/// Prints the first error of `diag` (or `fallback`) to stderr.
void printError(const Diagnostics& diag, const std::string& fallback);

}  // namespace tourgen::cli
