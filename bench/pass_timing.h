#pragma once

// How rayfarm-bench-rays runs and times a pass over its rays: chunks on a few threads, the
// thread's or the process's CPU time, medians.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

#include "common/util/stopwatch.h"

namespace rayfarm::bench {

// Runs work(begin, end) over [0, n) in chunks taken from a shared counter, on `threads`
// threads (the calling one among them). Chunks are large enough that the counter costs
// nothing next to the rays.
template <typename Work>
void ParallelFor(int threads, size_t n, const Work& work) {
    constexpr size_t kChunk = 4096;
    std::atomic<size_t> next{0};
    const auto run = [&] {
        for (;;) {
            const size_t begin = next.fetch_add(kChunk);
            if (begin >= n) return;
            work(begin, std::min(n, begin + kChunk));
        }
    };
    std::vector<std::thread> helpers;
    for (int i = 1; i < threads; ++i) helpers.emplace_back(run);
    run();
    for (std::thread& t : helpers) t.join();
}

inline double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline double ThreadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Seconds of one pass of `trace` over all rays, median of `reps` runs. On one thread this is
// the thread's CPU time, which a busy machine (other processes on the same cores) disturbs far
// less than the wall clock; on more threads, and with `wallClock` (--wall), it is wall-clock
// time.
template <typename Trace>
double TimePass(int threads, size_t n, int reps, bool wallClock, const Trace& trace) {
    std::vector<double> seconds;
    for (int r = 0; r < reps; ++r) {
        if (threads == 1 && !wallClock) {
            const double start = ThreadCpuSeconds();
            ParallelFor(threads, n, trace);
            seconds.push_back(ThreadCpuSeconds() - start);
        } else {
            util::Stopwatch stopwatch;
            ParallelFor(threads, n, trace);
            seconds.push_back(stopwatch.Seconds());
        }
    }
    return Median(seconds);
}

inline double ProcessCpuSeconds() {
    timespec now{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
    return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
}

}  // namespace rayfarm::bench
