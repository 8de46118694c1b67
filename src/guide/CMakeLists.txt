# tourgen::guide — the guide's (the paper's target's) path and its timing, and the guide walked by hand.
add_library(tourgen_guide planner.cpp timing.cpp perturb.cpp steering.cpp)
add_library(tourgen::guide ALIAS tourgen_guide)
target_include_directories(tourgen_guide PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_guide PUBLIC tourgen::layout PRIVATE tourgen_warnings)
