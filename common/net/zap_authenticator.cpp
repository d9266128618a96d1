#include "common/net/zap_authenticator.h"

#include <array>
#include <cstring>
#include <iterator>
#include <vector>
#include <zmq_addon.hpp>

#include "common/net/curve_sockets.h"
#include "common/util/log.h"

namespace rayfarm::net {

namespace {

constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
constexpr std::string_view kZapVersion = "1.0";
// RFC 27: version, request id, domain, address, routing id, mechanism, credentials...
constexpr size_t kZapRequestFrames = 7;
constexpr size_t kLoggedTextLength = 64;  // of any peer-chosen text: a peer's bytes are hostile

// A peer-influenced frame as text fit for one log line: truncated and printable only.
std::string Printable(const zmq::message_t& frame) {
    std::string text;
    const auto* bytes = static_cast<const unsigned char*>(frame.data());
    for (size_t i = 0; i < frame.size() && text.size() < kLoggedTextLength; ++i) {
        text += (bytes[i] >= 0x20 && bytes[i] < 0x7f) ? static_cast<char>(bytes[i]) : '?';
    }
    if (frame.size() > kLoggedTextLength) text += "...";
    return text;
}

// A ZAP reply's metadata frame (ZMTP 3 property encoding) with one property: a one-byte name
// length, the name, a four-byte big-endian value length, the value.
zmq::message_t MetadataFrame(std::string_view name, std::string_view value) {
    std::string bytes;
    bytes += static_cast<char>(name.size());
    bytes += name;
    for (int shift = 24; shift >= 0; shift -= 8) {
        bytes += static_cast<char>((value.size() >> shift) & 0xff);
    }
    bytes += value;
    return zmq::message_t(bytes.data(), bytes.size());
}

bool FrameIs(const zmq::message_t& frame, std::string_view text) {
    return frame.size() == text.size() && std::memcmp(frame.data(), text.data(), text.size()) == 0;
}

}  // namespace

Expected<std::unique_ptr<ZapAuthenticator>> ZapAuthenticator::Start(
    zmq::context_t& context, const std::string& allowListDirectory,
    std::map<std::string, CurveKey> alsoAdmitted) {
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(allowListDirectory);
    if (!keys) return keys.status();
    try {
        std::unique_ptr<ZapAuthenticator> authenticator(
            new ZapAuthenticator(context, std::move(*keys), std::move(alsoAdmitted)));
        spdlog::info("authorized workers: {} key(s) in {}", authenticator->keys_.size(),
                     allowListDirectory);
        return authenticator;
    } catch (const zmq::error_t& e) {
        return Status::Error(std::string("cannot start the CURVE authenticator on ") +
                             kZapEndpoint + ": " + e.what() +
                             (e.num() == EADDRINUSE ? " (this context already has one)" : ""));
    }
}

ZapAuthenticator::ZapAuthenticator(zmq::context_t& context, AuthorizedKeys keys,
                                   std::map<std::string, CurveKey> alsoAdmitted)
    : keys_(std::move(keys)),
      alsoAdmitted_(std::move(alsoAdmitted)),
      handler_(context, zmq::socket_type::rep),
      stopReceiver_(context, zmq::socket_type::pair),
      stopSender_(context, zmq::socket_type::pair) {
    for (zmq::socket_t* socket : {&handler_, &stopReceiver_, &stopSender_}) {
        socket->set(zmq::sockopt::linger, 0);
    }
    handler_.bind(kZapEndpoint);
    // A name of its own per authenticator, so several contexts (tests) never collide.
    const std::string stopEndpoint =
        "inproc://rayfarm-zap-stop-" + std::to_string(reinterpret_cast<uintptr_t>(this));
    stopReceiver_.bind(stopEndpoint);
    stopSender_.connect(stopEndpoint);
    thread_ = std::thread([this] { Serve(); });
}

ZapAuthenticator::~ZapAuthenticator() {
    try {
        stopSender_.send(zmq::str_buffer("stop"), zmq::send_flags::none);
    } catch (const zmq::error_t& e) {
        // Cannot happen on a live inproc PAIR; if it did, joining would hang forever.
        RAYFARM_CHECK(false && "cannot stop the ZAP authenticator");
    }
    thread_.join();
}

void ZapAuthenticator::Serve() {
    std::array<zmq::pollitem_t, 2> items{
        {{handler_.handle(), 0, ZMQ_POLLIN, 0}, {stopReceiver_.handle(), 0, ZMQ_POLLIN, 0}}};
    for (;;) {
        // Wake once a second only while a count of unlogged refusals waits to be said.
        const auto timeout = suppressedRefusals_ > 0 ? std::chrono::milliseconds(1000)
                                                     : std::chrono::milliseconds(-1);
        try {
            zmq::poll(items.data(), items.size(), timeout);
        } catch (const zmq::error_t& e) {
            if (e.num() == EINTR) continue;
            spdlog::error("CURVE authenticator: poll failed: {}; no new worker can connect",
                          e.what());
            return;
        }
        FlushSuppressedRefusals(Clock::now());
        if (items[1].revents & ZMQ_POLLIN) return;
        if (!(items[0].revents & ZMQ_POLLIN)) continue;
        std::vector<zmq::message_t> request;
        try {
            (void)zmq::recv_multipart(handler_, std::back_inserter(request),
                                      zmq::recv_flags::dontwait);
        } catch (const zmq::error_t&) {
            continue;
        }
        if (request.empty()) continue;
        const Verdict verdict = Decide(request);
        // A REP socket must answer every request, even one it cannot read, or it stalls.
        std::array<zmq::message_t, 6> reply;
        reply[0] = zmq::message_t(kZapVersion.data(), kZapVersion.size());
        reply[1] = request.size() > 1 ? zmq::message_t(request[1].data(), request[1].size())
                                      : zmq::message_t();
        reply[2] = zmq::message_t(verdict.code, std::strlen(verdict.code));
        reply[3] = zmq::message_t(verdict.text, std::strlen(verdict.text));
        reply[4] = zmq::message_t(verdict.userId.data(), verdict.userId.size());
        reply[5] = verdict.key.empty() ? zmq::message_t()
                                       : MetadataFrame(kAuthenticatedKeyProperty, verdict.key);
        try {
            zmq::send_multipart(handler_, reply);
        } catch (const zmq::error_t& e) {
            spdlog::error("CURVE authenticator: cannot answer libzmq: {}", e.what());
        }
    }
}

ZapAuthenticator::Verdict ZapAuthenticator::Decide(const std::vector<zmq::message_t>& request) {
    if (request.size() < kZapRequestFrames - 1 || !FrameIs(request[0], kZapVersion)) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        LogRefusal("refused a connection: a ZAP request this authenticator cannot read");
        return {"500", "malformed ZAP request", "", ""};
    }
    const zmq::message_t& domain = request[2];
    const std::string address = Printable(request[3]);
    const zmq::message_t& mechanism = request[5];
    if (!FrameIs(mechanism, "CURVE") || request.size() != kZapRequestFrames) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        LogRefusal("refused a " + Printable(mechanism) + " connection from " + address +
                   ": only CURVE clients with an authorized key are admitted");
        return {"400", "CURVE only", "", ""};
    }
    if (!FrameIs(domain, kZapDomain)) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        LogRefusal("refused a connection from " + address + " on the unknown ZAP domain '" +
                   Printable(domain) + "'");
        return {"400", "unknown domain", "", ""};
    }
    const zmq::message_t& credentials = request[6];
    if (credentials.size() != CurveKey::kBinaryLength) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        LogRefusal("refused a connection from " + address + ": CURVE credentials of " +
                   std::to_string(credentials.size()) + " bytes");
        return {"400", "bad credentials", "", ""};
    }
    std::array<uint8_t, CurveKey::kBinaryLength> bytes{};
    std::memcpy(bytes.data(), credentials.data(), bytes.size());
    const CurveKey key = CurveKey::FromBinary(bytes);
    std::optional<std::string> name;
    for (const auto& [admittedName, admittedKey] : alsoAdmitted_) {
        if (admittedKey == key) name = admittedName;
    }
    if (!name) {
        const std::lock_guard<std::mutex> lock(keysMutex_);
        name = keys_.Authorize(key);
    }
    if (!name) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        LogRefusal("refused a worker from " + address + ": key " + key.Abbreviated() +
                   " is not in " + keys_.directory());
        return {"400", "key not authorized", "", ""};
    }
    accepted_.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("admitted worker {} (key {}) from {}", *name, key.Abbreviated(), address);
    return {"200", "OK", *name, key.z85()};
}

std::unordered_map<std::string, std::string> ZapAuthenticator::AdmittedNow() {
    std::unordered_map<std::string, std::string> admitted;
    {
        const std::lock_guard<std::mutex> lock(keysMutex_);
        admitted = keys_.AdmittedNow();
    }
    // The in-memory keys win, as in Decide.
    for (const auto& [name, key] : alsoAdmitted_) admitted[key.z85()] = name;
    return admitted;
}

void ZapAuthenticator::LogRefusal(const std::string& line) {
    const Clock::time_point now = Clock::now();
    FlushSuppressedRefusals(now);
    if (refusalLinesInWindow_ == 0) refusalWindowStart_ = now;
    if (refusalLinesInWindow_ < kRefusalLinesPerSecond) {
        ++refusalLinesInWindow_;
        spdlog::warn("{}", line);
    } else {
        ++suppressedRefusals_;
    }
}

void ZapAuthenticator::FlushSuppressedRefusals(Clock::time_point now) {
    if (refusalLinesInWindow_ == 0 || SecondsBetween(refusalWindowStart_, now) < 1.0) return;
    if (suppressedRefusals_ > 0) {
        spdlog::warn("refused {} more connection(s) in the last second (not logged one by one)",
                     suppressedRefusals_);
    }
    suppressedRefusals_ = 0;
    refusalLinesInWindow_ = 0;
}

}  // namespace rayfarm::net
