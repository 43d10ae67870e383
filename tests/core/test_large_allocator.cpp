// The search's allocator for its large arrays (src/core/LargeAllocator.h): vectors that grow from
// small to far past the huge-page threshold keep their contents, large blocks are aligned to huge
// pages where the advice exists, and the open list built on it pops as a priority queue does.
#include "core/LargeAllocator.h"
#include "planner/OpenList.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <new>
#include <queue>
#include <random>
#include <vector>

using flatlattice::detail::LargeAllocator;

TEST(LargeAllocator, VectorsGrowingPastTheThresholdKeepTheirContents)
{
    // 24-byte elements to 48 MiB, one at a time (every reallocation: small to small, small to
    // large, large to large), then shrunk and grown again
    struct Item
    {
        std::uint64_t a, b, c;
    };
    std::vector<Item, LargeAllocator<Item>> v;
    for (std::uint64_t i = 0; i < (std::uint64_t{48} << 20) / sizeof(Item); ++i)
        v.push_back({i, ~i, i * 7});
    for (std::uint64_t i = 0; i < v.size(); i += 997)
        ASSERT_TRUE(v[i].a == i && v[i].b == ~i && v[i].c == i * 7) << i;
    v.resize(1000);
    v.shrink_to_fit();
    v.resize(std::size_t{3} << 20, Item{1, 2, 3});
    EXPECT_EQ(v[999].a, 999u);
    EXPECT_EQ(v.back().c, 3u);
}

TEST(LargeAllocator, LargeBlocksAreAlignedToHugePages)
{
    LargeAllocator<double> allocator;
    double *small = allocator.allocate(1000);
    double *large = allocator.allocate((std::size_t{5} << 20) / sizeof(double));
#if defined(MADV_HUGEPAGE)
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large) % (std::uintptr_t{2} << 20), 0u);
#endif
    large[0] = 1.0;
    large[(std::size_t{5} << 20) / sizeof(double) - 1] = 2.0;
    small[999] = 3.0;
    allocator.deallocate(large, (std::size_t{5} << 20) / sizeof(double));
    allocator.deallocate(small, 1000);
    volatile std::size_t tooMany = std::numeric_limits<std::size_t>::max() / 4;  // (not folded into a constant)
    EXPECT_THROW(allocator.allocate(tooMany), std::bad_array_new_length);
}

TEST(LargeAllocator, AnOpenListOfMillionsPopsInAPriorityQueuesOrder)
{
    // 2 million entries (32 MiB of heap) against std::priority_queue, the oracle
    flatlattice::detail::OpenList<double, std::less<double>> open;
    std::priority_queue<double, std::vector<double>, std::greater<double>> oracle;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> value(0.0, 1.0);
    for (int i = 0; i < 2000000; ++i)
    {
        const double x = value(rng);
        open.push(x);
        oracle.push(x);
    }
    for (int i = 0; i < 2000000; ++i)
    {
        ASSERT_EQ(open.top(), oracle.top()) << i;
        open.pop();
        oracle.pop();
    }
    EXPECT_TRUE(open.empty());
}
