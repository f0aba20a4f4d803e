// The one wrapper through which garmentgen uses threads (oneTBB underneath). Reductions are made
// deterministic by splitting work into fixed chunks and merging their results in chunk order.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace gg {

// Sets the number of worker threads for subsequent parallel calls (0 = hardware default).
void set_num_threads(int n);
int num_threads();

// Runs fn with the parallel calls it makes (from this thread) limited to n threads, this one
// included (a task arena of its own). n = 1 runs them inline: for small, latency-bound loops
// (an interactive simulation step) that would otherwise wait on busy worker threads.
void run_with_threads(int n, const std::function<void()>& fn);

// Calls body(begin, end) on disjoint sub-ranges of [0, n) in parallel.
void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body,
                  std::size_t grain = 1024);

// Deterministic chunked map-reduce: the range [0, n) is cut into fixed chunks of `chunk` items
// (independent of the thread count); body(chunk_index, begin, end) runs in parallel; the caller
// merges the per-chunk results in index order afterwards.
// Runs a() and b() concurrently (one after the other with a single thread); both return before
// it does. For independent pieces of work whose results the caller combines in a fixed order.
void parallel_invoke(const std::function<void()>& a, const std::function<void()>& b);

std::size_t num_chunks(std::size_t n, std::size_t chunk);
void parallel_chunks(std::size_t n, std::size_t chunk,
                     const std::function<void(std::size_t, std::size_t, std::size_t)>& body);

}  // namespace gg
