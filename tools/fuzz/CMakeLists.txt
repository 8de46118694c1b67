# Fuzz targets (clang's libFuzzer), built only with -DTOURGEN_FUZZ=ON: see `make fuzz`.
#   fuzz_load_vrml   the VRML97 front end in process (coverage-guided through Coin)
#   fuzz_load_x3d    the X3D front end (XML and classic) in process
#   fuzz_load_model  every model format through the child-process isolation, as tourgen loads
#   fuzz_tour        the tour file parser
#   fuzz_serve_message  tourgen serve's message checks, replies, request heads and frame headers
foreach(target fuzz_load_vrml fuzz_load_x3d fuzz_load_model fuzz_tour fuzz_serve_message)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_load_vrml PRIVATE tourgen::scene)
target_link_libraries(fuzz_load_x3d PRIVATE tourgen::scene)
target_link_libraries(fuzz_load_model PRIVATE tourgen::scene)
target_link_libraries(fuzz_tour PRIVATE tourgen::tour)
target_link_libraries(fuzz_serve_message PRIVATE tourgen::serve nlohmann_json::nlohmann_json)
