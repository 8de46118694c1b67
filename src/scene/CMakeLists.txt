# tourgen::scene — model files (VRML97 via Coin3D, the rest via assimp) -> Scene.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(pugixml REQUIRED)
add_library(tourgen_scene
  animation.cpp
  isolation.cpp
  load.cpp
  load_vrml.cpp
  load_assimp.cpp
  assimp_animation.cpp
  read_file.cpp
  references.cpp
  scene_builder.cpp
  shared_region.cpp
  coin_messages.cpp
  vrml_bounds.cpp
  vrml_cycles.cpp
  vrml_animation.cpp
  vrml_scene_walk.cpp
  vrml_validate.cpp
  coin_vocabulary.cpp
  vrml_lenient.cpp
  x3d_appearance.cpp
  x3d_classic.cpp
  x3d_field_values.cpp
  x3d_geometry.cpp
  x3d_geometry2d.cpp
  x3d_names.cpp
  x3d_prototypes.cpp
  x3d_routes.cpp
  x3d_tables.cpp
  x3d_translate.cpp)
add_library(tourgen::scene ALIAS tourgen_scene)
target_include_directories(tourgen_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_scene
  PUBLIC tourgen::base
  PRIVATE tourgen_warnings Coin::Coin assimp::assimp Eigen3::Eigen ZLIB::ZLIB nlohmann_json::nlohmann_json pugixml::pugixml)
