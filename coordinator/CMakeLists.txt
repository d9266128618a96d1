# The farm's coordinator: deals tiles to rayfarm-worker processes and assembles the image.
file(GLOB coordinator_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER coordinator_sources EXCLUDE REGEX "_test\\.cpp$")

add_library(rayfarm_coordinator STATIC ${coordinator_sources})
target_include_directories(rayfarm_coordinator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_coordinator PUBLIC rayfarm::farm rayfarm::net rayfarm::render
                      rayfarm::scene rayfarm::image rayfarm::service rayfarm::util
                      PRIVATE rayfarm::warnings)
add_library(rayfarm::coordinator ALIAS rayfarm_coordinator)
target_link_libraries(rayfarm_coordinator PRIVATE ZLIB::ZLIB)

rayfarm_add_test(journal_test SOURCES journal_test.cpp LIBS rayfarm::coordinator LABELS "farm")
rayfarm_add_test(coordinator_test SOURCES tile_book_test.cpp job_board_test.cpp farm_hello_test.cpp
                 farm_journal_test.cpp verify_test.cpp farm_processes_test.cpp
                 file_budget_test.cpp worker_costs_test.cpp parsed_bundles_test.cpp
                 LIBS rayfarm::coordinator LABELS "farm")
# One translation unit (a unity build): each small farm_*.cpp parsed ZeroMQ, protobuf and the
# job store again (~6 s of CPU apiece); together about a sixth of that, on `make demo`'s path.
# The tracing is in common/render, built as ever, so no image byte can change. A name private
# to one file must not repeat in another.
set_target_properties(rayfarm_coordinator PROPERTIES UNITY_BUILD ${RAYFARM_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE 0)
