# The farm protocol's meaning, between the bytes of common/net and the services: scene bundles
# (building, hashing), the tile key, protobuf <-> render conversions and their validation, the
# protocol version and build id. Coordinator and worker share it; common/net never sees it.
rayfarm_add_library(farm DEPS rayfarm::net rayfarm::proto rayfarm::render rayfarm::scene
                    rayfarm::settings rayfarm::util TEST_LABELS "farm")
# Peers compare build ids: two builds can round differently, so the farm warns about a mix.
set_source_files_properties(protocol.cpp PROPERTIES
                            COMPILE_DEFINITIONS RAYFARM_GIT_REV="${RAYFARM_GIT_REV}")
