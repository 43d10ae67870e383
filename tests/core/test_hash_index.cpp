// The search's state index (src/core/HashIndex.h) against std::map, the oracle, on random keys; the
// linearity of the key hash that lets a child's hash be its parent's plus a per-input delta.
#include "core/HashIndex.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <vector>

namespace
{
    using Key = std::array<long long, 13>;
    using flatlattice::detail::hashDelta;
    using flatlattice::detail::hashMix;
    using flatlattice::detail::hashSum;
    using flatlattice::detail::hashWords;

    Key randomKey(std::mt19937_64 &rng, long long range)
    {
        std::uniform_int_distribution<long long> value(-range, range);
        Key k;
        for (long long &w : k)
            w = value(rng);
        return k;
    }
}  // namespace

// Random keys from a small range (so that many repeat), inserted when new: find() answers as the
// map does for present and absent keys, through every growth of the table.
TEST(HashIndex, FindsWhatAMapFinds)
{
    std::mt19937_64 rng(7);
    flatlattice::detail::HashIndex index;
    std::vector<Key> keys;
    std::map<Key, int> oracle;
    for (int step = 0; step < 60000; ++step)
    {
        const Key k = randomKey(rng, 6);
        const std::uint64_t h = hashWords(k.data(), k.size());
        const int found = index.find(h, [&](int id) { return keys[static_cast<std::size_t>(id)] == k; });
        const auto it = oracle.find(k);
        ASSERT_EQ(found, it == oracle.end() ? -1 : it->second) << step;
        if (found < 0 && step % 3 != 0)  // (some absent keys are only asked for)
        {
            const int id = static_cast<int>(keys.size());
            keys.push_back(k);
            oracle.emplace(k, id);
            index.insert(h, id);
        }
    }
    EXPECT_GT(keys.size(), 20000u);
    for (const auto &entry : oracle)
    {
        const Key &k = entry.first;
        EXPECT_EQ(index.find(hashWords(k.data(), k.size()),
                             [&](int other) { return keys[static_cast<std::size_t>(other)] == k; }),
                  entry.second);
    }
}

// firstWithHash() names the id find() compares first (the search prefetches its state): the first
// inserted under a hash, past other hashes in the probe, and -1 for an absent hash.
TEST(HashIndex, FirstWithHashIsTheFirstInserted)
{
    flatlattice::detail::HashIndex index;
    EXPECT_EQ(index.firstWithHash(5), -1);
    index.reserve(8);  // 16 slots: hashes 5, 21 and 37 share a probe
    index.insert(21, 0);
    index.insert(5, 1);
    index.insert(5, 2);
    index.insert(37, 3);
    EXPECT_EQ(index.firstWithHash(5), 1);
    EXPECT_EQ(index.firstWithHash(21), 0);
    EXPECT_EQ(index.firstWithHash(37), 3);
    EXPECT_EQ(index.firstWithHash(53), -1);
    EXPECT_EQ(index.find(5, [](int id) { return id == 2; }), 2);
    index.prefetch(5);  // (a hint: no effect on the answers)
    EXPECT_EQ(index.firstWithHash(5), 1);
}

// Lattice keys are small integers: distinct keys whose coordinates differ by small amounts get
// distinct hashes (with weights in an arithmetic sequence, keys equal in sum k_i and sum i k_i
// collide: (1, -2, 1, 0, ...) and 0, for one; a search then compared keys along runs of equal hashes).
TEST(HashIndex, SmallKeysDoNotCollide)
{
    std::set<std::uint64_t> hashes;
    std::size_t keys = 0;
    // every key with coordinates in -3..3 in the first four words and in two of the last ones
    for (long long a = -3; a <= 3; ++a)
        for (long long b = -3; b <= 3; ++b)
            for (long long c = -3; c <= 3; ++c)
                for (long long d = -3; d <= 3; ++d)
                    for (long long e = -3; e <= 3; ++e)
                        for (long long f = -3; f <= 3; ++f)
                        {
                            const Key k{a, b, c, d, 0, 0, 0, 0, 0, 0, e, 0, f};
                            hashes.insert(hashWords(k.data(), k.size()));
                            ++keys;
                        }
    EXPECT_EQ(hashes.size(), keys);
    const Key zero{};
    const Key secondDifference{1, -2, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    EXPECT_NE(hashWords(zero.data(), zero.size()), hashWords(secondDifference.data(), secondDifference.size()));
}

// Every id is found although all of them share one hash (the probe runs past equal hashes and asks
// the caller); reserve() keeps what is there.
TEST(HashIndex, EqualHashesAreToldApartByTheCaller)
{
    flatlattice::detail::HashIndex index;
    for (int id = 0; id < 500; ++id)
        index.insert(42, id);
    index.reserve(100000);
    for (int id = 0; id < 500; ++id)
        EXPECT_EQ(index.find(42, [&](int other) { return other == id; }), id);
    EXPECT_EQ(index.find(42, [](int) { return false; }), -1);
    EXPECT_EQ(index.find(43, [](int) { return true; }), -1);
    EXPECT_EQ(flatlattice::detail::HashIndex().find(42, [](int) { return true; }), -1);
}

// hashSum(a + b) = hashSum(a) + hashDelta(b) mod 2^64, so that hashMix of the sum is the hash of
// the summed key; and the hashes of distinct random keys do not collide.
TEST(HashIndex, TheKeyHashIsLinearAndSpreads)
{
    std::mt19937_64 rng(11);
    std::set<std::uint64_t> seen;
    for (int i = 0; i < 20000; ++i)
    {
        const Key a = randomKey(rng, 1000000), b = randomKey(rng, 1000);
        Key sum;
        for (std::size_t w = 0; w < sum.size(); ++w)
            sum[w] = a[w] + b[w];
        EXPECT_EQ(hashSum(sum.data(), sum.size()), hashSum(a.data(), a.size()) + hashDelta(b.data(), b.size()));
        EXPECT_EQ(hashMix(hashSum(sum.data(), sum.size())), hashWords(sum.data(), sum.size()));
        seen.insert(hashWords(a.data(), a.size()));
    }
    EXPECT_EQ(seen.size(), 20000u);
    // keys one unit apart in any word hash apart (the weights are odd)
    Key zero{};
    const std::uint64_t h0 = hashWords(zero.data(), zero.size());
    for (std::size_t w = 0; w < zero.size(); ++w)
    {
        Key k{};
        k[w] = 1;
        EXPECT_NE(hashWords(k.data(), k.size()), h0) << w;
    }
}
