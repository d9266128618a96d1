#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace rayfarm::util {

// Large arrays on transparent huge pages.
//
// The first touch of every fresh 4 KiB page is a page fault. On the virtual machines we
// measure on, one costs about 10 us: touching 64 MiB took 158 ms on small pages and 5 ms on
// huge ones (bench/NOTES.md, change 31). Building the tree over 1.3M triangles touches some
// 250 MB of fresh memory, so the faults were a third of the build. An allocation of 2 MiB or
// more is therefore aligned to 2 MiB and advised as huge-page memory (madvise MADV_HUGEPAGE,
// which Linux honours when transparent huge pages are "always" or "madvise"). Fewer TLB
// misses in the traversal could follow, but on the benchmark's trees none was measurable.
// Where the advice is not taken, the memory is ordinary. Only where the bytes live changes,
// never their values.
inline constexpr size_t kHugePageBytes = size_t(2) << 20;

// At least `bytes` bytes aligned to kHugePageBytes, advised as huge pages; throws
// std::bad_alloc. Freed with FreeHugePages.
void* AllocateHugePages(size_t bytes);
void FreeHugePages(void* memory) noexcept;

template <typename T>
struct HugePageAllocator {
    using value_type = T;

    HugePageAllocator() = default;
    template <typename U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
        const size_t bytes = n * sizeof(T);
        if (bytes >= kHugePageBytes) return static_cast<T*>(AllocateHugePages(bytes));
        return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
    }
    // n is the count allocate was given, so the size tells which of the two made the memory.
    void deallocate(T* memory, size_t n) noexcept {
        if (n * sizeof(T) >= kHugePageBytes) {
            FreeHugePages(memory);
        } else {
            ::operator delete(memory, std::align_val_t(alignof(T)));
        }
    }

    friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) { return true; }
};

// A vector for arrays that may grow to megabytes: a scene's tree and primitives.
template <typename T>
using LargeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace rayfarm::util
