#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/util/status.h"

namespace rayfarm::net {

// A CURVE key, public or secret, held as the 40-character Z85 text libzmq takes for
// ZMQ_CURVE_*KEY. Once made it is always a valid key: every constructor checks.
class CurveKey {
public:
    static constexpr size_t kZ85Length = 40;
    static constexpr size_t kBinaryLength = 32;

    // Error when `text` is not exactly 40 Z85 characters that decode to 32 bytes; the
    // message says what is wrong (length, which character) without repeating the text,
    // which may be a secret.
    static Expected<CurveKey> FromZ85(std::string_view text);
    // The 32 raw bytes ZAP hands the authenticator as CURVE credentials.
    static CurveKey FromBinary(const std::array<uint8_t, kBinaryLength>& bytes);

    const std::string& z85() const { return z85_; }
    // The first characters only, for logs: enough to tell keys apart, never a whole secret.
    std::string Abbreviated() const;

    bool operator==(const CurveKey& other) const = default;

private:
    explicit CurveKey(std::string z85) : z85_(std::move(z85)) {}
    std::string z85_;
};

struct CurveKeyPair {
    CurveKey publicKey;
    CurveKey secretKey;
};

// A fresh pair from libzmq's own generator (zmq_curve_keypair); error when libzmq was built
// without CURVE.
Expected<CurveKeyPair> GenerateCurveKeyPair();

// The public half of `secretKey` (zmq_curve_public).
Expected<CurveKey> PublicKeyOf(const CurveKey& secretKey);

}  // namespace rayfarm::net
