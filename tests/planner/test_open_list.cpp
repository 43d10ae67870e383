// The search's 4-ary open list against std::priority_queue, the oracle, on random pushes and pops.
#include "planner/OpenList.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <queue>
#include <random>
#include <utility>
#include <vector>

namespace
{
    struct ByFirst
    {
        bool operator()(const std::pair<int, int> &a, const std::pair<int, int> &b) const { return a.first < b.first; }
    };
}  // namespace

TEST(OpenList, PopsInTheOrderOfAPriorityQueue)
{
    std::mt19937 rng(17);
    for (int trial = 0; trial < 50; ++trial)
    {
        // distinct keys: a strict total order, so the pop sequences must be equal
        std::vector<int> keys(2000);
        for (std::size_t i = 0; i < keys.size(); ++i)
            keys[i] = static_cast<int>(i);
        std::shuffle(keys.begin(), keys.end(), rng);
        flatlattice::detail::OpenList<int, std::less<int>> heap(trial % 2 == 0 ? 0 : 64);
        std::priority_queue<int, std::vector<int>, std::greater<int>> oracle;
        std::size_t next = 0;
        std::bernoulli_distribution pushing(trial % 3 == 0 ? 0.5 : 0.7);
        while (next < keys.size() || !oracle.empty())
        {
            if (next < keys.size() && (oracle.empty() || pushing(rng)))
            {
                heap.push(keys[next]);
                oracle.push(keys[next]);
                ++next;
            }
            else
            {
                ASSERT_FALSE(heap.empty());
                ASSERT_EQ(heap.top(), oracle.top());
                heap.pop();
                oracle.pop();
            }
            ASSERT_EQ(heap.size(), oracle.size());
        }
        EXPECT_TRUE(heap.empty());
    }
}

TEST(OpenList, TiedEntriesLeaveTogetherAndNoneIsLost)
{
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> priority(0, 20);  // many ties
    flatlattice::detail::OpenList<std::pair<int, int>, ByFirst> heap;
    std::vector<int> seen(3000, 0);
    int id = 0, last = -1;
    for (int round = 0; round < 3000; ++round)
    {
        heap.push({priority(rng) + std::max(last, 0), id++});
        if (round % 3 == 2)
        {
            const auto top = heap.top();
            heap.pop();
            EXPECT_GE(top.first, last);  // priorities pushed are never below the last popped
            last = top.first;
            ++seen[static_cast<std::size_t>(top.second)];
        }
    }
    while (!heap.empty())
    {
        const auto top = heap.top();
        heap.pop();
        EXPECT_GE(top.first, last);
        last = top.first;
        ++seen[static_cast<std::size_t>(top.second)];
    }
    for (int count : seen)
        EXPECT_EQ(count, 1);
}
