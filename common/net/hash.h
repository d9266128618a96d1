#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace rayfarm::net {

// 64-bit FNV-1a (Fowler, Noll, Vo; http://www.isthe.com/chongo/tech/comp/fnv/): offset basis
// 14695981039346656037, prime 1099511628211, xor then multiply per byte. Not a cryptographic
// hash: it names things among peers that trust each other (scene bundles in a worker's cache,
// where an accidental collision among a handful of bundles has odds around 2^-60).
class Fnv1a64 {
public:
    void Update(std::string_view bytes) {
        for (unsigned char c : bytes) {
            state_ ^= c;
            state_ *= kPrime;
        }
    }
    // Length-prefixes `bytes` so that concatenated fields cannot be confused ("ab"+"c" vs
    // "a"+"bc").
    void UpdateField(std::string_view bytes);
    uint64_t digest() const { return state_; }

private:
    static constexpr uint64_t kPrime = 1099511628211ull;
    uint64_t state_ = 14695981039346656037ull;
};

}  // namespace rayfarm::net
