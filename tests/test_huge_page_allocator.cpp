// The engine's large-array allocator: large blocks on 2 MiB boundaries, small ones plain, and
// a vector on it behaves as std::vector does.
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

#include "util/huge_page_allocator.h"

namespace pnsimp {
namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(HugePageAllocator, LargeBlocksAreHugePageAligned) {
    using A = HugePageAllocator<double>;
    A a;
    const std::size_t n = A::threshold / sizeof(double) + 3;  // just over the threshold
    double* p = a.allocate(n);
    EXPECT_EQ(address(p) % A::huge_page, 0u);
    for (std::size_t i = 0; i < n; ++i) p[i] = double(i);  // the whole block is writable
    EXPECT_EQ(p[n - 1], double(n - 1));
    a.deallocate(p, n);
}

TEST(HugePageAllocator, VectorGrowsAndKeepsItsContents) {
    BigVector<std::uint32_t> v;
    const std::size_t n = 3 * (HugePageAllocator<std::uint32_t>::threshold / sizeof(std::uint32_t));
    for (std::size_t i = 0; i < n; ++i) v.push_back(std::uint32_t(i));  // grows through both kinds
    ASSERT_EQ(v.size(), n);
    EXPECT_EQ(address(v.data()) % HugePageAllocator<std::uint32_t>::huge_page, 0u);
    std::uint64_t sum = std::accumulate(v.begin(), v.end(), std::uint64_t(0));
    EXPECT_EQ(sum, std::uint64_t(n) * (n - 1) / 2);
    v.resize(10);
    v.shrink_to_fit();  // back to a small, plain block
    EXPECT_EQ(v[9], 9u);
}

TEST(HugePageAllocator, RefusesImpossibleSizes) {
    HugePageAllocator<double> a;
    EXPECT_THROW((void)a.allocate(std::size_t(-1) / 4), std::bad_alloc);
}

}  // namespace
}  // namespace pnsimp
