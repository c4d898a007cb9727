#pragma once
// The batched curve kernels' parallel loop: core::parallelBlocks (core/parallel.hpp) in chunks
// of kGrain parameters. Each parameter is computed independently, so results do not depend on
// the thread count or the chunking; kernels whose items are costly poll Ctrl-C inside as well.
#include <cstddef>
#include <cstdint>

#include "core/parallel.hpp"

namespace lisse::curves::detail {

constexpr size_t kGrain = 16384;

template <class F>
void parallelChunks(size_t n, F&& f) {
  core::parallelBlocks(static_cast<int64_t>(n), kGrain, 2 * kGrain,
                       [&](int64_t lo, int64_t hi) { f(size_t(lo), size_t(hi)); });
}

}  // namespace lisse::curves::detail
