# tourgen::video — PNG frames in and out (libpng), JPEG preview frames (libjpeg-turbo) and H.264/MP4 encoding with the FFmpeg
# libraries (libavcodec, libavformat, libswscale), no shelling out.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(tourgen_video png_io.cpp encoder.cpp video_reader.cpp jpeg_io.cpp)
add_library(tourgen::video ALIAS tourgen_video)
target_include_directories(tourgen_video PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_video PRIVATE tourgen::base tourgen_warnings PNG::PNG PkgConfig::FFMPEG PkgConfig::TURBOJPEG)
