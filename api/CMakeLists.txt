# The service's HTTP API (api/http_api.h): JSON over HTTP for jobs, blobs, images, workers,
# Server-Sent Events and Prometheus metrics, on the JobStore and the FarmStatusBoard. The
# encodings beside it (settings and jobs as JSON, a submission's checks, an image from recorded
# tiles) are what the client verbs of cli/ share with the server. cpp-httplib stays private:
# the headers need none of it.
file(GLOB api_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER api_sources EXCLUDE REGEX "_test(_util)?\\.cpp$")
file(GLOB api_tests CONFIGURE_DEPENDS *_test.cpp *_test_util.cpp)

add_library(rayfarm_api STATIC ${api_sources})
target_include_directories(rayfarm_api PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_api PUBLIC rayfarm::service rayfarm::farm rayfarm::proto
                      rayfarm::render rayfarm::scene rayfarm::image rayfarm::settings
                      rayfarm::util rayfarm::web nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::HTTPLIB rayfarm::warnings)
add_library(rayfarm::api ALIAS rayfarm_api)
# The Software tag of an image names the build, as `rayfarm render` writes it.
set_source_files_properties(output_image.cpp PROPERTIES COMPILE_DEFINITIONS
                            "RAYFARM_VERSION=\"${PROJECT_VERSION}\";RAYFARM_GIT_REV=\"${RAYFARM_GIT_REV}\"")

# The tests talk to a real server on 127.0.0.1 through cpp-httplib's client.
rayfarm_add_test(api_test SOURCES ${api_tests} LIBS rayfarm::api PkgConfig::HTTPLIB
                 LABELS "api")
# The OpenAPI description the test holds the server to.
target_compile_definitions(api_test PRIVATE RAYFARM_OPENAPI="${CMAKE_SOURCE_DIR}/docs/openapi.json")
# One translation unit (a unity build): each file parsed nlohmann/json and protobuf again;
# together about a quarter of the CPU time, on `make demo`'s path. No pixel is computed here.
# A name private to one file must not repeat in another.
set_target_properties(rayfarm_api PROPERTIES UNITY_BUILD ${RAYFARM_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE 0)
