# The farm service's durable state (service/job_store.h): jobs, their history, bundle blobs and
# accepted tiles in one SQLite file. SQLite and libsodium stay private: the header needs neither.
file(GLOB service_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER service_sources EXCLUDE REGEX "_test\\.cpp$")
file(GLOB service_tests CONFIGURE_DEPENDS *_test.cpp)

add_library(rayfarm_service STATIC ${service_sources})
target_include_directories(rayfarm_service PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_service PUBLIC rayfarm::util
                      PRIVATE SQLite::SQLite3 PkgConfig::SODIUM rayfarm::warnings)
add_library(rayfarm::service ALIAS rayfarm_service)

# The tests build old and damaged databases with SQLite's own API.
rayfarm_add_test(service_test SOURCES ${service_tests} LIBS rayfarm::service SQLite::SQLite3
                 LABELS "service")
