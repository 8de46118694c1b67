# tourgen::experiments — the paper's experiments and ours, run on scenario tours through the
# pipeline (tourgen bench paper, online, horizon): timed planners, executors and audits,
# their figures returned as data and their figures' maps written. A library: no printing.
find_package(nlohmann_json REQUIRED)
add_library(tourgen_experiments paper_experiment.cpp online_experiment.cpp horizon_experiment.cpp)
add_library(tourgen::experiments ALIAS tourgen_experiments)
target_include_directories(tourgen_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_experiments
  PUBLIC tourgen::pipeline nlohmann_json::nlohmann_json
  PRIVATE tourgen_warnings tourgen::base tourgen::export)
