#pragma once

#include <cstdint>

namespace rayfarm::util {

// Counter-based randomness: every random number in a render is a pure function of
// (seed, pixel, sample, dimension), so a sample's value never depends on which thread,
// tile or worker computed it, nor on what was computed before it.

// A 64-bit finaliser with good avalanche (the constants of splitmix64 / Stafford's Mix13).
constexpr uint64_t Mix64(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return x;
}

constexpr uint64_t HashCombine(uint64_t h, uint64_t v) {
    return Mix64(h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2)));
}

// Which random decision a number feeds (the `dimension` below) is named in one registry:
// render::Decision (common/render/decision.h).

// The key of one camera sample. All decisions along its path derive from it.
struct SampleKey {
    uint64_t seed;
    uint32_t pixelX, pixelY;
    uint32_t sample;  // index of the sub-pixel cell, 0 .. N*N-1
};

// The part of HashKey that depends on the seed and the pixel only: a caller that hashes many
// keys of one pixel (every sample and decision of it) makes it once.
constexpr uint64_t PixelHash(uint64_t seed, uint32_t pixelX, uint32_t pixelY) {
    return HashCombine(Mix64(seed ^ 0x5851f42d4c957f2dULL), (uint64_t(pixelY) << 32) | pixelX);
}

constexpr uint64_t HashKeyOfPixel(uint64_t pixelHash, uint32_t sample, uint64_t dimension,
                                  uint64_t index) {
    return HashCombine(HashCombine(HashCombine(pixelHash, sample), dimension), index);
}

constexpr uint64_t HashKey(const SampleKey& key, uint64_t dimension, uint64_t index) {
    return HashKeyOfPixel(PixelHash(key.seed, key.pixelX, key.pixelY), key.sample, dimension,
                          index);
}

// A float uniformly in [0, 1) from the top 24 bits of a hash.
constexpr float ToUnitFloat(uint64_t bits) { return float(bits >> 40) * (1.0f / 16777216.0f); }

// Two independent uniform floats in [0, 1).
struct Uniform2 {
    float u, v;
};
constexpr Uniform2 ToUniform2(uint64_t bits) {
    return {float((bits >> 40) & 0xffffff) * (1.0f / 16777216.0f),
            float((bits >> 8) & 0xffffff) * (1.0f / 16777216.0f)};
}

}  // namespace rayfarm::util
