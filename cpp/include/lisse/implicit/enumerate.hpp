#pragma once
/// Enumeration of implicit curves f(x, y) = 0 and regions f <= 0 on a box, and of surfaces
/// f(x, y, z) = 0 by marching cubes. Cells live on the lattice of the finest level (2^depth cells
/// per axis for curves, `resolution` cells per axis for surfaces); every corner value is computed
/// once and shared. Convention everywhere: inside <=> f < 0, outside <=> f >= 0.
///
/// Undefined = no surface. Where f is NaN (log or sqrt of a negative, 0/0, inf/inf, inf - inf,
/// ...) there is neither inside nor outside: a cell (square, cube or 4-8 triangle: the cell
/// each method meshes) with a NaN corner value emits nothing, and an edge with a NaN end carries
/// no vertex. So no output point is NaN, and every output point lies on an edge of the lattice
/// whose two ends are defined (finite or infinite) and of opposite signs: at the linear
/// interpolation (crossingFraction), the midpoint, or the root bisection located inside that
/// edge; a bisection sample that is NaN ends the bisection with the linear interpolation of the
/// bracket reached (whose ends are defined, of opposite signs). Marching cubes drops the vertices
/// of edges whose every cell has a NaN corner, so no point is left without a triangle. The
/// interval pruning needs no special case: an enclosure encloses the defined values, so a box
/// it excludes holds no defined corner of the other sign, only cells that would emit nothing.
/// The curve methods that refine by corner samples (semi-adaptive, pruned, optimistic, hybrid)
/// refine a cell with a NaN corner like one with a sign change (its class at the finest level:
/// boundary, though it emits no segment), unless their oracle proves f NaN throughout it
/// (kNowhere: pruned and optimistic send such cells to the oracle too). Every method with an
/// oracle drops a box flagged kNowhere: empty (W; for a region outside, as NaN is not < 0), not
/// refined; it holds only NaN corners, cells that would emit nothing. The flags are asked for
/// only where some box may be NaN throughout (mayBeNowhere), so other functions pay nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/exact_sum.hpp"
#include "lisse/implicit/tape.hpp"
#include "lisse/mesh/mesh.hpp"

namespace lisse::implicit {

/// FourEight: an adaptive 4-8 mesh (longest-edge bisection of right triangles with the forced
/// splits of the hypotenuse neighbour, ROAM), so the leaves are conforming (no cracks); every
/// triangle down to level 4 is split, deeper ones while the oracle's enclosure over the
/// triangle's bounding box holds 0, down to level 2 * depth (the triangles of the 2^depth
/// lattice halved); then marching triangles on the leaves (no ambiguous case).
enum class CurveMethod { Uniform, SemiAdaptive, Pruned, Interval, Affine, Hybrid, Optimistic,
                         FourEight };
enum class Locate { Midpoint, Linear, Bisection };
/// Cell classes of an enumeration tree (DF-expression symbols W, B, X, U).
enum CellClass : uint8_t { kEmpty = 0, kFull = 1, kBoundary = 2, kUndecided = 3 };

struct CurveOptions {
  CurveMethod method = CurveMethod::Interval;
  int depth = 8;    ///< finest level: 2^depth cells per axis
  int coarse = 3;   ///< starting uniform level of semi-adaptive and pruned
  Locate locate = Locate::Linear;
  double tolerance = 1e-12;  ///< bisection stops once |f| <= tolerance (or the bracket is 1 ulp)
  bool region = false;       ///< classify only (no polylines); finest undecided cells -> X
  /// The range oracle of every method that consults one (interval, pruned, hybrid,
  /// optimistic, region); method Affine always uses Oracle::Affine. Tapes are shortened by the
  /// min/max choices of the natural extension each oracle computes.
  Oracle oracle = Oracle::Interval;
};

struct CurveStats {
  int64_t pointEvals = 0, intervalEvals = 0, affineEvals = 0;
  int64_t oracleEvals = 0;  ///< boxes tested by the oracle, whichever it is
  int64_t boundaryCells = 0, undecidedCells = 0, leaves = 0, nodes = 0;
  int64_t rootTape = 0, leafTapeSum = 0;  ///< tape length at the root and summed over leaves
};

struct CurveResult {
  std::vector<double> vertices;            ///< #V by 2
  std::vector<int32_t> chainOffsets{0};    ///< #chains + 1 into chainVertices
  std::vector<int32_t> chainVertices;      ///< vertex ids; a closed chain repeats its first
  std::vector<uint8_t> closed;             ///< #chains
  std::string df;          ///< preorder G (internal), W, B, X (boundary), U (undecided)
  std::vector<double> cells;       ///< leaves #K by 4: x0, x1, y0, y1
  std::vector<uint8_t> cellClass;  ///< #K CellClass
  std::vector<int32_t> cellLevel;  ///< #K
  std::vector<double> ambiguous;   ///< saddle cells #A by 4 (decided by the centre value)
  std::vector<double> triangles;   ///< FourEight: the leaf triangles #K by 3 by 2 (apex, left,
                                   ///< right; counter-clockwise); cells are their bounding boxes
  /// options.region: the exact areas of the float cells proven inside (class B) and of the
  /// boundary cells (X), so that inside <= area({f < 0} in the box) <= inside + boundary.
  ExactSum insideArea, boundaryArea;
  CurveStats stats;
};

/// Curve (or region, with options.region) enumeration on box = {x0, x1, y0, y1}. The memory
/// limit (core/memory.hpp) is checked before the lattice of the uniform method and before each
/// level of the adaptive ones (core::MemoryLimitError); a Ctrl-C request
/// (core/interrupt.hpp) stops it between blocks of work (core::Interrupted).
CurveResult enumerateCurve(const Tape& tape, const double box[4], const CurveOptions& options);

/// Marching cubes on a grid of res[0] x res[1] x res[2] cells over box {x0,x1,y0,y1,z0,z1}.
/// interval = true prunes with a rigorous octree of enclosures down to blocks of at most 2x2x2
/// cells (their 27 corners cost less as points than 8 more boxes) and meshes only the cells of
/// the surviving blocks. With the Interval oracle the mesh is the same as the uniform one (same
/// vertices, triangles and order): an interval enclosure without 0 also excludes 0 from the
/// rounded point values, so a pruned block holds no sign change the uniform grid would see (NaN
/// included: the enclosure holds the defined values, and a cell with a NaN corner emits nothing
/// on either; a box flagged kNowhere, where f is NaN throughout, is pruned too). The
/// other oracles enclose the exact values only: their mesh can differ from the uniform one where
/// a grid value lies within rounding error of 0.
/// Tape shortening (options.shorten, tapes with min/max): every box carries the tape of its
/// parent with the min/max branches its enclosure proves inactive removed, for its whole
/// sub-tree; the corners of a leaf block are evaluated on the leaf's tape (the same bits as the
/// whole tape: a decided min/max returns its chosen operand exactly).
/// Ambiguous faces are decided by the asymptotic decider (ties: separated), so the output is
/// closed and manifold where the surface does not leave the box; triangles are oriented with
/// normals towards f > 0.
struct SurfaceOptions {
  bool interval = false;
  Oracle oracle = Oracle::Interval;
  bool shorten = true;
};
struct SurfaceResult {
  std::vector<double> points;     ///< #V by 3
  std::vector<int32_t> triangles; ///< #T by 3
  int64_t pointEvals = 0, intervalEvals = 0, cellsMeshed = 0;
  /// Per octree level (0 = the whole box): boxes tested and the clauses of their tapes summed;
  /// then the corner points of the leaf blocks and the clauses of their tapes summed over them.
  std::vector<int64_t> levelBoxes, levelClauses;
  int64_t leafPoints = 0, leafPointClauses = 0;
  int64_t rootTape = 0;
};
SurfaceResult marchingCubes(const Tape& tape, const double box[6], const int res[3],
                            const SurfaceOptions& options);
inline SurfaceResult marchingCubes(const Tape& tape, const double box[6], const int res[3],
                                   bool interval) {
  SurfaceOptions o;
  o.interval = interval;
  return marchingCubes(tape, box, res, o);
}
/// The triangles as a lisse::Mesh (edges numbered by their lower vertex; no re-validation:
/// marching cubes output is manifold by construction).
Mesh surfaceMesh(SurfaceResult&& r);

/// The 4-8 method of enumerateCurve (options.method == FourEight; locate, tolerance and oracle
/// apply; df stays empty, cellClass is all kUndecided).
CurveResult fourEightCurve(const Tape& tape, const double box[4], const CurveOptions& options);

}  // namespace lisse::implicit
