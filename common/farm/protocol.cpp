#include "common/farm/protocol.h"

#include <unistd.h>

#include <array>

#ifndef RAYFARM_GIT_REV
#define RAYFARM_GIT_REV "unknown"
#endif

namespace rayfarm::farm {

std::string BuildId() { return RAYFARM_GIT_REV; }

std::string MathVariant() {
#if defined(__x86_64__)
    __builtin_cpu_init();
    return __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2") ? "fma" : "sse2";
#else
    return "generic";
#endif
}

std::string HostName() {
    std::array<char, 256> name{};
    if (gethostname(name.data(), name.size() - 1) != 0) return "unknown";
    return std::string(name.data());
}

}  // namespace rayfarm::farm
