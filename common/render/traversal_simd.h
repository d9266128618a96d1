#pragma once

namespace rayfarm::render {

// The instructions that test a wide BVH node's children: AVX (eight boxes per operation)
// where the CPU and the operating system support it, else SSE (four). Both compute the same
// IEEE operations per box, so both walk the same tree in the same order to the same hits: the
// choice changes speed, never an image, and a farm may mix machines of either kind.
enum class TraversalSimd { kSse, kAvx };

bool CpuHasAvx();

// AVX where CpuHasAvx(), unless the environment variable RAYFARM_SIMD is "sse" (to measure
// what AVX buys, or to check that both give the same bytes). Read once per process.
TraversalSimd DefaultTraversalSimd();

const char* TraversalSimdName(TraversalSimd simd);

}  // namespace rayfarm::render
