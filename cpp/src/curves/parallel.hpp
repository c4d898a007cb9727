#pragma once
// The batched curve kernels' parallel loop: core::parallelBlocks (core/parallel.hpp) in chunks
// of kGrain parameters (or of `grain`, for items that each cost far more than an evaluation).
// Each parameter is computed independently, so results do not depend on
// the thread count or the chunking; kernels whose items are costly poll Ctrl-C inside as well.
#include <cstddef>
#include <cstdint>

#include "core/parallel.hpp"

namespace lisse::curves::detail {

constexpr size_t kGrain = 16384;

template <class F>
void parallelChunks(size_t n, F&& f, size_t grain = kGrain) {
  core::parallelBlocks(static_cast<int64_t>(n), int64_t(grain), 2 * int64_t(grain),
                       [&](int64_t lo, int64_t hi) { f(size_t(lo), size_t(hi)); });
}

}  // namespace lisse::curves::detail
