# tourgen::export — files for users and other tools: layout grids (ROS map_server),
# layout.json, the map picture (cairo: SVG + PNG), the tour as VRML97/X3D and camera keyframes.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(tourgen_export layout_files.cpp map_image.cpp tour_export.cpp)
add_library(tourgen::export ALIAS tourgen_export)
target_include_directories(tourgen_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_export PUBLIC tourgen::layout
  PRIVATE tourgen_warnings PkgConfig::CAIRO nlohmann_json::nlohmann_json Eigen3::Eigen)
