#include "common/render/traversal_simd.h"

#include <cstdlib>
#include <cstring>

namespace rayfarm::render {

bool CpuHasAvx() {
#if defined(__x86_64__) || defined(__i386__)
    // libgcc's check includes the OS's support for the AVX state (XGETBV), not only CPUID.
    // The explicit init makes it valid even if called from a static initializer, before
    // libgcc's own constructor has run.
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx");
#else
    return false;
#endif
}

TraversalSimd DefaultTraversalSimd() {
    static const TraversalSimd kDefault = [] {
        const char* requested = std::getenv("RAYFARM_SIMD");
        if (requested != nullptr && std::strcmp(requested, "sse") == 0) return TraversalSimd::kSse;
        return CpuHasAvx() ? TraversalSimd::kAvx : TraversalSimd::kSse;
    }();
    return kDefault;
}

const char* TraversalSimdName(TraversalSimd simd) {
    return simd == TraversalSimd::kAvx ? "avx" : "sse";
}

}  // namespace rayfarm::render
