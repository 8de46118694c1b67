# Tests mirror src/: one GoogleTest executable per module, tests/cli for the command line.
find_package(GTest REQUIRED)
include(GoogleTest)

# tourgen_test(NAME SOURCES src... LIBS lib... [DEFS def...]): a test executable that
# finds tests/data (TOURGEN_SOURCE_DIR) and ../shared (TOURGEN_SHARED_DIR), run by ctest.
function(tourgen_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;DEFS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE tourgen_warnings GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TOURGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             TOURGEN_SHARED_DIR="${TOURGEN_SHARED_DIR}" ${T_DEFS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Output files and folders (issue 30): safe_write.h, output_folder.h.
tourgen_test(test_base SOURCES base/test_safe_write.cpp base/test_output_folder.cpp base/test_line_reader.cpp base/test_child_process.cpp
  LIBS tourgen::base)
tourgen_test(test_scene
  SOURCES scene/test_load_vrml.cpp scene/test_load_assimp.cpp scene/test_corpus.cpp scene/test_demo_factory.cpp
          scene/test_isolation.cpp scene/test_load_x3d.cpp scene/test_lenient.cpp scene/test_references.cpp
          scene/test_constructs_protos.cpp scene/test_constructs_geometry.cpp scene/test_constructs_vrml.cpp
          scene/test_construct_twins.cpp scene/test_vrml_animation.cpp scene/test_x3d_animation.cpp scene/test_gltf_animation.cpp
  LIBS tourgen::scene Coin::Coin assimp::assimp ZLIB::ZLIB)
# The animation's evaluation alone (its own binary: it counts allocations with a replaced operator new).
tourgen_test(test_animation SOURCES scene/test_animation.cpp LIBS tourgen::scene)
tourgen_test(test_layout SOURCES layout/test_layout.cpp layout/test_real_layouts.cpp layout/test_runs.cpp layout/test_height_columns.cpp
  layout/test_audit3d.cpp
  LIBS tourgen::layout PNG::PNG)
# The moving parts' swept occupancy (its own binary: it counts allocations with a replaced operator new).
tourgen_test(test_moving_occupancy SOURCES layout/test_moving_occupancy.cpp LIBS tourgen::layout)
tourgen_test(test_tour SOURCES tour/test_tour_file.cpp tour/test_tour_write.cpp LIBS tourgen::tour)
tourgen_test(test_guide SOURCES guide/test_guide.cpp guide/test_steering.cpp LIBS tourgen::guide tourgen::tour)
tourgen_test(test_observer SOURCES observer/test_observer.cpp observer/test_receding.cpp observer/test_kernels.cpp LIBS tourgen::observer tourgen::guide)
tourgen_test(test_heights SOURCES observer/test_heights.cpp LIBS tourgen::observer tourgen::layout)
tourgen_test(test_executor SOURCES observer/test_executor.cpp observer/test_executor_heights.cpp LIBS tourgen::observer tourgen::guide tourgen::layout)
tourgen_test(test_smoothing SOURCES observer/test_smoothing.cpp LIBS tourgen::observer tourgen::guide)
find_package(pugixml REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
tourgen_test(test_export SOURCES export/test_tour_export.cpp export/test_map_tiles.cpp export/test_map_heights.cpp LIBS tourgen::export tourgen::scene tourgen::video pugixml::pugixml Eigen3::Eigen)
tourgen_test(test_video SOURCES video/test_video.cpp video/test_video_reader.cpp LIBS tourgen::video)
tourgen_test(test_imagediff SOURCES imagediff/test_image_diff.cpp imagediff/test_object_ids.cpp LIBS tourgen::imagediff)
tourgen_test(test_golden SOURCES golden/test_golden.cpp
  LIBS tourgen::renderer tourgen::scene tourgen::imagediff tourgen::video)
# The model's animation in the frames, and view3dscene's frames as its oracle (skipped without it).
tourgen_test(test_render_animation SOURCES renderer/test_render_animation.cpp LIBS tourgen::renderer tourgen::video)
tourgen_test(test_avatar SOURCES renderer/test_avatar.cpp LIBS tourgen::renderer)
tourgen_test(test_render SOURCES renderer/test_render.cpp LIBS tourgen::renderer tourgen::video tourgen::export Eigen3::Eigen)
# world.movers alone and the guide's waits for them (the tour, the scene, the guide; no renderer to build).
tourgen_test(test_movers SOURCES pipeline/test_movers.cpp pipeline/test_guide_waits.cpp LIBS tourgen::movers)
tourgen_test(test_pipeline SOURCES pipeline/test_frame_poses.cpp pipeline/test_plan_csv.cpp pipeline/test_live_tour.cpp pipeline/test_stage_timer.cpp pipeline/test_run_tour.cpp
  pipeline/test_audit3d_plan.cpp pipeline/test_plan_heights.cpp pipeline/test_camera_movers.cpp pipeline/test_tour_animation_export.cpp LIBS tourgen::pipeline)
tourgen_test(test_cli
  SOURCES cli/test_inspect.cpp cli/test_slice.cpp cli/test_plan.cpp cli/test_render.cpp cli/test_output_safety.cpp cli/test_bench_online.cpp
          cli/test_diff.cpp cli/test_receding.cpp cli/test_world_edits.cpp cli/test_serve.cpp cli/test_asset_root.cpp
  LIBS nlohmann_json::nlohmann_json tourgen::video ZLIB::ZLIB
  DEFS TOURGEN_EXE="$<TARGET_FILE:tourgen>")
add_dependencies(test_cli tourgen)
add_subdirectory(experiments)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME DemoFactory.GeneratorReproducesTheModel
           COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/factory_regenerated.wrl
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scene/check_factory_generator.cmake)
  # tools/hall: the hall generator's determinism, its tours' variants, the committed demo
  # (models/hall-heights.wrl, tours/hall-heights.yaml), the halls' promises; preference_gap.py.
  add_test(NAME HallGenerator.DeterministicVariantsDifferOnlyInHeightsDemoReproduced
           COMMAND ${CMAKE_COMMAND} -E env TOURGEN=$<TARGET_FILE:tourgen>
                   ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_make_hall.py)
  # No function over 150 lines outside the tests (Universal Ctags' extents; tools/lint).
  add_test(NAME SourceTree.NoFunctionOutsideTheTestsIsOver150Lines
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/lint/function_length.py --max 150 src renderer tools bench
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()

# tourgen serve: the protocol over loopback without a browser, and the page in a
# real browser (Debian's chromium + chromium-driver + python3-selenium, from the Debian
# python: a python3 earlier on PATH, such as pyenv's, does not see python3-selenium).
tourgen_test(test_serve SOURCES serve/test_protocol.cpp serve/test_http.cpp serve/test_server.cpp
  LIBS tourgen::serve tourgen::tour tourgen::base tourgen::video nlohmann_json::nlohmann_json
  DEFS TOURGEN_EXE="$<TARGET_FILE:tourgen>")
add_dependencies(test_serve tourgen)
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(DEBIAN_PYTHON3)
  add_test(NAME Serve.BrowserAddsAStopPlansPlaysDragsAndSaves
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve/browser_test.py $<TARGET_FILE:tourgen>
                   ${CMAKE_SOURCE_DIR}/tours/factory-demo.yaml ${CMAKE_CURRENT_BINARY_DIR}/serve-browser)
  set_tests_properties(Serve.BrowserAddsAStopPlansPlaysDragsAndSaves PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME Serve.BrowserRendersTheVideoAndOffersItsFiles
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve/browser_test.py $<TARGET_FILE:tourgen>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/serve/short.yaml ${CMAKE_CURRENT_BINARY_DIR}/serve-browser-render --render)
  set_tests_properties(Serve.BrowserRendersTheVideoAndOffersItsFiles PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME Serve.BrowserAnotherSiteIllFormedMessagesAndASecondTab
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve/browser_test.py $<TARGET_FILE:tourgen>
                   ${CMAKE_SOURCE_DIR}/tours/factory-demo.yaml ${CMAKE_CURRENT_BINARY_DIR}/serve-browser-hostile --hostile)
  set_tests_properties(Serve.BrowserAnotherSiteIllFormedMessagesAndASecondTab PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  # A short tour with four camera height levels (tests/data/serve/heights.yaml, about 17 s).
  add_test(NAME Serve.BrowserShiftDragChangesTheCameraHeightWithinItsLevels
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve/browser_test.py $<TARGET_FILE:tourgen>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/serve/heights.yaml ${CMAKE_CURRENT_BINARY_DIR}/serve-browser-heights --heights)
  set_tests_properties(Serve.BrowserShiftDragChangesTheCameraHeightWithinItsLevels PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
