# tourgen::observer — the camera planners in CT''(t, l, alpha) (paper §3–4).
add_library(tourgen_observer legality.cpp sight_profiles.cpp planners.cpp distance_map.cpp executor.cpp smoothing.cpp receding.cpp
            request_checks.cpp)
find_package(Threads REQUIRED)
add_library(tourgen::observer ALIAS tourgen_observer)
target_include_directories(tourgen_observer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# No errno from sqrt: lets the optimal planner's inner loop vectorise (we never read errno).
target_compile_options(tourgen_observer PRIVATE -fno-math-errno)
target_link_libraries(tourgen_observer PUBLIC tourgen::layout PRIVATE tourgen_warnings Threads::Threads)
