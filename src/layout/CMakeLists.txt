# tourgen::layout — the 3D scene sliced into 2D walk and sight layouts (paper §3.1).
# CGAL stays inside simplify_cgal.cpp, audit_cgal.cpp and audit3d_cgal.cpp (slow translation units).
find_package(CGAL REQUIRED)
add_library(tourgen_layout
  floor.cpp
  rasterize.cpp
  solid_fill.cpp
  free_space.cpp
  runs.cpp
  trace.cpp
  simplify_cgal.cpp
  audit_cgal.cpp
  audit3d_cgal.cpp
  clearance.cpp
  height_columns.cpp
  moving_occupancy.cpp
  layout.cpp)
add_library(tourgen::layout ALIAS tourgen_layout)
target_include_directories(tourgen_layout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_layout PUBLIC tourgen::scene PRIVATE tourgen_warnings CGAL::CGAL)
