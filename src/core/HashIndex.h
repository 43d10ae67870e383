/// @file HashIndex.h
/// @brief Integer keys hashed, and an index of ids by hash whose keys the caller keeps (internal).
#pragma once

#include "core/LargeAllocator.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace flatlattice::detail
{
    /// The weights of hashDelta(): odd constants with no structure (splitmix64's outputs), so that
    /// two small integer keys get the same sum only by chance (weights in an arithmetic sequence
    /// would make the sum depend on two moments of the key only, sum k_i and sum i k_i, which
    /// lattice keys share by the thousand: every look-up would compare keys along a run).
    constexpr std::size_t kHashWeights = 32;
    constexpr std::array<std::uint64_t, kHashWeights> hashWeights()
    {
        std::array<std::uint64_t, kHashWeights> w{};
        std::uint64_t x = 0x9e3779b97f4a7c15ULL;
        for (std::size_t i = 0; i < kHashWeights; ++i)
        {
            x += 0x9e3779b97f4a7c15ULL;
            std::uint64_t z = x;
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
            w[i] = (z ^ (z >> 31)) | 1ULL;
        }
        return w;
    }

    /// The weighted sum of n <= kHashWeights words that hashWords() mixes, without its constant:
    /// it is linear, so hashSum(a + b) = hashSum(a) + hashDelta(b) (mod 2^64) for keys a, b of n
    /// words.
    inline std::uint64_t hashDelta(const long long *words, std::size_t n)
    {
        static constexpr std::array<std::uint64_t, kHashWeights> kWeights = hashWeights();
        std::uint64_t h = 0;
        for (std::size_t i = 0; i < n; ++i)
            h += static_cast<std::uint64_t>(words[i]) * kWeights[i];
        return h;
    }

    /// The weighted sum of n words that hashWords() mixes.
    inline std::uint64_t hashSum(const long long *words, std::size_t n)
    {
        return 0x9e3779b97f4a7c15ULL + hashDelta(words, n);
    }

    /// murmur3's final mix of a hashSum(): every bit depends on every word.
    inline std::uint64_t hashMix(std::uint64_t h)
    {
        h ^= h >> 33;
        h *= 0xff51afd7ed558ccdULL;
        h ^= h >> 33;
        h *= 0xc4ceb9fe1a85ec53ULL;
        h ^= h >> 33;
        return h;
    }

    /// @brief A 64-bit hash of n integer words.
    ///
    /// Each word is multiplied by its own odd constant (independent products, which do not wait on
    /// each other as the steps of a chained hash do) and the products summed, then murmur3's final
    /// mix makes every bit depend on every word. Two keys collide only if the constants weighted by
    /// their differences sum to 0 mod 2^64.
    inline std::uint64_t hashWords(const long long *words, std::size_t n)
    {
        return hashMix(hashSum(words, n));
    }

    /// @brief Ids by the 64-bit hash of their keys, the keys kept by the caller: open addressing
    /// (linear probing, a power-of-two table grown at half load). find() asks the caller whether
    /// an id with the same hash has the key. Not thread-safe (guard it as its keys are guarded).
    class HashIndex
    {
    public:
        void reserve(std::size_t ids)
        {
            std::size_t size = 16;
            while (size < 2 * ids)
                size *= 2;
            if (size > slots_.size())
                rebuild(size);
        }
        /// The id with this hash for which matches(id) holds, or -1.
        template <class Matches>
        int find(std::uint64_t hash, Matches &&matches) const
        {
            if (slots_.empty())
                return -1;
            for (std::size_t i = hash & mask_;; i = (i + 1) & mask_)
            {
                const Slot &slot = slots_[i];
                if (slot.id < 0)
                    return -1;
                if (slot.hash == hash && matches(slot.id))
                    return slot.id;
            }
        }
        /// Prefetches the table's slot for `hash` (a find() of it soon then waits on no memory).
        void prefetch(std::uint64_t hash) const
        {
            if (!slots_.empty())
                __builtin_prefetch(&slots_[hash & mask_]);
        }
        /// The first id stored under `hash` (whose key find() compares first), or -1.
        int firstWithHash(std::uint64_t hash) const
        {
            return find(hash, [](int) { return true; });
        }
        /// Adds `id` (whose key is not present yet) under `hash`.
        void insert(std::uint64_t hash, int id)
        {
            if (2 * (count_ + 1) > slots_.size())
                rebuild(std::max<std::size_t>(16, 2 * slots_.size()));
            place(hash, id);
            ++count_;
        }

    private:
        struct Slot
        {
            std::uint64_t hash;
            int id;  // -1: empty
        };
        void place(std::uint64_t hash, int id)
        {
            std::size_t i = hash & mask_;
            while (slots_[i].id >= 0)
                i = (i + 1) & mask_;
            slots_[i] = {hash, id};
        }
        void rebuild(std::size_t size)
        {
            std::vector<Slot, LargeAllocator<Slot>> old(size, Slot{0, -1});
            old.swap(slots_);
            mask_ = size - 1;
            for (const Slot &slot : old)
                if (slot.id >= 0)
                    place(slot.hash, slot.id);
        }
        std::vector<Slot, LargeAllocator<Slot>> slots_;
        std::size_t mask_ = 0, count_ = 0;
    };
}  // namespace flatlattice::detail
