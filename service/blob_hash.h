#pragma once

#include <string>
#include <string_view>

namespace rayfarm::service {

// The name a bundle's blob is stored and asked for by: SHA-256 of its bytes as 64 lower-case
// hex digits. A cryptographic hash, unlike the FNV-1a that names bundles among a farm's
// workers: the service stores blobs from many people, and an asset "already stored" is not
// sent again, so a forged collision must not let one user's upload stand in for another's.
// (libsodium's crypto_hash_sha256: already on every machine that has libzmq with CURVE.)
std::string BlobHash(std::string_view bytes);

// True when `text` has the shape of a BlobHash (64 lower-case hex digits).
bool IsBlobHash(std::string_view text);

}  // namespace rayfarm::service
