// tourgen: guided tours of 3D factory models. See README.md and tourgen --help.
#include <csignal>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "model_args.h"
#include "tourgen/base/diagnostics.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/output_folder.h"

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) then fails the write with EFBIG, which we report like a
  // full disk, instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  tourgen::setCommandLine(argc, argv);  // recorded in every output folder's marker
  CLI::App app{"tourgen — turns a 3D factory model and a list of tour stops into a guided tour:\n"
               "a guide walks from stop to stop, a camera follows and keeps the guide in view."};
  app.set_version_flag("--version", std::string("tourgen ") + TOURGEN_VERSION);
  app.require_subcommand(1);
  // Resource limits, for every command (before or after its name): tourgen/base/limits.h.
  app.fallthrough();
  std::string max_memory;
  double load_timeout_s = 0;
  app.add_option("--max-memory", max_memory,
                 "Memory budget: work that would need more is refused with exit 2 (e.g. 4G, 512M; "
                 "default half the machine's memory)")
      ->check(tourgen::cli::byteSize());
  app.add_option("--load-timeout", load_timeout_s, "Seconds a model load may take before its reader is stopped (default 300)")
      ->check(tourgen::cli::finiteIn(0.1, 1e6));
  bool strict = false;
  app.add_flag("--strict", strict,
               "Refuse a model the loader has a warning about (an unknown node or field skipped, a missing "
               "texture or Inline, ...): exit 2 at the warning's line, as a validator would");
  app.footer("Exit status: 0 ok, 1 internal error, 2 bad input (model, tour, layout), 3 infeasible plan.\n"
             "Run 'tourgen COMMAND --help' for a command's options and examples.");

  const std::vector<std::pair<std::string, tourgen::cli::Run>> commands = {
      {"inspect", tourgen::cli::addInspectCommand(app)},
      {"slice", tourgen::cli::addSliceCommand(app)},
      {"plan", tourgen::cli::addPlanCommand(app)},
      {"render", tourgen::cli::addRenderCommand(app)},
      {"run", tourgen::cli::addRunCommand(app)},
      {"encode", tourgen::cli::addEncodeCommand(app)},
      {"bench", tourgen::cli::addBenchCommand(app)},
      {"diff", tourgen::cli::addDiffCommand(app)},
      {"serve", tourgen::cli::addServeCommand(app)},
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return tourgen::kExitBadInput;
  }

  // `--out ""` would silently mean the default folder (output/<name>): refused, for every
  // command that takes --out.
  for (const CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* out = sub->get_option_no_throw("--out");
    if (!out || out->count() == 0) continue;
    for (const std::string& value : out->results()) {
      if (!value.empty()) continue;
      tourgen::Diagnostics diag;
      diag.error("--out", 0, "is empty: name the output folder (or leave --out out for the default, output/<name>)");
      tourgen::cli::printError(diag, "");
      return tourgen::kExitBadInput;
    }
  }

  if (!max_memory.empty()) tourgen::setMemoryBudgetBytes(tourgen::cli::parseByteSize(max_memory));
  tourgen::setLoadTimeoutSeconds(load_timeout_s);
  tourgen::setStrictLoading(strict);
  try {
    for (const auto& [name, run] : commands)
      if (app.got_subcommand(name)) return run();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "tourgen: error: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tourgen: internal error: %s\n", e.what());
  }
  return tourgen::kExitInternal;
}
