# Benchmarks: separate executables, fixed seeds, print their parameters (make bench).
find_package(benchmark REQUIRED)
add_executable(bench_load bench_load.cpp)
target_link_libraries(bench_load PRIVATE tourgen_warnings tourgen::scene benchmark::benchmark)
add_executable(bench_layout bench_layout.cpp)
target_link_libraries(bench_layout PRIVATE tourgen_warnings tourgen::layout benchmark::benchmark)
add_executable(bench_guide bench_guide.cpp)
target_link_libraries(bench_guide PRIVATE tourgen_warnings tourgen::guide tourgen::tour benchmark::benchmark)
target_compile_definitions(bench_guide PRIVATE TOURGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
