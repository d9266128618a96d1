# The dashboard (web/dashboard/: plain HTML, JavaScript and CSS, no framework and no build step
# for users), embedded in the library at build time and served by the HTTP API.
# Every file of web/dashboard/ is embedded (globbed: a new file needs no edit here); an edit to
# one, or to the script, regenerates the source and rebuilds.
file(GLOB dashboard_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/dashboard
     ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/*)
list(SORT dashboard_files)
set(dashboard_paths "")
foreach(name IN LISTS dashboard_files)
    list(APPEND dashboard_paths ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/${name})
endforeach()
set(embedded_source ${CMAKE_CURRENT_BINARY_DIR}/embedded_dashboard_files.cpp)
add_custom_command(OUTPUT ${embedded_source}
                   COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_source}
                           -DASSET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/dashboard
                           "-DASSETS=${dashboard_files}"
                           -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
                   DEPENDS ${dashboard_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
                   COMMENT "Embedding the dashboard's files" VERBATIM)

add_library(rayfarm_web STATIC dashboard_assets.cpp ${embedded_source})
target_include_directories(rayfarm_web PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_web PUBLIC rayfarm::util PRIVATE rayfarm::warnings)
add_library(rayfarm::web ALIAS rayfarm_web)

rayfarm_add_test(web_test SOURCES dashboard_assets_test.cpp LIBS rayfarm::web LABELS "web")
