# tourgen::serve — `tourgen serve`: the interactive page (its own small HTTP + WebSocket server, http.h), its
# sessions (the protocol side of the pipeline's LiveTour: messages, the clock, frames sent,
# saves, render jobs) and the page's assets, compiled in from page/.
set(page_files ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/app.js
               ${CMAKE_CURRENT_SOURCE_DIR}/page/app.css)
set(page_cpp ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cpp)
string(REPLACE ";" "|" page_list "${page_files}")
add_custom_command(OUTPUT ${page_cpp}
                   COMMAND ${CMAKE_COMMAND} "-DFILES=${page_list}" -DOUT=${page_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
                   DEPENDS ${page_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
                   COMMENT "Embedding the tourgen serve page" VERBATIM)
add_library(tourgen_serve protocol.cpp http.cpp file_registry.cpp session.cpp session_plan.cpp session_player.cpp
                          session_steering.cpp session_save.cpp render_job.cpp server.cpp ${page_cpp})
add_library(tourgen::serve ALIAS tourgen_serve)
target_include_directories(tourgen_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tourgen_serve PUBLIC tourgen::pipeline tourgen::tour tourgen::base
                      PRIVATE tourgen_warnings nlohmann_json::nlohmann_json)
