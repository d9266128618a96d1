#include "common/net/framing.h"

#include <iterator>
#include <vector>
#include <zmq_addon.hpp>

#include "common/net/curve_sockets.h"

namespace rayfarm::net {
namespace {

zmq::message_t Encode(const proto::Envelope& envelope) {
    zmq::message_t frame(envelope.ByteSizeLong());
    envelope.SerializeToArray(frame.data(), int(frame.size()));
    return frame;
}

Status Decode(const zmq::message_t& frame, proto::Envelope* envelope) {
    if (frame.size() > size_t(kMaxMessageBytes) ||
        !envelope->ParseFromArray(frame.data(), int(frame.size()))) {
        envelope->Clear();
        return Status::Error("malformed message of " + std::to_string(frame.size()) +
                             " bytes: not a farm Envelope");
    }
    if (envelope->body_case() == proto::Envelope::BODY_NOT_SET) {
        return Status::Error("message of " + std::to_string(frame.size()) +
                             " bytes has no body (a newer protocol?)");
    }
    return Status::Ok();
}

}  // namespace

const char* BodyName(const proto::Envelope& envelope) {
    switch (envelope.body_case()) {
        case proto::Envelope::kHello:
            return "hello";
        case proto::Envelope::kWelcome:
            return "welcome";
        case proto::Envelope::kRefused:
            return "refused";
        case proto::Envelope::kHeartbeat:
            return "heartbeat";
        case proto::Envelope::kCredit:
            return "credit";
        case proto::Envelope::kBundleRequest:
            return "bundle_request";
        case proto::Envelope::kBundle:
            return "bundle";
        case proto::Envelope::kTileJob:
            return "tile_job";
        case proto::Envelope::kTileResult:
            return "tile_result";
        case proto::Envelope::kTileFailed:
            return "tile_failed";
        case proto::Envelope::kGoodbye:
            return "goodbye";
        case proto::Envelope::kRelease:
            return "release";
        case proto::Envelope::kProtocolError:
            return "protocol_error";
        case proto::Envelope::kCancelTile:
            return "cancel_tile";
        case proto::Envelope::BODY_NOT_SET:
            break;
    }
    return "empty";
}

namespace {

// Sends `frame` (after `peer`'s routing frame, on a ROUTER) without blocking and counts it.
// False when ZeroMQ would block or fails; the message is dropped.
bool SendFrame(zmq::socket_t& socket, const std::string* peer, zmq::message_t frame,
               WireCounters* counters) {
    const size_t size = frame.size();
    try {
        if (peer != nullptr && !socket.send(zmq::buffer(*peer),
                                            zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
            return false;
        }
        if (!socket.send(frame, zmq::send_flags::dontwait)) return false;
    } catch (const zmq::error_t&) {
        return false;
    }
    if (counters) {
        counters->sent += size;
        ++counters->messagesSent;
    }
    return true;
}

}  // namespace

bool Send(zmq::socket_t& dealer, const proto::Envelope& envelope, WireCounters* counters) {
    return SendFrame(dealer, nullptr, Encode(envelope), counters);
}

bool SendTo(zmq::socket_t& router, const std::string& peer, const proto::Envelope& envelope,
            WireCounters* counters) {
    return SendFrame(router, &peer, Encode(envelope), counters);
}

namespace {

// Reads every part of one message; false when nothing is waiting.
bool ReceiveParts(zmq::socket_t& socket, std::vector<zmq::message_t>* parts) {
    parts->clear();
    try {
        auto count =
            zmq::recv_multipart(socket, std::back_inserter(*parts), zmq::recv_flags::dontwait);
        return count.has_value() && *count > 0;
    } catch (const zmq::error_t&) {
        return false;
    }
}

void Count(const std::vector<zmq::message_t>& parts, size_t first, Incoming* incoming,
           WireCounters* counters) {
    for (size_t i = first; i < parts.size(); ++i) incoming->bytes += parts[i].size();
    if (counters) {
        counters->received += incoming->bytes;
        ++counters->messagesReceived;
    }
}

}  // namespace

bool Receive(zmq::socket_t& dealer, Incoming* incoming, WireCounters* counters) {
    std::vector<zmq::message_t> parts;
    if (!ReceiveParts(dealer, &parts)) return false;
    *incoming = Incoming{};
    Count(parts, 0, incoming, counters);
    if (parts.size() != 1) {
        incoming->status = Status::Error("message of " + std::to_string(parts.size()) +
                                         " frames; the farm sends one");
        return true;
    }
    incoming->status = Decode(parts[0], &incoming->envelope);
    return true;
}

bool ReceiveFrom(zmq::socket_t& router, Incoming* incoming, WireCounters* counters) {
    std::vector<zmq::message_t> parts;
    if (!ReceiveParts(router, &parts)) return false;
    *incoming = Incoming{};
    incoming->peer = parts[0].to_string();
    incoming->authenticatedName = AuthenticatedName(parts.back());
    incoming->authenticatedKey = AuthenticatedKey(parts.back());
    Count(parts, 1, incoming, counters);
    // Deprecated in libzmq but still served: the one way to tie a message to its connection.
    incoming->sourceFd = zmq_msg_get(parts.back().handle(), ZMQ_SRCFD);
    if (parts.size() != 2) {
        incoming->status = Status::Error("message of " + std::to_string(parts.size() - 1) +
                                         " frames; the farm sends one");
        return true;
    }
    incoming->status = Decode(parts[1], &incoming->envelope);
    return true;
}

void ConfigureSocket(zmq::socket_t& socket, int64_t maxMessageBytes) {
    socket.set(zmq::sockopt::linger, 0);
    socket.set(zmq::sockopt::maxmsgsize, maxMessageBytes);
}

}  // namespace rayfarm::net
