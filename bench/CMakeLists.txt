# filled in as the farm and tools land

# The ray-kernel benchmark (bench/NOTES.md). Embree 3 is an optional yardstick, never a
# dependency of the renderer: Debian's libembree-dev ships an embree-config.cmake whose target
# is `embree`.
option(RAYFARM_BENCH_EMBREE "Compare the ray kernel with Embree 3 in rayfarm-bench-rays" OFF)

set(rays_bench_sources rays_bench.cpp ray_scenes.cpp)
if(RAYFARM_BENCH_EMBREE)
    find_package(embree 3 REQUIRED)
    list(APPEND rays_bench_sources embree_tracer.cpp)
endif()
add_executable(rayfarm-bench-rays ${rays_bench_sources})
# tinyobjloader reads the bunny; it came through rayfarm::scene while render linked scene.
target_link_libraries(rayfarm-bench-rays PRIVATE rayfarm::render tinyobjloader::tinyobjloader
                      CLI11::CLI11 Threads::Threads rayfarm::warnings)
# CLI11 2.3 trips -Wnull-dereference inside libstdc++ when its split() is inlined here; a
# source property comes after the warning list on the command line, so it wins.
set_source_files_properties(rays_bench.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
target_compile_definitions(rayfarm-bench-rays PRIVATE RAYFARM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(RAYFARM_BENCH_EMBREE)
    target_link_libraries(rayfarm-bench-rays PRIVATE embree)
    target_compile_definitions(rayfarm-bench-rays PRIVATE RAYFARM_BENCH_EMBREE RAYFARM_HAVE_EMBREE=1)
else()
    target_compile_definitions(rayfarm-bench-rays PRIVATE RAYFARM_HAVE_EMBREE=0)
endif()

# The service's store (service/job_store.h): tiles/s and CPU per tile, listing 5,000 jobs and
# reopening after a restart, per synchronous mode. Medians: see the comment atop the source.
add_executable(rayfarm-bench-store store_bench.cpp)
target_link_libraries(rayfarm-bench-store PRIVATE rayfarm::service benchmark::benchmark
                      rayfarm::warnings)

# The coordinator's ceiling (bench/NOTES.md): a replaying peer answers every job at once, so
# the coordinator alone sets the pace; tile results a second and peak memory for a frame.
add_executable(rayfarm-bench-coordinator coordinator_ceiling.cpp)
target_link_libraries(rayfarm-bench-coordinator PRIVATE rayfarm::coordinator rayfarm::farm
                      rayfarm::render cppzmq CLI11::CLI11 rayfarm::warnings)
set_source_files_properties(coordinator_ceiling.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The HTTP API's pace (api/http_api.h): GET /api/jobs?limit=100 with 5,000 jobs in the store
# (requests/s) and POST /api/jobs (jobs/s), through a real client on 127.0.0.1.
add_executable(rayfarm-bench-api api_bench.cpp)
target_link_libraries(rayfarm-bench-api PRIVATE rayfarm::api PkgConfig::HTTPLIB CLI11::CLI11
                      rayfarm::warnings)
target_compile_definitions(rayfarm-bench-api PRIVATE RAYFARM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_source_files_properties(api_bench.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The service's measures (bench/NOTES.md, "The service"): jobs/s accepted, submission to first
# tile, restart to resume with 100 jobs queued, the coordinator's CPU per tile with and without
# the store, all against a real `rayfarm serve`, so a script that times whole processes.
# `cmake --build build --target bench-service` (RUNS=N in the environment; default 5).
add_custom_target(bench-service
                  COMMAND ${CMAKE_COMMAND} -E env BUILD=${CMAKE_BINARY_DIR} python3
                          ${CMAKE_CURRENT_SOURCE_DIR}/service.py
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  USES_TERMINAL)
add_dependencies(bench-service rayfarm rayfarm-worker)
