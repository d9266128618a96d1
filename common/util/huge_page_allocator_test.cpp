#include "common/util/huge_page_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace rayfarm::util {
namespace {

uintptr_t Address(const void* p) { return reinterpret_cast<uintptr_t>(p); }

TEST(HugePageAllocator, KeepsEveryElementAsTheVectorGrowsFromSmallToHugePages) {
    LargeVector<uint32_t> values;
    const uint32_t count = uint32_t(3 * kHugePageBytes / sizeof(uint32_t));
    for (uint32_t i = 0; i < count; ++i) values.push_back(i * 2654435761u);
    ASSERT_GE(values.capacity() * sizeof(uint32_t), kHugePageBytes);
    EXPECT_EQ(Address(values.data()) % kHugePageBytes, 0u);
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(values[i], i * 2654435761u) << i;
    values.resize(10);
    values.shrink_to_fit();  // back to the small path: freed by the path that made it
    EXPECT_EQ(values[9], 9 * 2654435761u);
}

TEST(HugePageAllocator, SmallArraysKeepTheirTypesAlignment) {
    struct alignas(64) Wide {
        float lanes[16];
    };
    LargeVector<Wide> small(3);
    EXPECT_EQ(Address(small.data()) % 64, 0u);
    LargeVector<Wide> large(kHugePageBytes / sizeof(Wide) + 1);
    EXPECT_EQ(Address(large.data()) % kHugePageBytes, 0u);
}

// The mapping that holds `address`, as /proc/self/smaps describes it, up to its VmFlags line.
std::string SmapsEntryOf(uintptr_t address) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line, entry;
    bool inside = false;
    while (std::getline(smaps, line)) {
        uintptr_t begin = 0, end = 0;
        char dash = 0;
        std::istringstream range(line);
        if (range >> std::hex >> begin >> dash >> end && dash == '-' && line.find(':') > 20) {
            inside = address >= begin && address < end;
            entry.clear();
        }
        if (inside) {
            entry += line + "\n";
            if (line.rfind("VmFlags:", 0) == 0) return entry;
        }
    }
    return {};
}

TEST(HugePageAllocator, AdvisesLargeArraysAsHugePagesWhereTheKernelHasThem) {
    if (!std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled")) {
        GTEST_SKIP() << "this kernel has no transparent huge pages";
    }
    LargeVector<char> large(kHugePageBytes, 1);
    const std::string entry = SmapsEntryOf(Address(large.data()));
    ASSERT_FALSE(entry.empty()) << "no mapping in /proc/self/smaps holds the array";
    const std::string flags = entry.substr(entry.rfind("VmFlags:"));
    // "hg": the mapping was advised MADV_HUGEPAGE (proc(5)).
    EXPECT_NE(flags.find(" hg"), std::string::npos) << entry;
}

}  // namespace
}  // namespace rayfarm::util
