#pragma once
// Chunked parallel loop for the batched kernels: each parameter is computed independently, so
// results do not depend on the thread count or the chunking.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>

#include "lisse/core/interrupt.hpp"

namespace lisse::curves::detail {

constexpr size_t kGrain = 16384;

// Ctrl-C is polled before each chunk (core/interrupt.hpp); kernels whose items are costly poll
// inside as well.
template <class F>
void parallelChunks(size_t n, F&& f) {
  core::pollInterrupt();
  if (n < 2 * kGrain) {
    f(size_t(0), n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    core::pollInterrupt();
    f(r.begin(), r.end());
  });
}

}  // namespace lisse::curves::detail
