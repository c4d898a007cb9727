#pragma once
// The kernels' parallel loop: TBB over index blocks when there is enough work, a plain loop
// otherwise. Each index writes only its own outputs, so results do not depend on the thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>

#include "lisse/core/interrupt.hpp"

namespace lisse::subdiv {

template <int64_t Grain = 1024, typename Fn>
void parallelFor(int64_t n, Fn fn) {
  core::pollInterrupt();
  if (n < 4 * Grain) {
    for (int64_t i = 0; i < n; ++i) fn(static_cast<int32_t>(i));
    return;
  }
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, Grain),
                    [&](const tbb::blocked_range<int64_t>& r) {
                      core::pollInterrupt();  // per block: a stop request ends the loop (Ctrl-C)
                      for (int64_t i = r.begin(); i < r.end(); ++i) fn(static_cast<int32_t>(i));
                    });
}

}  // namespace lisse::subdiv
