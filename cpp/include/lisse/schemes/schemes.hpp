#pragma once
/// lisse::schemes: the subdivision schemes OpenSubdiv does not have. Doo-Sabin (dual, any
/// polygons), Kobbelt's sqrt(3) (triangles), Velho-Zorin 4-8 (bisection, any polygons in, 4-8
/// triangle meshes out), the modified butterfly of Zorin-Schroeder-Sweldens (interpolating,
/// triangles), the linear midpoint 1->4 triangle split and Loop with Warren's weights.
///
/// Every scheme here is linear: one level is new topology plus a sparse matrix S (new vertices
/// by old vertices), so the refined points are S_L ... S_1 P and the same matrices refine any
/// per-vertex data (SubdivisionPlan). Kernels run on flat corner arrays (no OpenMesh handles),
/// with TBB loops whose results do not depend on the thread count.
///
/// Exact rules, references and boundary behaviour: docs in schemes.cpp and in
/// python/lisse/schemes.py; the tests compare against CGAL (Doo-Sabin, sqrt3), OpenMesh (sqrt3,
/// butterfly) and libigl (Warren Loop, midpoint).
#include <cstdint>
#include <string>
#include <vector>

#include "lisse/core/sparse_matrix.hpp"
#include "lisse/mesh/mesh.hpp"

namespace lisse::schemes {

enum class Scheme {
  DooSabin,    ///< "doo-sabin"
  Sqrt3,       ///< "sqrt3"
  FourEight,   ///< "four-eight"
  Butterfly,   ///< "butterfly"
  Midpoint,    ///< "midpoint"
  LoopWarren,  ///< "loop-warren" (scheme "loop" with loop_weights="warren")
};

/// "doo-sabin", "sqrt3", "four-eight", "butterfly", "midpoint", "loop-warren"; throws
/// std::invalid_argument listing the accepted words.
Scheme schemeFromString(const std::string& word);
std::string toString(Scheme s);

struct SchemeOptions {
  /// sqrt3 only: the number of sqrt3 steps already applied to the input. Kobbelt's boundary
  /// rule (trisect boundary edges) runs on every second step, counted from the first step of
  /// the whole refinement: steps with (firstStep + i) odd (0-based i). 0 = a fresh input, as
  /// CGAL's Sqrt3_subdivision and OpenMesh's Sqrt3T.
  int sqrt3FirstStep = 0;
  /// Build Result::levels (the per-level matrices SubdivisionPlan needs). When false only the
  /// mesh is made: each level's points are computed from the stencils directly.
  bool buildMatrices = true;
  /// Memory limit in bytes for this request (0: lisse::core::memoryLimit()); an estimate above
  /// it (estimateBytes) is refused with core::MemoryLimitError before anything is allocated.
  int64_t maxBytes = 0;
};

/// The subdivision matrices: lisse/core/sparse_matrix.hpp (CSR).
using SparseMatrix = core::SparseMatrix;

/// A * B (A: r x k, B: k x c). Entries keep the order of first appearance per row.
SparseMatrix multiply(const SparseMatrix& a, const SparseMatrix& b);
/// values: rows of `width` doubles (#cols by width) -> #rows by width.
std::vector<double> apply(const SparseMatrix& s, const std::vector<double>& values, int width);

struct Result {
  Mesh mesh;  ///< the refined mesh (points = S_L ... S_1 P)
  /// One matrix per level, levels[i]: #V(i+1) by #V(i). (A 4-8 level is its two bisection
  /// steps multiplied out.) Empty when SchemeOptions::buildMatrices is false.
  std::vector<SparseMatrix> levels;
  /// S_L ... S_1: #V(L) by #V(0) (identity for 0 levels).
  SparseMatrix total() const;
};

/// Subdivides `mesh` `levels` times with `scheme`.
/// Requirements (std::invalid_argument / TopologyError naming the face or vertex):
///   sqrt3, butterfly, midpoint, loop-warren: triangles only; doo-sabin, four-eight: any
///   polygons. Schemes that walk vertex rings (sqrt3, butterfly, loop-warren, doo-sabin) need
///   manifold vertices (one fan of faces). Holes are refused.
/// Sharpness (never silently dropped): loop-warren and butterfly treat infinitely sharp edges
///   (sharpness >= 10) as crease curves with their boundary rules (Loop: Hoppe et al. 1994,
///   midpoints and (1/8, 3/4, 1/8), vertices of > 2 sharp edges fixed; butterfly: the 4-point
///   rule along the curve) and infinitely sharp vertices as corners; children of crease edges
///   are creases of the same sharpness in the output. Semi-sharp values (0 < s < 10) are
///   refused naming the edge or vertex. The other schemes have no crease rule: any sharpness is
///   refused naming the edge or vertex.
/// Boundaries: doo-sabin makes no faces for boundary edges and vertices (CGAL's rule);
/// sqrt3 trisects boundary edges every second step (Kobbelt; CGAL and OpenMesh); butterfly uses
/// the 4-point rule (-1/16, 9/16, 9/16, -1/16) on boundary edges and OpenMesh's reflected ghost
/// vertices beside them; loop-warren uses (1/8, 3/4, 1/8) and midpoints (libigl); four-eight
/// runs the cubic B-spline curve rule on the boundary once per level; midpoint is linear.
Result subdivide(const Mesh& mesh, Scheme scheme, int levels,
                 const SchemeOptions& options = SchemeOptions());

/// Bytes a request is expected to need (topology + points + matrices when `matrices`; a
/// Doo-Sabin n-gon's rows hold n^2 entries), for memory limits.
int64_t estimateBytes(const Mesh& mesh, Scheme scheme, int levels, bool matrices = true);

}  // namespace lisse::schemes
