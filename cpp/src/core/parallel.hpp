// The kernels' one parallel loop (private to the library: TBB is not part of the installed
// interface). The layers' own names for it (subdiv::parallelFor, schemes' parallelFor,
// curves::detail::parallelChunks) only fix their grain and index type.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>

#include "lisse/core/interrupt.hpp"

namespace lisse::core {

/// fn(begin, end) over [0, n) in blocks of about `grain` indices on TBB's threads, or as the one
/// block [0, n) on this thread when n < serialBelow (too little work to hand to other threads).
/// Each index must write only its own outputs, so results never depend on the thread count or
/// the blocks. Ctrl-C is polled before the loop and before each block (core/interrupt.hpp).
template <typename Fn>
void parallelBlocks(int64_t n, int64_t grain, int64_t serialBelow, Fn&& fn) {
  pollInterrupt();
  if (n < serialBelow) {
    fn(int64_t(0), n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, grain),
                    [&](const tbb::blocked_range<int64_t>& r) {
                      pollInterrupt();
                      fn(r.begin(), r.end());
                    });
}

/// fn(i) for every i in [0, n), i given as Index; blocks as parallelBlocks.
template <typename Index = int64_t, typename Fn>
void parallelFor(int64_t n, int64_t grain, int64_t serialBelow, Fn&& fn) {
  parallelBlocks(n, grain, serialBelow, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) fn(static_cast<Index>(i));
  });
}

}  // namespace lisse::core
