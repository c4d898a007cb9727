#pragma once
// The regular bicubic B-spline patches of a Catmull-Clark cage's quad faces, exactly as
// evaluate() finds them (its pass 1), for callers that evaluate many points of one face at once
// (tessellate's grids). Private to the limit layer.
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit {

/// grids: #F by 16 by 3, the control points row by row (u fastest), set where regular[f] = 1:
/// face f is a quad whose limit is one regular patch of the base level (interior, or with
/// OpenSubdiv's boundary / infinitely sharp crease / corner phantom points). regular[f] = 0
/// elsewhere (other faces, holes, Loop cages). Parallel; the same for any thread count.
void regularQuadPatches(const Mesh& cage, const subdiv::Options& options,
                        std::vector<double>& grids, std::vector<uint8_t>& regular);

}  // namespace lisse::limit
