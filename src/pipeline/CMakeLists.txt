# tourgen::pipeline — the stages wired into one path for plan, render, run, bench and the
# page's live tour (live_tour.h): tour -> model -> layouts -> guide -> camera -> plan files
# -> frame poses -> frames. A library: statuses and diagnostics, no printing.
find_package(nlohmann_json REQUIRED)
add_library(tourgen_pipeline pipeline.cpp plan_walk.cpp plan_camera.cpp plan_files.cpp plan_report.cpp plan_summary.cpp tour_setup.cpp plan_csv.cpp
                             command_steps.cpp frame_poses.cpp render_frames.cpp online_run.cpp world_edits.cpp live_tour.cpp
                             encode_frames.cpp model_summary.cpp slice_model.cpp run_tour.cpp audit3d_plan.cpp camera_movers.cpp)
add_library(tourgen::pipeline ALIAS tourgen_pipeline)
# world.movers (movers.h) and the guide's waits for them (guide_waits.h): the tour, the scene
# and the guide only, so their tests need no renderer.
add_library(tourgen_movers movers.cpp guide_waits.cpp)
add_library(tourgen::movers ALIAS tourgen_movers)
target_include_directories(tourgen_movers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_movers PUBLIC tourgen::tour tourgen::scene tourgen::guide PRIVATE tourgen_warnings)
target_include_directories(tourgen_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_pipeline
  PUBLIC tourgen::tour tourgen::movers tourgen::scene tourgen::layout tourgen::guide tourgen::observer tourgen::renderer tourgen::video tourgen::imagediff
         nlohmann_json::nlohmann_json
  PRIVATE tourgen_warnings tourgen::export)
