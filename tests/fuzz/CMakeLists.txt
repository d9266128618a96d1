# libFuzzer targets, built only in a fuzzing build (the Makefile's `fuzz`: clang-14 with
# -DRAYFARM_FUZZ=ON -DRAYFARM_SANITIZE=address,undefined). Each links only the library it
# fuzzes, so `rayfarm_fuzzers` builds a small part of the project. Each is also a ctest test
# (label `fuzz`) that runs it for FUZZ_SECONDS (default 3, the smoke `make test` runs) on its
# seed corpus, corpus/<name>/; a crash, a hang or a sanitizer report fails the test.
add_custom_target(rayfarm_fuzzers)

function(rayfarm_add_fuzzer name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(fuzz_${name} ${ARG_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS} rayfarm::warnings)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_dependencies(rayfarm_fuzzers fuzz_${name})
    add_test(NAME fuzz_${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/${name})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS "fuzz")
endfunction()

rayfarm_add_fuzzer(sdl SOURCES sdl_parser_fuzzer.cpp LIBS rayfarm::scene)
rayfarm_add_fuzzer(nff SOURCES nff_parser_fuzzer.cpp LIBS rayfarm::scene)
rayfarm_add_fuzzer(obj SOURCES obj_loader_fuzzer.cpp LIBS rayfarm::scene)
rayfarm_add_fuzzer(farm_message SOURCES farm_message_fuzzer.cpp LIBS rayfarm::farm)
