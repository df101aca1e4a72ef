// Runs f(begin, end) over [0, n) on `threads` threads (≤ 0: all cores) in blocks of `grain`;
// serially when one thread is asked for or n is small. Callers write disjoint, index-determined
// outputs, so results do not depend on the thread count.
#pragma once
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "util/huge_page_allocator.h"

namespace pnsimp {

template <class F>
void parallel_ranges(std::size_t n, int threads, std::size_t grain, F&& f) {
    if (threads == 1 || n < 2 * grain) {
        f(std::size_t(0), n);
        return;
    }
    tbb::task_arena arena(threads <= 0 ? tbb::task_arena::automatic : threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                          [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
    });
}

/// parallel_ranges over [0, n) in slabs of `slab` indices, with between() called on the calling
/// thread after each slab: a step of seconds sees a cancel (between() may throw) every slab.
/// f sees the same index ranges' union and writes the same outputs.
template <class Between, class F>
void parallel_ranges_in_slabs(std::size_t n, int threads, std::size_t grain, std::size_t slab, Between&& between, F&& f) {
    for (std::size_t b = 0; b < n; b += slab) {
        const std::size_t e = std::min(n, b + slab);
        parallel_ranges(e - b, threads, grain, [&](std::size_t lo, std::size_t hi) { f(b + lo, b + hi); });
        between();
    }
}

}  // namespace pnsimp

namespace pnsimp {

/// For i in [0, n): T value = compute(i) in parallel, then consume(i, value) serially in index
/// order, in chunks (bounded scratch memory). Accumulations done in consume are bit-identical to
/// the serial loop for any thread count. between() is called after each chunk (a cancel point).
template <class T, class Compute, class Consume, class Between = void (*)()>
void parallel_compute_serial_consume(std::size_t n, int threads, Compute&& compute, Consume&& consume,
                                     Between&& between = [] {}, std::size_t chunk = std::size_t(1) << 15) {
    BigVector<T> buffer(std::min(chunk, n));  // large: on huge pages
    for (std::size_t b = 0; b < n; b += chunk) {
        const std::size_t m = std::min(chunk, n - b);
        parallel_ranges(m, threads, 512, [&](std::size_t lo, std::size_t hi) {
            for (std::size_t i = lo; i < hi; ++i) buffer[i] = compute(b + i);
        });
        for (std::size_t i = 0; i < m; ++i) consume(b + i, buffer[i]);
        between();
    }
}

}  // namespace pnsimp
