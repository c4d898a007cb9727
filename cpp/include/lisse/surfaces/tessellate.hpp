#pragma once
/// lisse::surfaces tessellators: a parametric Surface (surface.hpp) -> a lisse::Mesh plus the
/// (u, v) parameters of its vertices. Uniform grids, an adaptive quadtree, an adaptive 4-8 mesh
/// (conforming longest-edge bisection) and the uniform triangular grid of a Bézier triangle;
/// parametricDeviation measures what the adaptive ones bound.
///
/// Shared output rules (the Python lisse.surfaces functions return exactly this):
///   * points: #V by 3 (2-D surfaces get z = 0); uv: #V by 2; only vertices used by faces.
///   * a closed direction (Domain::closedU / closedV) is welded: the vertices of the side u = u1
///     are those of u = u0 (their uv carries u0), so closed surfaces give closed meshes;
///   * a side that collapses to one point (poleSides) becomes one vertex; faces that lose
///     vertices there lose them (a quad at a pole becomes a triangle; fewer than 3 left: dropped).
///   * faces are counter-clockwise in (u, v); vertices are numbered in order of first appearance
///     in the faces; the Mesh's edges are numbered by the tessellator (Mesh::fromTrusted: the
///     faces are conforming by construction). Results do not depend on the thread count.
///   * points are the surface's own values at the returned parameters (for BSplineSurface, bit
///     for bit those of evaluate()).
/// Errors: std::invalid_argument naming the argument (tolerance, depths, sizes, dimension), and
/// std::length_error when an adaptive tessellation would exceed its cell budget (maxCells).
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/surfaces/surface.hpp"

namespace lisse::surfaces {

struct Tessellation {
  Mesh mesh;
  std::vector<double> uv;  ///< #V by 2, the parameters of mesh's vertices
};

/// Output budget of the adaptive tessellators when the caller gives none: 2^19 cells (quadtree
/// leaves or 4-8 triangles), about 64 MB of output at most. Chosen so that the worst case (a
/// tolerance nothing meets, at any depth) ends, output or std::length_error, within a few
/// seconds on a loaded 2-core machine even for a Python callback surface (2^22 took 6-7 s for
/// a NURBS, 2^20 up to 8 s for a callback).
constexpr int64_t kDefaultMaxCells = int64_t(1) << 19;
/// Uniform grids: at most this many grid points (nu + 1)(nv + 1) / triangular grid points.
constexpr int64_t kMaxGridPoints = int64_t(1) << 26;

/// nu x nv cells of the uniform parameter grid (nu, nv >= 1): quads (a, b, c, d) per cell or two
/// triangles (a, b, c), (a, c, d) (all first triangles, then all second ones); cells are ordered
/// i-major (u); vertices in order of first appearance in the faces.
Tessellation tessellateUniform(const Surface& s, int64_t nu, int64_t nv, bool triangles);

struct QuadtreeOptions {
  double tolerance = 1e-3;  ///< > 0 and finite
  int maxDepth = 8;         ///< 0..kQuadtreeMaxDepth: leaves are at most maxDepth levels deep
  int minDepth = 1;         ///< 0..maxDepth: every cell is split at least this many times
  bool conforming = true;
  int64_t maxCells = kDefaultMaxCells;  ///< leaves allowed (std::length_error beyond)
};
constexpr int kQuadtreeMaxDepth = 24;

/// Adaptive quadtree over the parameter domain. A cell between minDepth and maxDepth is split
/// while the surface at its edge midpoints and centre departs by more than tolerance / 2 from the
/// cell's flat pieces (the bilinear interpolation of its corners and the triangles (00, 10, 11),
/// (00, 11, 01)): those five points are the corners the split creates, so every evaluation is
/// either an output vertex or the certificate of a leaf, and for a surface that is quadratic
/// over a cell the flat pieces are then within 2/3 tolerance everywhere. Levels are processed
/// breadth first, one batch of evaluations per level (per 2^15 cells of a larger level).
/// The budget fails fast: std::length_error as soon as the leaves the tree must have exceed it.
/// conforming = false: one quad per leaf (T-junctions where neighbours differ in size).
/// conforming = true: a leaf with no neighbour vertex on its edges is the two triangles above;
/// otherwise a fan from its centre through its corners and those vertices: crack-free, and
/// watertight on closed surfaces.
Tessellation tessellateQuadtree(const Surface& s, const QuadtreeOptions& options);

struct FourEightOptions {
  double tolerance = 1e-3;  ///< > 0 and finite
  int maxDepth = 16;        ///< 0..kFourEightMaxDepth bisections from the two root triangles
  int minDepth = 2;         ///< 0..maxDepth
  int64_t maxCells = kDefaultMaxCells;  ///< triangles allowed (std::length_error beyond)
};
constexpr int kFourEightMaxDepth = 40;

/// Adaptive 4-8 mesh: the domain is cut along its diagonal into two right triangles, and a
/// triangle is bisected at its hypotenuse while the surface at the midpoint of one of its edges
/// departs from the edge's chord midpoint by more than tolerance / 2 (the three points are the
/// vertices its next two bisections create; for a surface quadratic over the triangle the flat
/// triangle is then within 2/3 tolerance everywhere). A triangle whose hypotenuse neighbour is
/// coarser splits that neighbour first (ROAM's forced split, recursion at most maxDepth deep), so
/// the mesh is always conforming; closed directions pair triangles across the seam.
Tessellation tessellateFourEight(const Surface& s, const FourEightOptions& options);

/// A triangle-domain surface (e.g. BezierTriangleSurface: s, t >= 0, s + t <= 1) on the uniform
/// grid of n^2 triangles (n >= 1): nodes (i, j) at (s, t) = (i / n, j / n), i + j <= n, numbered
/// row by row in j; per cell (i, j): (ij, i+1 j, i j+1) and, when i + j + 2 <= n,
/// (i+1 j, i+1 j+1, i j+1). No welding (the triangle has no seams).
Tessellation tessellateTriangle(const Surface& s, int64_t n);

/// Max distance between the surface and a mesh's flat faces, measured at barycentric points
/// (a / samples, b / samples), a + b <= samples, of every triangle of each face's fan
/// (v0, vk, vk+1), mapped through the vertices' parameters: |S(sum b_i uv_i) - sum b_i P_i|. On a
/// closed direction a triangle spanning more than half the period takes its corners at u0 as u1
/// (a welded seam vertex); parameters are clamped to the domain. uv: #V by 2; samples >= 1.
/// Evaluates in batches of at most 2^20 points.
double parametricDeviation(const Surface& s, const Mesh& mesh, const double* uv, int samples);

}  // namespace lisse::surfaces
