#pragma once

#include <cstdint>
#include <string>
#include <zmq.hpp>

#include "common/util/status.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::net {

// Every farm message is one proto::Envelope in one frame; a ROUTER sees [routing id, frame].
// These helpers never throw: ZeroMQ errors become `false`, malformed frames a Status.

// Largest message a farm socket accepts (ZMQ_MAXMSGSIZE): a scene bundle with its meshes and
// textures must fit; anything bigger is a broken or hostile peer and is dropped by ZeroMQ.
inline constexpr int64_t kMaxMessageBytes = int64_t(1) << 30;

struct WireCounters {
    uint64_t sent = 0;      // payload bytes handed to ZeroMQ
    uint64_t received = 0;  // payload bytes read, malformed ones included
    uint64_t messagesSent = 0;
    uint64_t messagesReceived = 0;
};

struct Incoming {
    std::string peer;  // the sender's routing id (ROUTER side only)
    // The ZAP User-Id of the sender's connection (AuthenticatedName: its key's NAME under
    // CURVE), empty on a socket without an authenticator. ROUTER side only.
    std::string authenticatedName;
    std::string authenticatedKey;  // and its public key (Z85); empty likewise
    proto::Envelope envelope;
    Status status;  // not ok: the frame is not a usable Envelope (envelope is empty)
    size_t bytes = 0;
    // The file descriptor of the sender's connection (ROUTER side only; -1 when the transport
    // has none), which ConnectionGate knows connections by.
    int sourceFd = -1;
};

// The name of the envelope's body ("tile_result", ...; "empty" when none is set), for logs.
const char* BodyName(const proto::Envelope& envelope);

// Sends on a DEALER without blocking; false when ZeroMQ would block or fails (message dropped:
// the protocol survives lost messages through heartbeats and requeueing).
bool Send(zmq::socket_t& dealer, const proto::Envelope& envelope, WireCounters* counters);
// Sends on a ROUTER to `peer`; a peer that is gone swallows the message.
bool SendTo(zmq::socket_t& router, const std::string& peer, const proto::Envelope& envelope,
            WireCounters* counters);

// Reads one waiting message without blocking: false when nothing is waiting. A frame that
// does not parse, or has the wrong number of parts, comes back with a non-ok status.
bool Receive(zmq::socket_t& dealer, Incoming* incoming, WireCounters* counters);
bool ReceiveFrom(zmq::socket_t& router, Incoming* incoming, WireCounters* counters);

// Options every farm socket gets: LINGER 0 (a dead peer never blocks shutdown) and a
// maximum message size, beyond which ZeroMQ drops the connection before reading the frame
// (a coordinator passes what its render's largest worker message needs).
void ConfigureSocket(zmq::socket_t& socket, int64_t maxMessageBytes = kMaxMessageBytes);

}  // namespace rayfarm::net
