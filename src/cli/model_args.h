#pragma once
// Options every command that loads a model shares (--up, --units), and the load
// itself with its one-line error.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "tourgen/scene/load.h"

namespace tourgen::cli {

struct ModelArgs {
  std::string up = "auto";
  double units = 1.0;
};

/// A CLI check for numbers: finite (CLI::Range lets nan through: every comparison with it
/// is false) and within [lo, hi].
CLI::Validator finiteIn(double lo, double hi);

/// A CLI check for a byte count: digits (a decimal fraction allowed) with an optional unit
/// K, M, G, T (powers of 1024; "B", "iB" after them accepted), between 64 MiB and 1 PiB.
CLI::Validator byteSize();
/// The bytes of a text byteSize() accepted.
std::uint64_t parseByteSize(const std::string& text);

/// For a flag pair "--x,!--no-x": true when it was given at most once; else prints one
/// error naming both (which one would win is not the user's guess to make) and false.
bool givenAtMostOnce(const CLI::Option* pair, const char* yes, const char* no);

void addModelOptions(CLI::App* cmd, ModelArgs& args);
LoadOptions toLoadOptions(const ModelArgs& args);

/// Loads `path`; on bad input prints the one error to stderr and returns nullopt.
/// Warnings stay in `diag` for the caller to report.
std::optional<Scene> loadModel(const std::string& path, const ModelArgs& args, Diagnostics& diag);

/// Prints the first error of `diag` (or `fallback`) to stderr.
void printError(const Diagnostics& diag, const std::string& fallback);

}  // namespace tourgen::cli
