# Tests mirror src/: tests/scene for the loader, tests/cli for the command line.
find_package(GTest REQUIRED)
include(GoogleTest)

set(TEST_DEFS
  TOURGEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TOURGEN_SHARED_DIR="${TOURGEN_SHARED_DIR}")

add_executable(test_scene
  scene/test_load_vrml.cpp
  scene/test_load_assimp.cpp
  scene/test_corpus.cpp
  scene/test_demo_factory.cpp)
target_link_libraries(test_scene PRIVATE tourgen_warnings tourgen::scene GTest::gtest_main
  Coin::Coin assimp::assimp ZLIB::ZLIB)
target_include_directories(test_scene PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_scene PRIVATE ${TEST_DEFS})
gtest_discover_tests(test_scene DISCOVERY_TIMEOUT 60)

add_executable(test_cli cli/test_inspect.cpp cli/test_slice.cpp cli/test_plan.cpp)
target_link_libraries(test_cli PRIVATE tourgen_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(test_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_cli PRIVATE ${TEST_DEFS} TOURGEN_EXE="$<TARGET_FILE:tourgen>")
add_dependencies(test_cli tourgen)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME DemoFactory.GeneratorReproducesTheModel
           COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/factory_regenerated.wrl
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scene/check_factory_generator.cmake)
endif()

add_executable(test_layout layout/test_layout.cpp layout/test_real_layouts.cpp)
target_link_libraries(test_layout PRIVATE tourgen_warnings tourgen::layout GTest::gtest_main PNG::PNG)
target_include_directories(test_layout PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_layout PRIVATE ${TEST_DEFS})
gtest_discover_tests(test_layout DISCOVERY_TIMEOUT 60)

add_executable(test_tour tour/test_tour_file.cpp)
target_link_libraries(test_tour PRIVATE tourgen_warnings tourgen::tour GTest::gtest_main)
target_include_directories(test_tour PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_tour PRIVATE ${TEST_DEFS})
gtest_discover_tests(test_tour DISCOVERY_TIMEOUT 60)

add_executable(test_guide guide/test_guide.cpp)
target_link_libraries(test_guide PRIVATE tourgen_warnings tourgen::guide tourgen::tour GTest::gtest_main)
target_include_directories(test_guide PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_guide PRIVATE ${TEST_DEFS})
gtest_discover_tests(test_guide DISCOVERY_TIMEOUT 60)

add_executable(test_observer observer/test_observer.cpp)
target_link_libraries(test_observer PRIVATE tourgen_warnings tourgen::observer GTest::gtest_main)
target_include_directories(test_observer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_observer PRIVATE ${TEST_DEFS})
gtest_discover_tests(test_observer DISCOVERY_TIMEOUT 60)
