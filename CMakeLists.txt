cmake_minimum_required(VERSION 3.20)
project(tourgen VERSION 0.1.0 DESCRIPTION "Guided tours of 3D factory models" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TOURGEN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TOURGEN_BUILD_TESTS "Build the tests" ON)
option(TOURGEN_BUILD_BENCH "Build the benchmarks" ON)
option(TOURGEN_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

# Our code compiles warning-free with these; third-party headers come in as SYSTEM.
add_library(tourgen_warnings INTERFACE)
target_compile_options(tourgen_warnings INTERFACE -Wall -Wextra)
# The sanitizer and fuzz builds compile at -O1 with line tables only (-g1): what ASan's reports
# need, and half the compile time of -O2 -g (measured: 47 s against 22 s for one CGAL file).
if(TOURGEN_SANITIZE OR TOURGEN_FUZZ)
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
endif()
if(TOURGEN_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TOURGEN_SANITIZE)
  # GCC 12 at -O1 with ASan warns maybe-uninitialized inside libstdc++'s std::regex (a known
  # false positive); the Release build keeps the warning where it means something.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      $<$<COMPILE_LANGUAGE:CXX>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()

# The read-only corpus of third-party models beside the checkout; tests skip when it is absent.
set(TOURGEN_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Folder with models-external/")

find_package(Coin REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)

add_subdirectory(src/base)
add_subdirectory(src/scene)
add_subdirectory(src/layout)
add_subdirectory(src/export)
add_subdirectory(src/tour)
add_subdirectory(src/guide)
add_subdirectory(src/observer)
add_subdirectory(src/video)
add_subdirectory(src/imagediff)
add_subdirectory(renderer)
add_subdirectory(src/pipeline)
add_subdirectory(src/serve)
add_subdirectory(src/experiments)
add_subdirectory(src/cli)

if(TOURGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TOURGEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TOURGEN_FUZZ)
  add_subdirectory(tools/fuzz)
endif()
