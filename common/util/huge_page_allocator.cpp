#include "common/util/huge_page_allocator.h"

#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace rayfarm::util {

void* AllocateHugePages(size_t bytes) {
    // aligned_alloc wants a multiple of the alignment; the rest of the last page is unused.
    const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    if (rounded < bytes) throw std::bad_alloc();
    void* memory = std::aligned_alloc(kHugePageBytes, rounded);
    if (memory == nullptr) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
    // Advice only: where the kernel refuses it (no THP support, "never"), the memory is
    // ordinary pages, and correct either way.
    (void)madvise(memory, rounded, MADV_HUGEPAGE);
#endif
    return memory;
}

void FreeHugePages(void* memory) noexcept { std::free(memory); }

}  // namespace rayfarm::util
