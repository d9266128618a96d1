# Integration tests of the farm: farm == single process byte for byte, fault injection.
# Every test binds loopback/ipc only and stops every process it starts.
file(GLOB farm_test_sources CONFIGURE_DEPENDS farm_*_test.cpp)
if(farm_test_sources)
    rayfarm_add_test(farm_test SOURCES ${farm_test_sources} farm_test_util.cpp
                     LIBS rayfarm::coordinator rayfarm::worker rayfarm::render rayfarm::scene
                     LABELS "farm")
    # The tests start the real worker binary.
    add_dependencies(farm_test rayfarm-worker)
endif()

# Stability tests (tests/stability/, not the farm's): restored after this file was briefly
# overwritten; same target, sources, libraries and label as before.
file(GLOB stability_test_sources CONFIGURE_DEPENDS stability/*_test.cpp)
if(stability_test_sources)
    rayfarm_add_test(stability_test SOURCES ${stability_test_sources} LIBS rayfarm::render
                     LABELS "stability")
endif()

# The rayfarm command end to end (tests/cli/): flags, errors, outputs and exit codes.
rayfarm_add_test(cli_test SOURCES cli/cli_test.cpp
                 LIBS rayfarm::image rayfarm::render nlohmann_json::nlohmann_json
                 LABELS "cli")
add_dependencies(cli_test rayfarm)
