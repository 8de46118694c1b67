# tourgen::tour — tour files (YAML) -> Tour, plain data for the later stages.
find_package(yaml-cpp REQUIRED)
add_library(tourgen_tour tour_file.cpp tour_write.cpp)
add_library(tourgen::tour ALIAS tourgen_tour)
target_include_directories(tourgen_tour PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_tour PUBLIC tourgen::base PRIVATE tourgen_warnings yaml-cpp)
