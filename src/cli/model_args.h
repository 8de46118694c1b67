#pragma once
// Options every command that loads a model shares (--up, --units, --asset-root), the
// checks of the command line's numbers, and its one-line error.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "tourgen/base/whole_pair.h"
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

/// --size 640x360, --frames 0:100, --shard 2/8 (base/whole_pair.h).
using tourgen::parseWholePair;

/// For a flag pair "--x,!--no-x": true when it was given at most once; else prints one
/// error naming both (which one would win is not the user's guess to make) and false.
bool givenAtMostOnce(const CLI::Option* pair, const char* yes, const char* no);

/// A CLI check for a folder that exists (--asset-root).
CLI::Validator existingFolder();

/// Adds --up and --units to `cmd`, and --asset-root DIR to the top-level app `cmd` belongs
/// to (once; see addAssetRootOption).
void addModelOptions(CLI::App* cmd, ModelArgs& args);
/// --asset-root DIR on `app`, the top-level app: like --strict it is taken before or after
/// any command's name (the commands fall through to `app`), so every command that loads a
/// model has it (plan, render, run, serve, ... load through their tour). Its value becomes
/// setAssetRoot()'s (tourgen/scene/load.h): the folder a model's references may resolve in
/// instead of the model's own. Not an existing folder: a parse error, exit 2, naming the
/// flag. Adding it twice does nothing.
void addAssetRootOption(CLI::App& app);
/// The options as LoadOptions (asset_root: the --asset-root given, else empty).
LoadOptions toLoadOptions(const ModelArgs& args);

/// Prints the first error of `diag` (or `fallback`) to stderr.
void printError(const Diagnostics& diag, const std::string& fallback);

}  // namespace tourgen::cli
