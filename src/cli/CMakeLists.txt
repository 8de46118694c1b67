# The tourgen command: parses the options, calls the pipeline, the experiments and the
# server, and prints; no algorithm lives here.
add_executable(tourgen main.cpp model_args.cpp inspect_command.cpp slice_command.cpp plan_command.cpp plan_output.cpp render_command.cpp bench_command.cpp bench_horizon.cpp diff_command.cpp serve_command.cpp)
target_link_libraries(tourgen PRIVATE tourgen_warnings tourgen::pipeline tourgen::serve tourgen::base tourgen::experiments
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(tourgen PRIVATE TOURGEN_VERSION="${PROJECT_VERSION}")
