# Integration tests of the farm: farm == single process byte for byte, fault injection.
# Every test binds loopback/ipc only and stops every process it starts.
file(GLOB farm_test_sources CONFIGURE_DEPENDS farm_*_test.cpp)
if(farm_test_sources)
    rayfarm_add_test(farm_integration_test SOURCES ${farm_test_sources} farm_test_util.cpp
                     LIBS rayfarm::coordinator rayfarm::worker rayfarm::render rayfarm::scene
                     LABELS "farm")
    # The tests start the real worker binary.
    add_dependencies(farm_integration_test rayfarm-worker)
endif()

# Stability tests (tests/stability/, not the farm's): restored after this file was briefly
# overwritten; same target, sources, libraries and label as before.
file(GLOB stability_test_sources CONFIGURE_DEPENDS stability/*_test.cpp)
if(stability_test_sources)
    rayfarm_add_test(stability_test SOURCES ${stability_test_sources} LIBS rayfarm::scene
                     LABELS "stability")
endif()

# The rayfarm command end to end (tests/cli/): flags, errors, outputs and exit codes.
rayfarm_add_test(cli_test SOURCES cli/cli_test.cpp cli/keygen_test.cpp
                 LIBS rayfarm::image rayfarm::render nlohmann_json::nlohmann_json cppzmq
                 LABELS "cli")
add_dependencies(cli_test rayfarm rayfarm-worker)

# The one package list against a bare Debian 12: every command make demo and make test run is
# in a base image or installed by deploy/install-deps.sh (a base image has no make).
add_test(NAME deploy_package_list_covers_every_command
         COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/check-deps.sh)
set_tests_properties(deploy_package_list_covers_every_command PROPERTIES LABELS "deploy"
                     TIMEOUT 300)

# deploy/README.md's and the Dockerfile's runtime packages: every library the programs and the
# image module load directly (a worker machine with only those must run them).
add_test(NAME deploy_runtime_packages_cover_every_library
         COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/check-runtime-packages.sh
                 $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>
                 $<TARGET_FILE:rayfarm_image_oiio>)
set_tests_properties(deploy_runtime_packages_cover_every_library PROPERTIES LABELS "deploy")

# The docs' command lines (README.md, docs/, deploy/README.md): every verb and --flag shown is
# one the built programs' --help lists, so that renaming a flag in the code cannot leave a
# newcomer's first command broken.
file(GLOB doc_pages CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
add_test(NAME docs_command_lines_match_the_programs
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_doc_commands.py
                 $<TARGET_FILE_DIR:rayfarm> ${CMAKE_SOURCE_DIR}/README.md
                 ${CMAKE_SOURCE_DIR}/deploy/README.md ${doc_pages})
set_tests_properties(docs_command_lines_match_the_programs PROPERTIES LABELS "cli" TIMEOUT 60)

# deploy/k8s/ without a cluster: every document parses, every flag of its command lines is one
# the built programs' --help lists, mounts, Secrets, Services and probes fit together, and the
# probes' path answers a real `rayfarm serve` without its token.
add_test(NAME deploy_k8s_manifests_match_the_programs
         COMMAND python3 ${CMAKE_SOURCE_DIR}/deploy/check-k8s-manifests.py
                 $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>)
set_tests_properties(deploy_k8s_manifests_match_the_programs PROPERTIES LABELS "deploy"
                     TIMEOUT 60)

# deploy/slurm/ for real (tests/slurm/): a one-node Slurm cluster (munged, slurmctld, slurmd
# from Debian) started in a temporary folder on loopback; the workers as a job array (for a
# one-shot render, and long-lived for `rayfarm serve` and two jobs submitted to it), and the
# one-node allocation script, must each give the single-process image. They need root and Slurm
# (deploy/install-deps.sh installs it) and skip, saying why, without them (exit 77). One at a
# time: each cluster takes the machine's two CPUs.
foreach(scenario array allocation serve)
    add_test(NAME slurm_${scenario}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/farm_slurm_test.sh ${scenario}
                     $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>
                     ${CMAKE_SOURCE_DIR}/scenes/features/reflection_refraction.sdl)
    set_tests_properties(slurm_${scenario} PROPERTIES LABELS "deploy;slurm" SKIP_RETURN_CODE 77
                         TIMEOUT 180 RESOURCE_LOCK slurm)
endforeach()

# The layering check (cmake/check_layering.cmake) on a two-room tree whose render header
# includes scene: it must fail, or the build's check would pass anything.
add_test(NAME layering_check_fails_on_a_forbidden_include
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/layering/violation
                 -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layering_check_fails_on_a_forbidden_include PROPERTIES
                     PASS_REGULAR_EXPRESSION "render may not[ \n]+include[ \n]+scene" LABELS "layering")

# Attacks on the farm (tests/security/): peers that speak the protocol and lie, and CURVE
# attacked over tcp on 127.0.0.1 (ephemeral ports only).
file(GLOB security_test_sources CONFIGURE_DEPENDS security/*_test.cpp)
if(security_test_sources)
    rayfarm_add_test(security_test SOURCES ${security_test_sources} farm_test_util.cpp
                     security/forger.cpp
                     LIBS rayfarm::coordinator rayfarm::worker rayfarm::render rayfarm::scene cppzmq
                     LABELS "security")
    add_dependencies(security_test rayfarm rayfarm-worker)
endif()

# The coordinator dies (kill -9, SIGTERM, a cut journal) and `rayfarm render --resume` must
# finish the same image: tests/chaos_*_test.cpp, run against the real rayfarm and worker.
file(GLOB chaos_test_sources CONFIGURE_DEPENDS chaos_*_test.cpp)
if(chaos_test_sources)
    rayfarm_add_test(chaos_test SOURCES ${chaos_test_sources} farm_test_util.cpp
                     LIBS rayfarm::coordinator rayfarm::worker rayfarm::render rayfarm::scene rayfarm::image
                          nlohmann_json::nlohmann_json
                     LABELS "chaos")
    add_dependencies(chaos_test rayfarm rayfarm-worker)
endif()

# The farm across network namespaces (tests/netns/): a coordinator and two workers on a virtual
# switch, with a slowed, a lossy, a cut and a stuck worker's link; each must give the single-process
# image and prints its recovery times. They need root and iproute2 and skip, saying why, without
# them (exit 77), as the netem scenario does on a kernel without sch_netem. One at a time: their
# recovery times are what they measure.
foreach(scenario plain netem slow_link lossy_link cut_link stuck_worker)
    add_test(NAME netns_${scenario}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns/farm_netns_test.sh ${scenario}
                     $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>
                     ${CMAKE_CURRENT_SOURCE_DIR}/data/farm/features.sdl)
    set_tests_properties(netns_${scenario} PROPERTIES LABELS "chaos;netns" SKIP_RETURN_CODE 77
                         TIMEOUT 120 RESOURCE_LOCK netns)
endforeach()

# The service's store under kill -9 (tests/service/): a child process records tiles until it is
# killed at a seeded random moment; every reopen must hold each tile it reported, whole and
# once. The sqlite3 tool checks the file at the end, with no code of ours.
rayfarm_add_test(service_crash_test SOURCES service/store_crash_test.cpp LIBS rayfarm::service
                 LABELS "service;chaos")

# The farm service over a real store with real workers (tests/service/farm_service_test.cpp):
# jobs rendered to the single-process image, a stop and restart that renders nothing twice,
# pause, cancel and a broken job kept apart from the others, the health check over the loop.
rayfarm_add_test(farm_service_test SOURCES service/farm_service_test.cpp farm_test_util.cpp
                 LIBS rayfarm::coordinator rayfarm::service rayfarm::api rayfarm::render
                 rayfarm::scene PkgConfig::HTTPLIB LABELS "service;farm")
add_dependencies(farm_service_test rayfarm-worker)
# rayfarm serve under kill -9 mid-job, restarted on its --state, through its HTTP API.
add_test(NAME serve_survives_kill9
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/service/serve_kill9_test.sh $<TARGET_FILE:rayfarm>
                 ${CMAKE_SOURCE_DIR}/scenes/features/reflection_refraction.sdl)
set_tests_properties(serve_survives_kill9 PROPERTIES LABELS "service;chaos" TIMEOUT 300)

# The dashboard in headless Chromium (tests/web/): against rayfarm serve and a real worker, a job
# watched, paused and resumed from the page and its image read through the API (render), and the
# page's load among 5,000 jobs (many-jobs). They skip, saying why, where Chromium and chromedriver
# are not installed (exit 77); deploy/install-deps.sh installs them. One at a time: many-jobs
# measures the page's load time, which the other's browser and worker would disturb.
foreach(scenario render many-jobs)
    add_test(NAME web_dashboard_${scenario}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard_browser_test.py ${scenario}
                     $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>
                     ${CMAKE_CURRENT_SOURCE_DIR}/data/farm/features.sdl)
    set_tests_properties(web_dashboard_${scenario} PROPERTIES LABELS "web" SKIP_RETURN_CODE 77
                         RESOURCE_LOCK web_browser)
endforeach()
set_tests_properties(web_dashboard_render PROPERTIES TIMEOUT 300)
set_tests_properties(web_dashboard_many-jobs PROPERTIES TIMEOUT 600)

# Every C++ source formatted as .clang-format says (cmake/check_format.sh --fix formats them).
add_test(NAME sources_are_formatted COMMAND bash ${CMAKE_SOURCE_DIR}/cmake/check_format.sh)
set_tests_properties(sources_are_formatted PROPERTIES LABELS "lint")
