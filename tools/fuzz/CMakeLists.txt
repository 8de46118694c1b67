# Fuzz targets (clang's libFuzzer), built only with -DTOURGEN_FUZZ=ON: see `make fuzz`.
#   fuzz_load_vrml   the VRML97 front end in process (coverage-guided through Coin)
#   fuzz_load_x3d    the X3D front end (XML and classic) in process
#   fuzz_load_model  every model format through the child-process isolation, as tourgen loads
#   fuzz_tour        the tour file parser
#   fuzz_serve_message  tourgen serve's message checks, replies, request heads and frame headers
#   fuzz_csv         the CSV readers (--commands, --guide, render --camera) and commandsPerStep
#   fuzz_render_part the render part reports encode reads back, and what render writes
#   fuzz_tour_roundtrip  read -> write -> read of a tour gives the same Tour
foreach(target fuzz_load_vrml fuzz_load_x3d fuzz_load_model fuzz_tour fuzz_serve_message fuzz_csv fuzz_render_part
               fuzz_tour_roundtrip)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_load_vrml PRIVATE tourgen::scene)
target_link_libraries(fuzz_load_x3d PRIVATE tourgen::scene)
target_link_libraries(fuzz_load_model PRIVATE tourgen::scene)
target_link_libraries(fuzz_tour PRIVATE tourgen::tour)
target_link_libraries(fuzz_serve_message PRIVATE tourgen::serve nlohmann_json::nlohmann_json)
target_link_libraries(fuzz_csv PRIVATE tourgen::pipeline)
target_link_libraries(fuzz_render_part PRIVATE tourgen::pipeline nlohmann_json::nlohmann_json)
target_link_libraries(fuzz_tour_roundtrip PRIVATE tourgen::tour)
target_include_directories(fuzz_tour_roundtrip PRIVATE ${CMAKE_SOURCE_DIR}/tests)  # tour/tour_compare.h
