#include "common/net/curve_key.h"

#include <zmq.h>

namespace rayfarm::net {

namespace {

constexpr std::string_view kZ85Alphabet =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";
constexpr size_t kAbbreviatedLength = 8;

}  // namespace

Expected<CurveKey> CurveKey::FromZ85(std::string_view text) {
    if (text.size() != kZ85Length) {
        return Status::Error("a CURVE key is " + std::to_string(kZ85Length) +
                             " Z85 characters, this one has " + std::to_string(text.size()));
    }
    for (size_t i = 0; i < text.size(); ++i) {
        if (kZ85Alphabet.find(text[i]) == std::string_view::npos) {
            return Status::Error("character " + std::to_string(i + 1) +
                                 " of the CURVE key is not a Z85 character");
        }
    }
    // Z85 text can still overflow a 4-byte group ("#####" is above 2^32); libzmq refuses it.
    std::string z85(text);
    std::array<uint8_t, kBinaryLength> bytes{};
    if (zmq_z85_decode(bytes.data(), z85.c_str()) == nullptr) {
        return Status::Error(
            "the CURVE key is not valid Z85 (a group of five characters is too "
            "large)");
    }
    return CurveKey(std::move(z85));
}

CurveKey CurveKey::FromBinary(const std::array<uint8_t, kBinaryLength>& bytes) {
    std::array<char, kZ85Length + 1> z85{};
    RAYFARM_CHECK(zmq_z85_encode(z85.data(), bytes.data(), bytes.size()) != nullptr);
    return CurveKey(std::string(z85.data(), kZ85Length));
}

std::string CurveKey::Abbreviated() const { return z85_.substr(0, kAbbreviatedLength) + "..."; }

Expected<CurveKeyPair> GenerateCurveKeyPair() {
    std::array<char, CurveKey::kZ85Length + 1> publicZ85{}, secretZ85{};
    if (zmq_curve_keypair(publicZ85.data(), secretZ85.data()) != 0) {
        return Status::Error(std::string("libzmq cannot make CURVE keys: ") +
                             zmq_strerror(zmq_errno()) + " (is it built with CURVE support?)");
    }
    Expected<CurveKey> publicKey = CurveKey::FromZ85(publicZ85.data());
    Expected<CurveKey> secretKey = CurveKey::FromZ85(secretZ85.data());
    RAYFARM_CHECK(publicKey.ok() && secretKey.ok());
    return CurveKeyPair{*publicKey, *secretKey};
}

Expected<CurveKey> PublicKeyOf(const CurveKey& secretKey) {
    std::array<char, CurveKey::kZ85Length + 1> publicZ85{};
    if (zmq_curve_public(publicZ85.data(), secretKey.z85().c_str()) != 0) {
        return Status::Error(std::string("libzmq cannot derive a CURVE public key: ") +
                             zmq_strerror(zmq_errno()));
    }
    Expected<CurveKey> publicKey = CurveKey::FromZ85(publicZ85.data());
    RAYFARM_CHECK(publicKey.ok());
    return *publicKey;
}

}  // namespace rayfarm::net
