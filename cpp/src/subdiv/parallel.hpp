#pragma once
// subdiv's parallel loop: core::parallelFor (core/parallel.hpp) over int32 vertex, edge and face
// indices, in blocks of Grain, serial below 4 blocks.
#include <cstdint>

#include "core/parallel.hpp"

namespace lisse::subdiv {

template <int64_t Grain = 1024, typename Fn>
void parallelFor(int64_t n, Fn fn) {
  core::parallelFor<int32_t>(n, Grain, 4 * Grain, fn);
}

}  // namespace lisse::subdiv
