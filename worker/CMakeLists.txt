# rayfarm-worker: a thin loop around common/render that serves a coordinator.
add_library(rayfarm_worker STATIC bundle_cache.cpp bundle_fetches.cpp job_queue.cpp
                                  job_limits.cpp render_thread.cpp result_channel.cpp
                                  worker.cpp)
target_include_directories(rayfarm_worker PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_worker PUBLIC rayfarm::farm rayfarm::net rayfarm::render
                      rayfarm::scene rayfarm::util PRIVATE rayfarm::warnings)
add_library(rayfarm::worker ALIAS rayfarm_worker)
# One translation unit, as cli/ coordinator/ and api/: the demo waits on the worker's build.
set_target_properties(rayfarm_worker PROPERTIES UNITY_BUILD ${RAYFARM_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE 0)

add_executable(rayfarm-worker main.cpp)
target_link_libraries(rayfarm-worker PRIVATE rayfarm::worker CLI11::CLI11 rayfarm::warnings)

# The worker's parts, each tested on its own (the whole worker is tested against a real
# coordinator by tests/farm_*).
file(GLOB worker_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
rayfarm_add_test(worker_test SOURCES ${worker_test_sources} LIBS rayfarm::worker LABELS "farm")
