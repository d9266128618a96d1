#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <zmq.hpp>

#include "common/net/authorized_keys.h"
#include "common/net/heartbeat.h"
#include "common/util/status.h"

namespace rayfarm::net {

// The ZAP handler (ZeroMQ RFC 27) of one zmq context: libzmq asks it about every CURVE
// handshake on a socket of that context, and it admits a client only when the client's
// public key is in the allow-list directory (AuthorizedKeys, re-read for every handshake, so
// removing a file revokes that key for its next connection). An admitted connection gets
// the key's NAME as its ZAP User-Id, which libzmq attaches to every message from it
// (AuthenticatedName): the coordinator knows a worker by its key, never by a name the worker
// claims; the client's public key travels with it (AuthenticatedKey), so that AdmittedNow can
// tell the broker which connections a removed file revokes. Every refusal is logged with the
// peer's address and the start of its key.
//
// It runs on a thread of its own with its own REP socket, rather than polled by the broker
// loop, because libzmq holds each handshake until the answer comes: on its own thread the
// answer never waits for the broker's work (assembling tiles, writing files), and the broker
// loop stays as it is. The two share two counters and the allow-list, under a mutex that the
// broker takes only every few seconds (AdmittedNow); the verdict travels to the broker
// through libzmq's message metadata.
//
// What it keeps is bounded: the allow-list (AuthorizedKeys::kMaxKeyFiles), no per-peer state,
// and refusal log lines at most kRefusalLinesPerSecond (the rest are counted in one line).
class ZapAuthenticator {
public:
    static constexpr int kRefusalLinesPerSecond = 20;

    // Reads the allow-list and binds the context's ZAP endpoint before returning, so CURVE
    // server sockets made afterwards are vetted from their first connection. Keep the
    // authenticator alive for as long as those sockets: without a bound handler libzmq 4.3
    // admits every CURVE client. Error when the directory cannot be listed or the context
    // already has a ZAP handler. `alsoAdmitted` (NAME -> key) is admitted besides the
    // directory's keys and checked first: the coordinator's own local workers, whose throw-away
    // key lives only in its private folder and must not be written into the user's allow-list.
    static Expected<std::unique_ptr<ZapAuthenticator>> Start(
        zmq::context_t& context, const std::string& allowListDirectory,
        std::map<std::string, CurveKey> alsoAdmitted = {});
    // Stops the thread and unbinds the endpoint.
    ~ZapAuthenticator();
    ZapAuthenticator(const ZapAuthenticator&) = delete;
    ZapAuthenticator& operator=(const ZapAuthenticator&) = delete;

    // Reads the allow-list directory again and returns every key admitted now (Z85 -> NAME),
    // the in-memory ones included: a connection whose key is missing, or under another
    // NAME, has been revoked. Thread-safe; takes one directory listing.
    std::unordered_map<std::string, std::string> AdmittedNow();

    uint64_t accepted() const { return accepted_.load(std::memory_order_relaxed); }
    uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }

private:
    ZapAuthenticator(zmq::context_t& context, AuthorizedKeys keys,
                     std::map<std::string, CurveKey> alsoAdmitted);
    void Serve();
    // The reply frames after the version and request id: status code, text and user id.
    struct Verdict {
        const char* code;
        const char* text;
        std::string userId;
        std::string key;  // the admitted client's public key (Z85), handed on as metadata
    };
    Verdict Decide(const std::vector<zmq::message_t>& request);
    void LogRefusal(const std::string& line);
    void FlushSuppressedRefusals(Clock::time_point now);

    std::mutex keysMutex_;  // keys_ is read by the handler's thread and by AdmittedNow
    AuthorizedKeys keys_;
    std::map<std::string, CurveKey> alsoAdmitted_;  // NAME -> key, fixed at Start
    zmq::socket_t handler_;       // REP on inproc://zeromq.zap.01, used by thread_ only
    zmq::socket_t stopReceiver_;  // PAIR: one message means stop, used by thread_ only
    zmq::socket_t stopSender_;    // PAIR, used by the destructor
    std::atomic<uint64_t> accepted_{0}, refused_{0};
    Clock::time_point refusalWindowStart_{};
    int refusalLinesInWindow_ = 0;
    uint64_t suppressedRefusals_ = 0;
    std::thread thread_;
};

}  // namespace rayfarm::net
