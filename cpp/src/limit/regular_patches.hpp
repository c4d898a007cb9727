#pragma once
// The base level evaluate() works on, built once for a caller that needs it several times
// (tessellate: the regular bicubic patches of the quad faces, whose grids of points it evaluates
// at once, and evaluate() for the other points). Private to the limit layer; evaluate.cpp.
#include <array>
#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "lisse/limit/limit.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit {

/// The cage's level 0 of our kernel, its points and its vertex -> corner index: what evaluate()
/// builds first on every call.
struct EvaluationBase;
struct EvaluationBaseDeleter {
  void operator()(EvaluationBase* base) const;
};
using EvaluationBasePtr = std::unique_ptr<EvaluationBase, EvaluationBaseDeleter>;
/// keepSharedLevels: evaluate() on this base keeps the regions it refines at the vertices of
/// high valence (on cages with a few such vertices), for callers that evaluate again and again
/// near them (closest points' Newton steps); memory: those regions, 2e6 faces at most.
EvaluationBasePtr prepareEvaluationBase(const Mesh& cage, const subdiv::Options& options,
                                        bool keepSharedLevels = false);

/// grid: face f's 16 control points row by row (u fastest), written when the face's limit
/// is one regular bicubic patch of the base level (a Catmull-Clark quad, interior or with
/// OpenSubdiv's boundary / infinitely sharp crease / corner phantom points), exactly the patch
/// evaluate() finds (its pass 1). False for the other faces (holes are the caller's to skip) and
/// for other schemes. Thread-safe.
bool regularQuadPatch(const EvaluationBase& base, int32_t f, std::array<glm::dvec3, 16>& grid);

/// limit::evaluate on a base prepared for the same cage and options: the same results.
Evaluation evaluate(const EvaluationBase& base, const Mesh& cage, const subdiv::Options& options,
                    const int32_t* faces, const double* uv, int64_t n, int derivatives,
                    int maxDepth = 30);

}  // namespace lisse::limit
