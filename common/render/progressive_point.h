#pragma once

#include <cstdint>

#include "common/util/rng.h"

namespace rayfarm::render {

// The point of [0, 1)^2 that pass `pass` of an adaptive pixel takes for one decision of one
// sample, given the hash bits that decision draws (adaptive_sampling.h). Pass 0 takes
// util::ToUniform2(bits), the uniform render's number, bit for bit. Later passes walk an
// Owen-scrambled Sobol (0,2)-sequence with a shuffled index (Burley, "Practical Hash-based
// Owen Scrambling", JCGT 2020), shifted so that its first point is pass 0's: the first 2^m
// passes of a decision form a (0,m,2)-net, one point in each of 2^m equal boxes of every
// shape. So a cell's jitter, and a light, gloss or translucency stratum, is itself stratified
// from pass to pass instead of sampled anew: four passes of a 2x2 grid are stratified like a
// 4x4 grid. Seeds come from the bits, so different decisions are not correlated.
class ProgressivePoint {
public:
    static util::Uniform2 Get(uint64_t bits, uint32_t pass) {
        if (pass == 0) return util::ToUniform2(bits);
        const uint64_t seeds = util::Mix64(bits);
        const uint32_t indexSeed = uint32_t(seeds);
        const uint32_t xSeed = uint32_t(seeds >> 32);
        const uint32_t ySeed = util::HashCombine(seeds, 0x79) >> 32;
        // The shuffle maps passes 0 .. 2^m - 1 onto an aligned block of 2^m indices; kept in
        // the low 12 bits (the most passes a pixel can take is 4,096), the block stays aligned
        // and the Sobol loop short.
        const uint32_t first = NestedUniformScramble(0, indexSeed) & kIndexMask;
        const uint32_t index = NestedUniformScramble(pass, indexSeed) & kIndexMask;
        // The digital shift that puts pass 0 on ToUniform2's point keeps the net.
        const uint32_t x = (NestedUniformScramble(SobolFirst(index), xSeed) ^
                            NestedUniformScramble(SobolFirst(first), xSeed)) >>
                           8;
        const uint32_t y = (NestedUniformScramble(SobolSecond(index), ySeed) ^
                            NestedUniformScramble(SobolSecond(first), ySeed)) >>
                           8;
        const uint32_t u = x ^ uint32_t((bits >> 40) & 0xffffff);
        const uint32_t v = y ^ uint32_t((bits >> 8) & 0xffffff);
        return {float(u) * (1.0f / 16777216.0f), float(v) * (1.0f / 16777216.0f)};
    }

private:
    static constexpr uint32_t kIndexMask = (1u << 12) - 1;
    static constexpr uint32_t ReverseBits(uint32_t x) {
        x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
        x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
        x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
        x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
        return (x >> 16) | (x << 16);
    }
    // Laine and Karras' hash, in which each bit depends only on the bits below it.
    static constexpr uint32_t LaineKarras(uint32_t x, uint32_t seed) {
        x += seed;
        x ^= x * 0x6c50b47cu;
        x ^= x * 0xb82f1e52u;
        x ^= x * 0xc7afe638u;
        x ^= x * 0x8d22f6e6u;
        return x;
    }
    // Owen scrambling of a 32-bit fraction: each bit flipped by a hash of the bits above it.
    static constexpr uint32_t NestedUniformScramble(uint32_t x, uint32_t seed) {
        return ReverseBits(LaineKarras(ReverseBits(x), seed));
    }
    static constexpr uint32_t SobolFirst(uint32_t i) { return ReverseBits(i); }
    static constexpr uint32_t SobolSecond(uint32_t i) {
        uint32_t r = 0;
        for (uint32_t v = 1u << 31; i != 0; i >>= 1, v ^= v >> 1) {
            if (i & 1) r ^= v;
        }
        return r;
    }
};

}  // namespace rayfarm::render
