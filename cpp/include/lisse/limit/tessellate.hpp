#pragma once
/// Tessellation of the limit surface: a watertight mesh whose vertices lie on the limit, with
/// per-face rates. Parameterisation as in limit.hpp.
#include <cstdint>
#include <vector>

#include "lisse/limit/limit.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit {

/// Which evaluator computes the points: our kernels (limit::evaluate) or Bfr
/// (limit::evaluateOpenSubdiv, approximation levels 10).
enum class Backend { Lisse, OpenSubdiv };

/// Where the points of a tessellation are and how they connect, before any evaluation.
/// Quad faces take rate x rate cells on [0,1]^2; an n-gon (Catmull-Clark) takes (rate/2)^2 cells
/// in each of its quad sub-faces (rates are made even when the cage has any non-quad); a Loop
/// triangle takes rate^2 triangles. A point on a cage edge or vertex is one point shared by the
/// faces that meet there (watertight). Where two faces sample their common edge at different
/// rates, every cell side along that edge also passes through the neighbour's points (the cell
/// becomes a polygon), so no T-junction is left. Holes (and boundary "none"'s implicit holes)
/// take no points.
///
/// Points are numbered face by face (each point belongs to the lowest-numbered face that samples
/// it, and is evaluated on that face), so `faces` is sorted.
struct TessellationPattern {
  std::vector<int32_t> faces;                     ///< #P: the base face each point is evaluated on
  std::vector<double> uv;                         ///< #P by 2, in that face's domain
  std::vector<int32_t> polySizes, polyVertices;   ///< the polygons, CSR over point indices
  std::vector<int32_t> polyFaces;                 ///< #polygons: the base face of each polygon
  /// #polyVertices by 2: each polygon corner's (u, v) in the domain of the polygon's own face
  /// (a point shared with a neighbour has the neighbour's uv in `uv`).
  std::vector<double> polyUv;
};

/// rates: one per face (>= 1), or nullptr with `rate` for all. Throws std::invalid_argument
/// for a rate < 1 or above 2^14, when every face is a hole, or when the faces of an edge of more
/// than two faces (non-manifold) have more than two different rates (naming three of them).
TessellationPattern tessellationPattern(const Mesh& cage, const subdiv::Options& options,
                                        const int32_t* rates, int rate = 4);

/// The evaluated tessellation: the mesh (points on the limit, faces as in the pattern) and the
/// unit normals (#P by 3). Where the tangents are degenerate (du x dv = 0, e.g. at a boundary
/// corner or a valence-2 vertex) the normal is the limit of the normals approaching the point
/// from inside its (sub-)face (evaluated 1e-7 of the way towards the (sub-)face's centre).
/// With Backend::Lisse the points of quad faces whose limit is one regular bicubic patch are
/// evaluated from that patch directly (the patch evaluate() uses, contracted row by row: equal
/// to evaluate() at the same (face, u, v) within rounding, not bit for bit); the others, and
/// every point with Backend::OpenSubdiv, through evaluateWith. Parallel; the result does not
/// depend on the thread count.
struct Tessellation {
  Mesh mesh;
  Buffer normals;
};
Tessellation tessellate(const Mesh& cage, const subdiv::Options& options, const int32_t* rates,
                        int rate = 4, Backend backend = Backend::Lisse);

/// Evaluation through the chosen backend (derivatives 0..2), as limit::evaluate.
Evaluation evaluateWith(Backend backend, const Mesh& cage, const subdiv::Options& options,
                        const int32_t* faces, const double* uv, int64_t n, int derivatives);

}  // namespace lisse::limit
