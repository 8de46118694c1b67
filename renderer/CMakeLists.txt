# tourgen::renderer — off-screen frames with OSMesa (OpenGL 3.3 core on llvmpipe): the
# scene batched by object and material in culled chunks, the guide's avatar, the 3D
# visibility check of the guide. One public header, tourgen/renderer/renderer.h.
# Knows scenes and cameras, not planners (frame poses are the pipeline's).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(tourgen_renderer src/avatar.cpp src/gl_context.cpp src/scene_renderer.cpp)
add_library(tourgen::renderer ALIAS tourgen_renderer)
target_include_directories(tourgen_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tourgen_renderer SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(tourgen_renderer PUBLIC tourgen::scene PRIVATE tourgen_warnings PkgConfig::OSMESA)
