# rayfarm-worker: a thin loop around common/render that serves a coordinator.
add_library(rayfarm_worker STATIC worker.cpp)
target_include_directories(rayfarm_worker PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_worker PUBLIC rayfarm::farm rayfarm::net rayfarm::render
                      rayfarm::scene rayfarm::util PRIVATE rayfarm::warnings)
add_library(rayfarm::worker ALIAS rayfarm_worker)

add_executable(rayfarm-worker main.cpp)
target_link_libraries(rayfarm-worker PRIVATE rayfarm::worker CLI11::CLI11 rayfarm::warnings)
