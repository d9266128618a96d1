#pragma once

#include <string>
#include <zmq.hpp>

#include "common/net/curve_key.h"

namespace rayfarm::net {

// CURVE on a farm socket: encryption and mutual authentication over tcp://. Both helpers
// must run before the socket binds or connects.

// The ZAP domain every rayfarm CURVE server names; the authenticator refuses any other.
inline constexpr const char* kZapDomain = "rayfarm";

// Makes `socket` a CURVE server with the coordinator's key pair. Its clients are then vetted
// by the context's ZAP handler (see ZapAuthenticator), which must already be bound and must
// outlive the socket: libzmq 4.3 admits every CURVE client when no handler is bound, unless
// its draft option ZMQ_ZAP_ENFORCE_DOMAIN is honoured, which this sets where it can.
void MakeCurveServer(zmq::socket_t& socket, const CurveKeyPair& serverKeys);

// Makes `socket` a CURVE client with the worker's key pair that talks only to the server
// holding the secret half of `serverKey`: with any other server the handshake fails and no
// message passes either way.
void MakeCurveClient(zmq::socket_t& socket, const CurveKeyPair& clientKeys,
                     const CurveKey& serverKey);

// The name the ZAP handler gave the connection `message` came on (its ZAP User-Id: the
// NAME of the client's NAME.pub); empty when the connection was not vetted by ZAP.
std::string AuthenticatedName(const zmq::message_t& message);

// The ZAP metadata property in which the ZAP handler hands on the client's public key (Z85),
// so that a connection can be checked against the allow-list again after it was admitted.
inline constexpr const char* kAuthenticatedKeyProperty = "X-Curve-Public-Key";

// The client's public key (Z85) of the connection `message` came on; empty when the
// connection was not vetted by ZAP.
std::string AuthenticatedKey(const zmq::message_t& message);

}  // namespace rayfarm::net
