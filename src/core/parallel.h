#pragma once
// Internal: the one place volren spreads work over threads.
//
// Normally oneTBB. With VOLREN_STD_THREADS (the ThreadSanitizer build, tests/sanitizers/tsan_cpu.sh) plain
// std::thread workers instead: Debian's libtbb is not built with -fsanitize=thread, so TSan cannot see its
// hand-offs and reports every TBB-scheduled write as a race; std::thread it understands. Both split the same
// chunks, and no result depends on which thread ran a chunk, so images are identical either way.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#if !VOLREN_STD_THREADS
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace volren::detail {

#if VOLREN_STD_THREADS
inline int& thread_limit() {
    thread_local int limit = 0;  // 0: all cores
    return limit;
}
#endif

/// Worker threads available to parallel_for on this thread (all cores unless run_with_threads limits them).
inline int max_concurrency() {
#if VOLREN_STD_THREADS
    return thread_limit() > 0 ? thread_limit() : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
#else
    return tbb::this_task_arena::max_concurrency();
#endif
}

/// Runs work with at most `threads` workers for the parallel_for calls inside it.
template <class Work>
void run_with_threads(int threads, const Work& work) {
#if VOLREN_STD_THREADS
    const int previous = thread_limit();
    thread_limit() = threads;
    work();
    thread_limit() = previous;
#else
    tbb::task_arena arena(threads);
    arena.execute(work);
#endif
}

/// body(chunk_begin, chunk_end) over [begin, end) in chunks of about grain, in parallel.
template <class Index, class Body>
void parallel_for(Index begin, Index end, Index grain, const Body& body) {
    if (!(begin < end)) return;
#if VOLREN_STD_THREADS
    const Index chunks = (end - begin + grain - 1) / grain;
    std::atomic<Index> next{0};
    auto worker = [&] {
        for (Index chunk = next++; chunk < chunks; chunk = next++) {
            const Index first = begin + chunk * grain;
            body(first, std::min(end, first + grain));
        }
    };
    const int workers = static_cast<int>(std::min<Index>(chunks, static_cast<Index>(max_concurrency())));
    std::vector<std::thread> threads;
    for (int n = 1; n < workers; ++n)
        threads.emplace_back(worker);
    worker();
    for (std::thread& thread : threads)
        thread.join();
#else
    tbb::parallel_for(tbb::blocked_range<Index>(begin, end, grain),
                      [&](const tbb::blocked_range<Index>& range) { body(range.begin(), range.end()); });
#endif
}

}  // namespace volren::detail
