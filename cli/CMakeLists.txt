# The rayfarm command: one file per verb (render, compare, convert, trade, keygen), the
# progress bar and the closing summary. The verbs parse flags and call the libraries; they
# hold no rendering, farm or study logic of their own.
file(GLOB rayfarm_cli_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER rayfarm_cli_sources EXCLUDE REGEX "_test\\.cpp$")
add_executable(rayfarm ${rayfarm_cli_sources})
target_link_libraries(rayfarm PRIVATE rayfarm::coordinator rayfarm::trade rayfarm::net
                      rayfarm::render rayfarm::scene rayfarm::image rayfarm::util CLI11::CLI11
                      nlohmann_json::nlohmann_json rayfarm::warnings)
target_compile_definitions(rayfarm PRIVATE RAYFARM_VERSION="${PROJECT_VERSION}"
                           RAYFARM_GIT_REV="${RAYFARM_GIT_REV}")
