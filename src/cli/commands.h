#pragma once
// Subcommands of the tourgen command line. Each add*Command registers its options
// on `app` and returns a callback that runs it and yields the exit status.
#include <CLI/CLI.hpp>

#include <functional>

namespace tourgen::cli {

using Run = std::function<int()>;

Run addInspectCommand(CLI::App& app);
Run addSliceCommand(CLI::App& app);
Run addPlanCommand(CLI::App& app);
Run addRenderCommand(CLI::App& app);
Run addRunCommand(CLI::App& app);
Run addEncodeCommand(CLI::App& app);
Run addBenchCommand(CLI::App& app);
Run addDiffCommand(CLI::App& app);
Run addServeCommand(CLI::App& app);

}  // namespace tourgen::cli
