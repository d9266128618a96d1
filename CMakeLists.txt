cmake_minimum_required(VERSION 3.25)
project(rayfarm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for make tidy
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()
# Same scene + settings must give the same bytes on every machine of a farm: no fused
# multiply-adds chosen by the compiler, no fast-math, and a portable instruction set.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -g1 -DNDEBUG")  # RAYFARM_CHECK stays on regardless
add_compile_options(-ffp-contract=off -fno-fast-math)

# Sanitized builds, each in a build folder of its own (`make tsan`, `make fuzz`): every target of
# ours is instrumented, so a race or an overflow in any library shows in the tests that use it.
# RAYFARM_SANITIZE is what -fsanitize= takes: "thread", or "address,undefined". UBSan stops at
# its first report (no recover), so undefined behaviour fails a test or a fuzzer like a crash.
set(RAYFARM_SANITIZE "" CACHE STRING "Build with -fsanitize=VALUE: thread, or address,undefined")
# The libFuzzer targets of tests/fuzz (clang only); they are built only in such a build.
option(RAYFARM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with RAYFARM_SANITIZE)" OFF)
if(RAYFARM_SANITIZE)
    add_compile_options(-fsanitize=${RAYFARM_SANITIZE} -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=${RAYFARM_SANITIZE})
endif()
if(RAYFARM_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "RAYFARM_FUZZ needs clang (libFuzzer): configure with "
                            "-DCMAKE_CXX_COMPILER=clang++-14")
    endif()
    # Coverage feedback from every library the targets call, not only from the targets.
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# cli/, coordinator/ and api/ compile as one translation unit each (see their CMakeLists):
# the same headers parsed once, not once a file. `make tidy` turns it off so that clang-tidy
# finds every file in compile_commands.json.
option(RAYFARM_UNITY_BUILD "Compile cli/, coordinator/, api/ and worker/ as one translation unit each" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Executables find run-time modules (common/image/oiio) in ../lib: build/bin and build/tests
# find build/lib, an installed bin/ finds the lib/ beside it.
set(CMAKE_BUILD_RPATH "\$ORIGIN/../lib")
set(CMAKE_INSTALL_RPATH "\$ORIGIN/../lib")

# Every dependency of the design, found once (see deploy/install-deps.sh for the packages).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)  # its CMake config is broken on Debian 12
find_package(cppzmq REQUIRED)
find_package(Protobuf REQUIRED)
find_package(glm REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)  # CMake's FindPNG: PNG::PNG with zlib
find_package(ZLIB REQUIRED)  # the journal's record checksums (CRC-32)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)  # the service's state (service/): CMake's module, SQLite::SQLite3
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)  # the service's blob hashes (SHA-256)
# The service's HTTP API and its client verbs (api/, cli/). Debian builds cpp-httplib as a
# library and ships no CMake config, only its pkg-config file (which carries the defines its
# header must be compiled with, to match the library's layout).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# One warning list for every target of ours.
add_library(rayfarm_warnings INTERFACE)
target_compile_options(rayfarm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wimplicit-fallthrough)
# (-Wnull-dereference is left out: g++ 12 reports false positives inside libstdc++ when it
# inlines CLI11 string code.)
add_library(rayfarm::warnings ALIAS rayfarm_warnings)

# The dependency rule of docs/architecture.md, held by the build. Every target of ours links
# rayfarm::warnings, so through it every one waits for the include check: an include that
# breaks the rule fails the build before anything compiles, naming the file and the rule.
# (The link half runs at the end of this file, once every target exists.)
include(cmake/layering_rules.cmake)
rayfarm_read_layering_rules(${CMAKE_SOURCE_DIR}/docs/architecture.md)
add_custom_target(rayfarm_layering
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                          -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake
                  COMMENT "Checking every include against docs/architecture.md" VERBATIM)
add_dependencies(rayfarm_warnings rayfarm_layering)

# A build id that farm peers compare: builds that differ can round differently.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE RAYFARM_GIT_REV OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RAYFARM_GIT_REV)
    set(RAYFARM_GIT_REV "unknown")
endif()

enable_testing()
include(GoogleTest)

# Registers a GoogleTest binary from sources beside the code they test.
function(rayfarm_add_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock rayfarm::warnings)
    target_compile_definitions(${name} PRIVATE RAYFARM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               RAYFARM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS "${ARG_LABELS}")
endfunction()

# One library per folder of common/: every *.cpp of the folder but the *_test.cpp, which form
# the folder's test binary <name>_test. Globbed so that adding a file needs no edit.
function(rayfarm_add_library name)
    cmake_parse_arguments(ARG "" "" "DEPS;TEST_LABELS" ${ARGN})
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
    list(FILTER sources EXCLUDE REGEX "_test\\.cpp$")
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
    add_library(rayfarm_${name} STATIC ${sources})
    target_include_directories(rayfarm_${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(rayfarm_${name} PUBLIC ${ARG_DEPS} PRIVATE rayfarm::warnings)
    add_library(rayfarm::${name} ALIAS rayfarm_${name})
    if(tests)
        rayfarm_add_test(${name}_test SOURCES ${tests} LIBS rayfarm::${name} LABELS "${ARG_TEST_LABELS}")
    endif()
endfunction()

add_subdirectory(common)
if(RAYFARM_SANITIZE)
    # clang links a sanitizer's runtime into the executables only, so the image module's calls
    # into it resolve when the module is loaded: its --no-undefined cannot hold in such a build.
    target_link_options(rayfarm_image_oiio PRIVATE -Wl,-z,undefs)
endif()
add_subdirectory(proto)
add_subdirectory(service)
add_subdirectory(web)
add_subdirectory(api)
add_subdirectory(trade)
add_subdirectory(coordinator)
add_subdirectory(cli)
add_subdirectory(worker)
add_subdirectory(tests)
add_subdirectory(bench)
if(RAYFARM_FUZZ)
    add_subdirectory(tests/fuzz)
endif()

rayfarm_check_layering_links()
