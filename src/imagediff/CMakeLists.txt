# tourgen::imagediff — comparing frames (issue 18): perceptual colour distance, anti-aliasing
# detection, changed regions, difference pictures; the pairs of frames compared (PNG files,
# frame folders, MP4s through tourgen::video); the object-ID pass's files and the attribution
# of changed pixels to objects; two sequences compared and reported (tourgen diff's work).
find_package(nlohmann_json REQUIRED)
add_library(tourgen_imagediff image_diff.cpp object_ids.cpp frame_pairs.cpp folder_diff.cpp)
add_library(tourgen::imagediff ALIAS tourgen_imagediff)
target_include_directories(tourgen_imagediff PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_imagediff PUBLIC tourgen::video tourgen::base nlohmann_json::nlohmann_json PRIVATE tourgen_warnings)
