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

# Our code compiles warning-free with these; third-party headers come in as SYSTEM.
add_library(tourgen_warnings INTERFACE)
target_compile_options(tourgen_warnings INTERFACE -Wall -Wextra)
if(TOURGEN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The read-only corpus of third-party models beside the checkout; tests skip when it is absent.
set(TOURGEN_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Folder with models-external/")

find_package(Coin REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)

add_subdirectory(src/base)
add_subdirectory(src/scene)
add_subdirectory(src/cli)

if(TOURGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TOURGEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
