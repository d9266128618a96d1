#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <zmq.hpp>

#include "common/net/heartbeat.h"

namespace rayfarm::net {

// A connection that finishes the handshake and says nothing holds a file descriptor and
// libzmq's buffers for ever; a thousand of them fill the file table and lock real peers out.
// The gate watches a listening socket's connections through a libzmq monitor and closes those
// that have not introduced themselves (the owner calls Introduced when a hello is accepted on
// one) within a deadline; when more than a bound wait at once, the ones waiting longest are
// closed. A burst of honest workers (a farm reconnecting to a restarted coordinator) must not
// lose its hellos to that bound, so a newcomer is first given a round trip's chance, unless the
// waiting reach a hard bound. Under CURVE the deadline also ends connections stuck before or
// in the handshake.
//
// Connections are known by their file descriptor: the monitor names it (ACCEPTED, DISCONNECTED)
// and libzmq 4.3 attaches it to every message (ZMQ_SRCFD). libzmq reports a connection gone
// before it closes its descriptor, and a connection accepted before its engine reads a byte,
// so whenever a message is in hand, draining the monitor tells the truth about its descriptor:
// Introduced and Closed drain it first. A connection is closed by shutdown(2) of its
// descriptor, which libzmq then sees as the peer hanging up; the socket's inode, noted when it
// was accepted, is checked just before, so a descriptor reused since is never cut.
struct GateRules {
    double introduceWithinSeconds = 5;  // a worker's hello comes within a round trip
    size_t maxWaiting = 64;             // connections not yet introduced, at once...
    double chanceSeconds = 1;           // ...that have waited this long (younger ones may stay)
    size_t hardMaxWaiting = 256;        // connections not yet introduced, at once, whatever age
};

class ConnectionGate {
public:
    struct Counters {
        uint64_t accepted = 0;
        uint64_t introduced = 0;
        uint64_t closedSilent = 0;  // waited past the deadline
        uint64_t closedExcess = 0;  // waited longest when too many were waiting
        uint64_t hungUp = 0;        // introduced, then closed by HangUp
    };

    // Starts watching `socket`; construct it before the socket binds, destroy it before the
    // socket closes. Throws zmq::error_t when libzmq cannot monitor the socket.
    ConnectionGate(zmq::context_t& context, zmq::socket_t& socket, GateRules rules);
    ~ConnectionGate();
    ConnectionGate(const ConnectionGate&) = delete;
    ConnectionGate& operator=(const ConnectionGate&) = delete;

    // Reads the monitor's news (connections opened and gone), then closes the connections
    // waiting past the deadline, the longest waiting beyond maxWaiting among those older than
    // chanceSeconds, and the longest waiting beyond hardMaxWaiting. Afterwards at most
    // hardMaxWaiting wait. Call on every turn of the owner's loop, after the turn's messages (a
    // hello already queued then counts).
    void Update(Clock::time_point now);
    // A hello was accepted on the connection of `fd`: it is a peer now, no longer watched.
    // Descriptors not waiting (-1: a transport without one; a second hello) are ignored.
    void Introduced(int fd, Clock::time_point now);
    // The owner is done with the peer on the introduced connection of `fd` (it went silent,
    // was revoked or made room for another): the connection is closed, so that the peers the
    // owner forgets hold no descriptor, and what it sent since is Closed(). Descriptors not
    // introduced, or gone since, are ignored.
    void HangUp(int fd, Clock::time_point now);
    // Whether a message read from `fd` came on a connection the gate closed: what such a
    // peer sent before its connection went is ignored by the owner.
    bool Closed(int fd, Clock::time_point now);
    // Whether `fd` is a connection still to introduce itself (as of the last news read).
    bool Waiting(int fd) const { return waiting_.count(fd) > 0; }
    size_t waiting() const { return waiting_.size(); }
    const Counters& counters() const { return counters_; }

private:
    struct Newcomer {
        Clock::time_point since;  // when the gate heard of it
        uint64_t arrival;         // order of arrival: equal times still have a longest waiting
        ino_t inode;              // of its socket, to tell a reused descriptor
    };

    void ReadEvents(Clock::time_point now);
    // Closes the longest waiting while more than `bound` of those older than `minimumAge`
    // wait.
    void CloseLongestWaiting(size_t bound, double minimumAge, Clock::time_point now);
    // Shuts the connection down unless its descriptor now holds another file. True if it did.
    bool Close(int fd, const Newcomer& newcomer);

    zmq::socket_t& socket_;
    GateRules rules_;
    zmq::socket_t monitor_;            // PAIR, the other end of libzmq's monitor of socket_
    std::map<int, Newcomer> waiting_;  // fd -> the connection on it, not yet introduced
    std::map<int, Newcomer> peers_;    // fd -> the connection on it, introduced
    std::set<int> closed_;             // shut down by us, not yet reported gone
    uint64_t arrivals_ = 0;
    Counters counters_;
};

}  // namespace rayfarm::net
