# tourgen::imagediff — comparing frames (issue 18): perceptual colour distance, anti-aliasing
# detection, changed regions, difference pictures. Plain data in, plain data out.
add_library(tourgen_imagediff image_diff.cpp)
add_library(tourgen::imagediff ALIAS tourgen_imagediff)
target_include_directories(tourgen_imagediff PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_imagediff PRIVATE tourgen_warnings)
