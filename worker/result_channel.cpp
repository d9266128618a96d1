#include "worker/result_channel.h"

#include <cstdio>
#include <cstring>
#include <iterator>
#include <optional>
#include <vector>
#include <zmq_addon.hpp>

#include "common/util/check.h"
#include "common/util/sanitizer.h"

namespace rayfarm::worker {

ResultChannel::ResultChannel(zmq::context_t& context) : pull_(context, zmq::socket_type::pull) {
    char address[64];
    std::snprintf(address, sizeof address, "inproc://worker-results-%p", static_cast<void*>(this));
    address_ = address;
    pull_.set(zmq::sockopt::linger, 0);
    pull_.bind(address_);
}

bool ResultChannel::TryReceive(uint64_t* generation, zmq::message_t* envelope) {
    std::vector<zmq::message_t> parts;
    std::optional<size_t> count;
    try {
        count = zmq::recv_multipart(pull_, std::back_inserter(parts), zmq::recv_flags::dontwait);
    } catch (const zmq::error_t&) {
        return false;
    }
    if (!count) return false;
    util::HandOffAcquire(this);
    // Only our own render threads write here: a bad shape is a bug, not hostile input.
    RAYFARM_CHECK(parts.size() == 2 && parts[0].size() == sizeof(uint64_t));
    std::memcpy(generation, parts[0].data(), sizeof *generation);
    *envelope = std::move(parts[1]);
    return true;
}

ResultSender::ResultSender(zmq::context_t& context, const ResultChannel& channel)
    : push_(context, zmq::socket_type::push), channel_(channel) {
    push_.set(zmq::sockopt::linger, 0);
    push_.connect(channel.address());
}

void ResultSender::Send(uint64_t generation, const proto::Envelope& envelope) {
    zmq::message_t frame(envelope.ByteSizeLong());
    envelope.SerializeToArray(frame.data(), int(frame.size()));
    util::HandOffRelease(&channel_);
    push_.send(zmq::buffer(&generation, sizeof generation), zmq::send_flags::sndmore);
    push_.send(frame, zmq::send_flags::none);
}

}  // namespace rayfarm::worker
