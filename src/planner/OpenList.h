/// @file OpenList.h
/// @brief A 4-ary min-heap for the search's open list (internal).
#pragma once

#include "core/LargeAllocator.h"

#include <cstddef>
#include <utility>
#include <vector>

namespace flatlattice::detail
{
    /// @brief A min-heap of four children per node, moved by holes rather than swaps.
    ///
    /// `less(a, b)` must be a strict weak order; the smallest entry is on top. Against
    /// std::priority_queue (binary, swaps), it halves the levels a removal walks down and writes each
    /// moved entry once. Entries that compare equal may leave in another order than
    /// std::priority_queue's; the search orders its entries by (f, node), which ties only entries of
    /// the same state or the candidates of one parent (the order is deterministic either way).
    template <class T, class Less>
    class OpenList
    {
    public:
        using Storage = std::vector<T, LargeAllocator<T>>;

        explicit OpenList(std::size_t reserved = 0, Less less = Less()) : less_(std::move(less))
        {
            heap_.reserve(reserved);
        }
        bool empty() const { return heap_.empty(); }
        std::size_t size() const { return heap_.size(); }
        const T &top() const { return heap_.front(); }
        void clear() { heap_.clear(); }
        /// Every entry, in no particular order; the list is left empty.
        Storage drain()
        {
            Storage out;
            out.swap(heap_);
            heap_.reserve(out.capacity());
            return out;
        }

        void push(const T &value)
        {
            std::size_t hole = heap_.size();
            heap_.push_back(value);
            while (hole > 0)
            {
                const std::size_t parent = (hole - 1) / kArity;
                if (!less_(value, heap_[parent]))
                    break;
                heap_[hole] = heap_[parent];
                hole = parent;
            }
            heap_[hole] = value;
        }

        /// Removes the top (the heap must not be empty).
        void pop()
        {
            const T last = heap_.back();
            heap_.pop_back();
            const std::size_t n = heap_.size();
            if (n == 0)
                return;
            std::size_t hole = 0;
            for (;;)
            {
                const std::size_t first = kArity * hole + 1;
                if (first >= n)
                    break;
                std::size_t best = first;
                const std::size_t end = first + kArity < n ? first + kArity : n;
                for (std::size_t c = first + 1; c < end; ++c)
                    if (less_(heap_[c], heap_[best]))
                        best = c;
                if (!less_(heap_[best], last))
                    break;
                heap_[hole] = heap_[best];
                hole = best;
            }
            heap_[hole] = last;
        }

    private:
        static constexpr std::size_t kArity = 4;
        Storage heap_;
        Less less_;
    };
}  // namespace flatlattice::detail
