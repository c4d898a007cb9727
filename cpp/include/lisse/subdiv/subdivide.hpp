#pragma once
/// Uniform subdivision of a lisse::Mesh with OpenSubdiv 3.5's semantics (semi-sharp creases,
/// corners, holes, boundary modes, Chaikin, smooth triangles).
///
/// Vertex and face order of every level is OpenSubdiv's (Vtr) default
/// (orderVerticesFromFacesFirst = false): children of vertices first (each keeps its parent's
/// index), then children of faces, then children of edges; child faces by parent face, corner by
/// corner. So results can be compared with OpenSubdiv by index.
///
/// The refined mesh carries the sharpness and holes the user gave, decayed level by level; tags
/// that OpenSubdiv derives again at every level (infinitely sharp boundary edges, pinned
/// corners under edge-and-corner, sharpened non-manifold vertices, boundary faces made holes
/// under boundary=none) are not stored, so refining the result again gives what refining once
/// by more levels gives.
#include <cstdint>
#include <vector>

#include "lisse/core/sparse_matrix.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::subdiv {

/// Plan's matrices and OpenSubdiv's stencil tables: lisse/core/sparse_matrix.hpp (CSR).
using SparseMatrix = core::SparseMatrix;

/// Our own kernels: the refined mesh after `levels` levels, carrying the children's edge and
/// vertex sharpness and holes (so one level twice equals two levels once). Throws
/// std::invalid_argument for bad options or levels, TopologyError for faces a scheme cannot take
/// (Loop: non-triangles, naming the face). Points beyond about 1e289 (or below 1e-289) are
/// refined scaled by a power of two, exactly, so sums near double's largest do not overflow.
Mesh subdivide(const Mesh& cage, const Options& options, int levels);
/// The same with an explicit memory limit in bytes (0 = lisse::core::memoryLimit()): a request
/// whose estimate (estimateBytes in plan.hpp) exceeds it is refused up front with
/// core::MemoryLimitError (a std::invalid_argument) stating the estimate and the limit.
Mesh subdivide(const Mesh& cage, const Options& options, int levels, int64_t maxBytes);

/// The same request through OpenSubdiv's Far (TopologyDescriptor -> TopologyRefiner ->
/// PrimvarRefinerReal<double>), returning OpenSubdiv's faces and child sharpness.
Mesh subdivideOpenSubdiv(const Mesh& cage, const Options& options, int levels);

/// OpenSubdiv's StencilTableReal<double> for the same refinement (finest level only, rows in
/// OpenSubdiv's vertex order): the reference for Plan::matrix().
SparseMatrix openSubdivStencils(const Mesh& cage, const Options& options, int levels);

}  // namespace lisse::subdiv
