/// @file CheckAhead.h
/// @brief Internal: the search's candidate checks run ahead on worker threads (`threads`).
#pragma once

#include "flatlattice/core/Types.h"

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace flatlattice::detail
{
    /// @brief Verdicts of candidate checks, computed ahead by worker threads or by the search.
    ///
    /// The search gives each candidate it queues unchecked a slot, and submits the candidates of
    /// each expansion (their parent's state, inputs and slots), in the order it expects to reach
    /// them. Workers take the newest expansion first and its candidates from the last, claim a
    /// slot that is still pending and store the verdict; the search, reaching the candidates from
    /// the first, meets them halfway. When the search needs a candidate's verdict, take() returns
    /// the one stored, or computes it on the search's thread when the slot is pending (claimed
    /// then) or a worker is still computing it (the search does not wait). The verdict is a
    /// function of the parent's state, the input and the inside flag alone (the check must be
    /// thread-safe), so whoever computes it, the search sees the verdicts of one thread. Expansions
    /// not taken up before kMaxQueued newer ones are dropped: their candidates are checked by the
    /// search when it reaches them.
    ///
    /// Besides the checks, the search may post() one task at a time (its analytic expansion), which
    /// a worker runs before any further check, and finish() it: run it on the search's thread when
    /// no worker has started it, else wait for the worker's end of it.
    ///
    /// The search's thread calls everything but the check and the task; workers run from the first
    /// submit() or post() until stop() (and again from the next).
    class CheckAhead
    {
    public:
        /// The check: the candidate of `control` from `parent`; its verdict as a small number.
        using Check = std::function<std::uint8_t(const FlatState &parent, int control, bool inside)>;
        static constexpr std::uint32_t kNoSlot = 0xffffffffu;
        /// One candidate of an expansion (an expansion's items come in the order the search
        /// expects to reach them).
        struct Item
        {
            std::uint32_t slot;
            int control;
            bool inside;
        };

        CheckAhead(unsigned int workers, Check check) : workers_(workers), check_(std::move(check)) {}
        ~CheckAhead() { stop(); }
        CheckAhead(const CheckAhead &) = delete;
        CheckAhead &operator=(const CheckAhead &) = delete;

        /// A new pending slot, or kNoSlot when every slot is used (2^32 - 1: the candidate is then
        /// checked by the search alone).
        std::uint32_t newSlot()
        {
            if (next_ == kNoSlot)
                return kNoSlot;
            const std::uint32_t s = next_;
            const unsigned int b = blockOf(s);
            if (!blocks_[b])
                blocks_[b] = std::make_unique<std::atomic<std::uint8_t>[]>(blockSize(b));  // zero: pending
            ++next_;
            return s;
        }

        /// A list to fill with an expansion's items and submit() (a recycled one, empty).
        std::vector<Item> itemList()
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            if (spare_.empty())
                return {};
            std::vector<Item> items = std::move(spare_.back());
            spare_.pop_back();
            items.clear();
            return items;
        }

        /// Queues an expansion's candidates for the workers (their slots from newSlot()), starting
        /// the workers if they are not running.
        void submit(const FlatState &parent, std::vector<Item> items)
        {
            if (items.empty())
                return;
            start();
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                queue_.push_back({parent, std::move(items)});
                if (queue_.size() > kMaxQueued)
                {
                    spare_.push_back(std::move(queue_.front().items));
                    queue_.pop_front();
                }
                queued_.store(queue_.size(), std::memory_order_relaxed);
            }
            if (sleeping_.load(std::memory_order_acquire) > 0)
                wake_.notify_one();
        }

        /// The verdict of a slot's candidate (the search's thread): the stored one, or computed now.
        std::uint8_t take(std::uint32_t s, const FlatState &parent, int control, bool inside)
        {
            std::atomic<std::uint8_t> &slot = at(s);
            std::uint8_t v = slot.load(std::memory_order_acquire);
            if (v == kPending && slot.compare_exchange_strong(v, kClaimed, std::memory_order_acq_rel))
                return check_(parent, control, inside);
            if (v == kClaimed)  // a worker is computing it: computed here too rather than waited for
                return check_(parent, control, inside);
            return static_cast<std::uint8_t>(v - kDone);
        }

        /// Posts a task for the workers (the previous one finished() or discarded()).
        void post(std::function<void()> task)
        {
            task_ = std::move(task);  // (before any worker can see a posted state)
            start();
            {
                const std::lock_guard<std::mutex> lock(mutex_);  // (a worker about to sleep sees it)
                taskState_.store(kTaskPosted, std::memory_order_release);
            }
            if (sleeping_.load(std::memory_order_acquire) > 0)
                wake_.notify_one();
        }

        /// Ends the posted task: runs it here when no worker has started it, else waits for it.
        void finish()
        {
            int state = kTaskPosted;
            if (taskState_.compare_exchange_strong(state, kTaskRunning, std::memory_order_acq_rel))
                task_();
            else
                waitWhileRunning();
            taskState_.store(kTaskNone, std::memory_order_relaxed);
        }

        /// Drops the posted task unrun, or waits for a worker's end of it (for a search unwinding
        /// from an exception; nothing here throws).
        void discard() noexcept
        {
            int state = kTaskPosted;
            if (!taskState_.compare_exchange_strong(state, kTaskNone, std::memory_order_acq_rel))
                waitWhileRunning();
            taskState_.store(kTaskNone, std::memory_order_relaxed);
        }

        /// Starts the workers (if not running).
        void start()
        {
            if (!threads_.empty())
                return;
            stopping_ = false;
            for (unsigned int i = 0; i < workers_; ++i)
                threads_.emplace_back([this] { work(); });
        }

        /// Stops the workers, each after the check it is computing; queued expansions are dropped.
        void stop()
        {
            if (threads_.empty())
                return;
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                stopping_ = true;
                queue_.clear();
                queued_.store(0, std::memory_order_relaxed);
            }
            wake_.notify_all();
            for (std::thread &t : threads_)
                t.join();
            threads_.clear();
        }

    private:
        static constexpr std::uint8_t kPending = 0, kClaimed = 1, kDone = 2;
        static constexpr int kTaskNone = 0, kTaskPosted = 1, kTaskRunning = 2, kTaskDone = 3;

        /// Runs the posted task if no one has started it (a worker).
        void runTask()
        {
            int state = kTaskPosted;
            if (taskState_.load(std::memory_order_relaxed) != kTaskPosted ||
                !taskState_.compare_exchange_strong(state, kTaskRunning, std::memory_order_acq_rel))
                return;
            task_();
            taskState_.store(kTaskDone, std::memory_order_release);
        }
        bool taskPosted() const { return taskState_.load(std::memory_order_relaxed) == kTaskPosted; }
        /// Waits while a worker runs the task: spinning first (a trial takes microseconds), then
        /// yielding the core (a worker that lost its core takes longer).
        void waitWhileRunning() const noexcept
        {
            for (unsigned int spins = 0; taskState_.load(std::memory_order_acquire) == kTaskRunning; ++spins)
            {
                if (spins < kTaskSpins)
                {
#if defined(__x86_64__) || defined(__i386__)
                    __builtin_ia32_pause();
#endif
                }
                else
                    std::this_thread::yield();
            }
        }
        static constexpr std::size_t kMaxQueued = 64;
        /// Looks at an empty queue before a worker sleeps.
        static constexpr int kSpins = 200;
        /// Looks at a running task before the search yields its core while it waits.
        static constexpr unsigned int kTaskSpins = 4096;
        /// Slot blocks double in size: block b holds 2^(16 + b) slots.
        static constexpr unsigned int kFirstShift = 16;
        struct Batch
        {
            FlatState parent;
            std::vector<Item> items;
        };

        static unsigned int blockOf(std::uint32_t s)
        {
            const std::uint64_t j = std::uint64_t{s} + (std::uint64_t{1} << kFirstShift);
            return static_cast<unsigned int>(63 - __builtin_clzll(j)) - kFirstShift;
        }
        static std::size_t blockSize(unsigned int b)
        {
            return std::size_t{1} << (kFirstShift + b);
        }
        std::atomic<std::uint8_t> &at(std::uint32_t s)
        {
            const unsigned int b = blockOf(s);
            return blocks_[b][(std::uint64_t{s} + (std::uint64_t{1} << kFirstShift)) - blockSize(b)];
        }

        void work()
        {
            Batch batch;
            for (;;)
            {
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    if (!batch.items.empty())
                        spare_.push_back(std::move(batch.items));
                    // A worker that finds nothing queued looks again for a while before it sleeps
                    // (the search submits an expansion every few microseconds on hard queries, and
                    // waking a sleeping thread costs more than that).
                    if (queue_.empty() && !stopping_ && !taskPosted())
                    {
                        lock.unlock();
                        for (int spin = 0; spin < kSpins && queued_.load(std::memory_order_relaxed) == 0 &&
                                           !stopping_.load(std::memory_order_relaxed) && !taskPosted();
                             ++spin)
                            std::this_thread::yield();
                        lock.lock();
                    }
                    if (queue_.empty() && !stopping_ && !taskPosted())
                    {
                        sleeping_.fetch_add(1, std::memory_order_acq_rel);
                        wake_.wait(lock, [this] { return stopping_ || !queue_.empty() || taskPosted(); });
                        sleeping_.fetch_sub(1, std::memory_order_acq_rel);
                    }
                    if (stopping_)
                        return;
                    if (queue_.empty())
                    {
                        lock.unlock();
                        runTask();
                        continue;
                    }
                    batch = std::move(queue_.back());
                    queue_.pop_back();
                    queued_.store(queue_.size(), std::memory_order_relaxed);
                }
                for (auto it = batch.items.rbegin(); it != batch.items.rend(); ++it)
                {
                    const Item &item = *it;
                    if (stopping_.load(std::memory_order_relaxed))
                        return;
                    runTask();  // (the search waits for it)
                    std::atomic<std::uint8_t> &slot = at(item.slot);
                    std::uint8_t v = kPending;
                    if (!slot.compare_exchange_strong(v, kClaimed, std::memory_order_acq_rel))
                        continue;  // the search took it
                    const std::uint8_t verdict = check_(batch.parent, item.control, item.inside);
                    slot.store(static_cast<std::uint8_t>(kDone + verdict), std::memory_order_release);
                }
            }
        }

        unsigned int workers_;
        Check check_;
        /// Slots of 2^16 (2^(16 + 16) - 1) candidates; a block is made before any of its slots is
        /// submitted, and workers reach slots only through submitted expansions.
        std::array<std::unique_ptr<std::atomic<std::uint8_t>[]>, 17> blocks_;
        std::uint32_t next_ = 0;
        std::mutex mutex_;
        std::condition_variable wake_;
        std::deque<Batch> queue_;
        std::vector<std::vector<Item>> spare_;  ///< item lists to reuse
        std::atomic<int> sleeping_{0};          ///< workers waiting on wake_
        std::atomic<std::size_t> queued_{0};    ///< queue_.size(), for workers looking without the lock
        std::atomic<bool> stopping_{false};
        std::function<void()> task_;     ///< the posted task (written before taskState_ says posted)
        std::atomic<int> taskState_{0};  ///< kTaskNone .. kTaskDone
        std::vector<std::thread> threads_;
    };
}  // namespace flatlattice::detail
