# Bytes between peers, and nothing of what they mean: message framing over cppzmq, heartbeat
# and liveness helpers, hashing of bytes. The farm protocol's meaning lives in common/farm.
rayfarm_add_library(net DEPS rayfarm::proto rayfarm::util cppzmq TEST_LABELS "farm")
