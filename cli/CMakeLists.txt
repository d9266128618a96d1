# The rayfarm command: one file per verb (render, compare, convert, trade, keygen, bundle, serve), the
# progress bar and the closing summary. The verbs parse flags and call the libraries; they
# hold no rendering, farm or study logic of their own.
# The render settings' flags are a library of their own so that a test can parse them exactly
# as the command does (render_setting_flags_test.cpp).
add_library(rayfarm_cli_setting_flags STATIC render_setting_flags.cpp)
target_include_directories(rayfarm_cli_setting_flags PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_cli_setting_flags PUBLIC rayfarm::settings rayfarm::render
                      rayfarm::scene CLI11::CLI11 PRIVATE rayfarm::warnings)
rayfarm_add_test(cli_setting_flags_test SOURCES render_setting_flags_test.cpp
                 LIBS rayfarm_cli_setting_flags rayfarm::farm rayfarm::scene)
# What `rayfarm submit` sends, against the server's own submission check.
rayfarm_add_test(cli_submission_test SOURCES submission_request_test.cpp submission_request.cpp
                 LIBS rayfarm_cli_setting_flags rayfarm::api rayfarm::farm)
# Who a job names as its owner when --owner is not given.
rayfarm_add_test(cli_default_owner_test SOURCES default_owner_test.cpp default_owner.cpp
                 LIBS rayfarm::util)

file(GLOB rayfarm_cli_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER rayfarm_cli_sources EXCLUDE REGEX "(_test|render_setting_flags)\\.cpp$")
add_executable(rayfarm ${rayfarm_cli_sources})
target_link_libraries(rayfarm PRIVATE rayfarm_cli_setting_flags rayfarm::coordinator rayfarm::service
                      rayfarm::api
                      rayfarm::trade rayfarm::net rayfarm::render rayfarm::scene rayfarm::image
                      rayfarm::util rayfarm::api PkgConfig::HTTPLIB CLI11::CLI11
                      nlohmann_json::nlohmann_json rayfarm::warnings)
target_compile_definitions(rayfarm PRIVATE RAYFARM_VERSION="${PROJECT_VERSION}"
                           RAYFARM_GIT_REV="${RAYFARM_GIT_REV}")
# One translation unit for the verbs (a unity build): each verb's file alone parsed CLI11 and
# compiled its inline code again, ~9 s of CPU for a 60-line file; together they take about a
# tenth of the CPU time, which is most of `make demo`'s build. No pixel is computed here, so
# no image byte can change. A name private to one verb's file must not repeat in another.
set_target_properties(rayfarm PROPERTIES UNITY_BUILD ${RAYFARM_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE 0)
