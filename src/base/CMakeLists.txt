# tourgen::base — diagnostics and exit codes shared by every module, and the child-process runner.
add_library(tourgen_base child_process.cpp diagnostics.cpp limits.cpp line_reader.cpp output_folder.cpp regular_file.cpp safe_write.cpp)
add_library(tourgen::base ALIAS tourgen_base)
target_include_directories(tourgen_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_base PRIVATE tourgen_warnings)
target_compile_definitions(tourgen_base PRIVATE TOURGEN_VERSION="${PROJECT_VERSION}")
