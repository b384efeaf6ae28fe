// parallel.hpp - independent work items on several threads (std::thread).
//
// The encoder's output must not depend on how many threads it has. Every
// use therefore follows one pattern: item i writes only its own results
// (a slot of a vector sized beforehand), and whatever combines them (sums,
// choices) runs afterwards on one thread, in item order. Floating-point
// sums are never split by thread.
#ifndef SRMESH_PARALLEL_HPP
#define SRMESH_PARALLEL_HPP

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace srm {

// EncodeOptions::threads as a count: 0 is every core the system reports
// (1 if it reports none).
inline int resolve_threads(int threads) {
    if (threads > 0) return threads;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? int(hw) : 1;
}

// Calls fn(i) for every i in [0, count) on up to `threads` threads, the
// caller's among them, and returns when all are done. Items are handed
// out in order, one at a time. If items throw, the exception of the
// lowest such item is rethrown, as one thread would throw it; on one
// thread the items after it do not run, on several they all do.
template <class Fn>
void parallel_for(int threads, size_t count, Fn &&fn) {
    if (threads <= 1 || count <= 1) {
        for (size_t i = 0; i < count; ++i) fn(i);
        return;
    }
    std::vector<std::exception_ptr> errors(count);
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i; (i = next.fetch_add(1)) < count;) {
            try {
                fn(i);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    const size_t helpers = std::min(size_t(threads), count) - 1;
    std::vector<std::thread> pool;
    pool.reserve(helpers);
    for (size_t t = 0; t < helpers; ++t) pool.emplace_back(work);
    work();
    for (std::thread &t : pool) t.join();
    for (const std::exception_ptr &e : errors)
        if (e) std::rethrow_exception(e);
}

// Two tasks at once when threads > 1 (a() on this thread), else a() then
// b(); exceptions as parallel_for's (a's first).
template <class A, class B>
void parallel_pair(int threads, A &&a, B &&b) {
    parallel_for(std::min(threads, 2), 2, [&](size_t i) { i == 0 ? a() : b(); });
}

// Helper threads kept for many small batches (the simplifier's: thousands
// a second, each a few dozen microseconds of work), where parallel_for's
// start of threads per batch would cost more than the batch. run() is
// parallel_for's contract: fn(i) for every i in [0, count), the caller's
// thread among those that run them, returning when all are done; the
// exception of the lowest item that threw is rethrown.
class TaskPool {
public:
    explicit TaskPool(int threads) {
        for (int t = 1; t < threads; ++t) helpers_.emplace_back([this] { serve(); });
    }
    ~TaskPool() {
        {
            std::lock_guard<std::mutex> lock(m_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread &t : helpers_) t.join();
    }
    TaskPool(const TaskPool &) = delete;
    TaskPool &operator=(const TaskPool &) = delete;

    template <class Fn>
    void run(size_t count, Fn &&fn) {
        if (helpers_.empty() || count <= 1) {
            for (size_t i = 0; i < count; ++i) fn(i);
            return;
        }
        std::vector<std::exception_ptr> errors(count);
        const std::function<void(size_t)> call = [&](size_t i) {
            try {
                fn(i);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        };
        uint32_t gen;
        {
            std::lock_guard<std::mutex> lock(m_);
            gen = ++gen_;
            job_ = &call;
            count_ = uint32_t(count);
            done_.store(0);
            next_.store(uint64_t(gen) << 32);
        }
        wake_.notify_all();
        work(gen, call, uint32_t(count));
        // Items a helper took are finished before the job goes out of scope.
        while (done_.load() < count) std::this_thread::yield();
        for (const std::exception_ptr &e : errors)
            if (e) std::rethrow_exception(e);
    }

private:
    // Takes items of generation gen while there are any: an item is taken
    // with the generation it belongs to, so a helper that wakes after its
    // job is over takes nothing.
    void work(uint32_t gen, const std::function<void(size_t)> &fn, uint32_t count) {
        for (;;) {
            uint64_t cur = next_.load();
            if (uint32_t(cur >> 32) != gen || uint32_t(cur) >= count) return;
            if (!next_.compare_exchange_weak(cur, cur + 1)) continue;
            fn(size_t(uint32_t(cur)));
            done_.fetch_add(1);
        }
    }
    void serve() {
        uint32_t seen = 0;
        for (;;) {
            const std::function<void(size_t)> *job;
            uint32_t gen, count;
            {
                std::unique_lock<std::mutex> lock(m_);
                wake_.wait(lock, [&] { return stop_ || gen_ != seen; });
                if (stop_) return;
                seen = gen = gen_;
                job = job_;
                count = count_;
            }
            work(gen, *job, count);
        }
    }
    std::vector<std::thread> helpers_;
    std::mutex m_;
    std::condition_variable wake_;
    bool stop_ = false;
    uint32_t gen_ = 0, count_ = 0;
    const std::function<void(size_t)> *job_ = nullptr;
    std::atomic<uint64_t> next_{0};  // generation << 32 | next item
    std::atomic<size_t> done_{0};
};

}  // namespace srm

#endif
