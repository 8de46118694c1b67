# Fuzz targets (clang's libFuzzer), built only with -DTOURGEN_FUZZ=ON: see `make fuzz`.
add_executable(fuzz_load_vrml fuzz_load_vrml.cpp)
target_compile_options(fuzz_load_vrml PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_load_vrml PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_load_vrml PRIVATE tourgen::scene)
