#pragma once

#include <cstdint>
#include <string>
#include <zmq.hpp>

#include "proto/rayfarm.pb.h"

namespace rayfarm::worker {

// Carries the render threads' answers to the connection thread, the only one that touches
// the coordinator's socket: each answer is [generation, serialized envelope] over an inproc
// PUSH/PULL pair, forwarded as it is, without a second parse.
class ResultChannel {
public:
    // Binds a private inproc address, so several workers can live in one process.
    explicit ResultChannel(zmq::context_t& context);

    const std::string& address() const { return address_; }
    zmq::socket_t& socket() { return pull_; }  // to poll

    // Reads one waiting answer without blocking; false when none is waiting.
    bool TryReceive(uint64_t* generation, zmq::message_t* envelope);

private:
    zmq::socket_t pull_;
    std::string address_;
};

// A render thread's end of the channel; create it on the thread that sends.
class ResultSender {
public:
    ResultSender(zmq::context_t& context, const ResultChannel& channel);

    void Send(uint64_t generation, const proto::Envelope& envelope);

private:
    zmq::socket_t push_;
    const ResultChannel& channel_;  // names the hand-off to ThreadSanitizer (util/sanitizer.h)
};

}  // namespace rayfarm::worker
