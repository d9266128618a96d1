# The include half of the layering rule, run as a build step before any of our code compiles:
#   cmake -DSOURCE_DIR=<repo> -P cmake/check_layering.cmake
# Every #include "…" of a room's code (tests beside it excepted: *_test.cpp may reach further
# to build their fixtures) must name a header of the room itself or of a room it may include,
# as docs/architecture.md's table says. A violation names the file, line and the rule broken,
# and fails the build.
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/layering_rules.cmake")
rayfarm_read_layering_rules("${SOURCE_DIR}/docs/architecture.md")

set(violations 0)
foreach(room IN LISTS RAYFARM_ROOMS)
    set(folder "${RAYFARM_ROOM_FOLDER_${room}}")
    file(GLOB_RECURSE files RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/${folder}/*.h"
         "${SOURCE_DIR}/${folder}/*.cpp")
    foreach(file IN LISTS files)
        if(file MATCHES "_test\\.cpp$" OR file MATCHES "/testdata/")
            continue()
        endif()
        # A file in a sub-room's folder (common/image/oiio in image) is checked as that room.
        rayfarm_room_of("${file}" owner)
        if(NOT owner STREQUAL room)
            continue()
        endif()
        file(STRINGS "${SOURCE_DIR}/${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
        foreach(line IN LISTS includes)
            string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" header "${line}")
            rayfarm_room_of("${header}" target)
            if(target STREQUAL room)
                continue()
            endif()
            if(target STREQUAL "")
                message(SEND_ERROR "${file}: includes \"${header}\", which is in no room of "
                                   "docs/architecture.md (include from the repository root)")
                math(EXPR violations "${violations} + 1")
            elseif(NOT target IN_LIST RAYFARM_ROOM_MAY_${room})
                string(REPLACE ";" ", " may "${RAYFARM_ROOM_MAY_${room}}")
                message(SEND_ERROR "${file}: includes \"${header}\": ${room} may not include "
                                   "${target} (docs/architecture.md: ${room} may include "
                                   "${may})")
                math(EXPR violations "${violations} + 1")
            endif()
        endforeach()
    endforeach()
endforeach()
if(violations GREATER 0)
    message(FATAL_ERROR "${violations} include(s) break the layering rule")
endif()
