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
#include <cstddef>
#include <exception>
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

}  // namespace srm

#endif
