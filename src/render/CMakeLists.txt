# tourgen::render — off-screen frames with OSMesa (OpenGL 3.3 core on llvmpipe): the
# scene batched by material, the guide's avatar, the 3D visibility check of the guide.
# Knows scenes and cameras, not planners (frame poses are the pipeline's).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(tourgen_render avatar.cpp gl_context.cpp scene_renderer.cpp)
add_library(tourgen::render ALIAS tourgen_render)
target_include_directories(tourgen_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tourgen_render SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(tourgen_render PUBLIC tourgen::scene PRIVATE tourgen_warnings PkgConfig::OSMESA)
