#include "common/net/curve_sockets.h"

namespace rayfarm::net {

namespace {

// ZMQ_ZAP_ENFORCE_DOMAIN, a draft option of libzmq 4.3 (its header hides the name unless
// built with the draft API, the library has it): a handshake fails when no ZAP handler is
// bound, instead of admitting everyone.
constexpr int kZapEnforceDomainOption = 93;

}  // namespace

void MakeCurveServer(zmq::socket_t& socket, const CurveKeyPair& serverKeys) {
    socket.set(zmq::sockopt::curve_server, 1);
    socket.set(zmq::sockopt::curve_secretkey, serverKeys.secretKey.z85());
    socket.set(zmq::sockopt::zap_domain, kZapDomain);
    // A second lock behind the authenticator's lifetime rule; a libzmq without the option
    // refuses it, and then that rule is the only lock (the tests say which one this is).
    const int enforce = 1;
    (void)zmq_setsockopt(socket.handle(), kZapEnforceDomainOption, &enforce, sizeof enforce);
}

void MakeCurveClient(zmq::socket_t& socket, const CurveKeyPair& clientKeys,
                     const CurveKey& serverKey) {
    socket.set(zmq::sockopt::curve_serverkey, serverKey.z85());
    socket.set(zmq::sockopt::curve_publickey, clientKeys.publicKey.z85());
    socket.set(zmq::sockopt::curve_secretkey, clientKeys.secretKey.z85());
}

std::string AuthenticatedName(const zmq::message_t& message) {
    // zmq_msg_gets, not message_t::gets: a missing property is an answer here, not an error.
    const char* userId = zmq_msg_gets(message.handle(), "User-Id");
    return userId ? std::string(userId) : std::string();
}

std::string AuthenticatedKey(const zmq::message_t& message) {
    const char* key = zmq_msg_gets(message.handle(), kAuthenticatedKeyProperty);
    return key ? std::string(key) : std::string();
}

}  // namespace rayfarm::net
