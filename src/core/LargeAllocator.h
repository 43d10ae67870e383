/// @file LargeAllocator.h
/// @brief Internal: the allocator of the search's large arrays (its states, their index, the open
/// list, the shape cache). From 1 MiB on, an array is aligned to 2 MiB and Linux is advised to back
/// it with transparent huge pages (madvise MADV_HUGEPAGE, honoured where the system's setting is
/// "madvise" or "always"): a page fault then brings 2 MiB instead of 4 KiB as an array grows (the
/// window at jerk: 13,054 minor faults in the process instead of 163,276), and the random look-ups
/// miss the TLB less. Smaller arrays, and systems without the advice, use operator new: the
/// search's first room (2,048 states, about 0.6 MB) stays below the threshold, as a huge page costs
/// a small search more than the few small pages it touches (a 256 KiB threshold slowed the
/// corridor's solve by 15-27 %). Contents and results do not depend on it.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace flatlattice::detail
{
    template <class T>
    class LargeAllocator
    {
    public:
        using value_type = T;

        LargeAllocator() = default;
        template <class U>
        LargeAllocator(const LargeAllocator<U> &) noexcept
        {
        }

        T *allocate(std::size_t n)
        {
            // (at most PTRDIFF_MAX less a huge page, so that rounding up to one stays an object size)
            if (n > (static_cast<std::size_t>(std::numeric_limits<std::ptrdiff_t>::max()) - kHugePage) / sizeof(T))
                throw std::bad_array_new_length();
            const std::size_t bytes = n * sizeof(T);
#if defined(MADV_HUGEPAGE)
            if (bytes >= kLarge)
            {
                const std::size_t size = (bytes + kHugePage - 1) / kHugePage * kHugePage;
                void *p = std::aligned_alloc(kHugePage, size);
                if (p == nullptr)
                    throw std::bad_alloc();
                (void)madvise(p, size, MADV_HUGEPAGE);  // advice: where it is refused, small pages serve
                return static_cast<T *>(p);
            }
#endif
            return static_cast<T *>(::operator new(bytes));
        }

        void deallocate(T *p, std::size_t n) noexcept
        {
#if defined(MADV_HUGEPAGE)
            if (n * sizeof(T) >= kLarge)
            {
                std::free(p);
                return;
            }
#endif
            ::operator delete(p);
        }

        friend bool operator==(const LargeAllocator &, const LargeAllocator &) noexcept
        {
            return true;
        }
        friend bool operator!=(const LargeAllocator &, const LargeAllocator &) noexcept
        {
            return false;
        }

    private:
        static constexpr std::size_t kHugePage = std::size_t{2} << 20;
        static constexpr std::size_t kLarge = std::size_t{1} << 20;
    };
}  // namespace flatlattice::detail
