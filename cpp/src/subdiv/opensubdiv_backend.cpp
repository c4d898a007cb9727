// The OpenSubdiv backend: the same subdivision request run through Far (TopologyDescriptor ->
// TopologyRefiner -> PrimvarRefinerReal<double>). It is the reference our own kernels are checked
// against, so it stays a plain, literal use of OpenSubdiv's API.
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "backend/opensubdiv_refiner.hpp"
#include "core/unit_frame.hpp"

namespace lisse::subdiv {
namespace {

namespace Far = OpenSubdiv::Far;

constexpr int kMaxLevels = 15;  // OpenSubdiv's 4-bit refinement level

using osd::Rows;

void checkRequest(const Mesh& cage, const Options& options, int levels) {
  if (levels < 0 || levels > kMaxLevels)
    throw std::invalid_argument("levels: " + std::to_string(levels) +
                                " is out of range; OpenSubdiv accepts 0 to 15");
  if (levels > 0 && cage.numFaces() == 0)
    throw std::invalid_argument("mesh: OpenSubdiv cannot refine a mesh without faces");
  osd::requireTriangles(cage, options);  // even at level 0
}

// The refiner of the cage (its face-varying channel included), refined `levels` levels with full
// topology in the last one.
std::unique_ptr<Far::TopologyRefiner> refine(const Mesh& cage, const Options& options,
                                             int levels) {
  const auto& fvar = cage.faceVarying();
  auto refiner = fvar ? osd::baseRefiner(cage, options,
                                         static_cast<int>(fvar->values.size() / fvar->width),
                                         fvar->indices.data())
                      : osd::baseRefiner(cage, options);
  osd::refineUniform(*refiner, levels);
  return refiner;
}

// Refines flat rows (values: #N by width) level by level; interpolate(level, src, dst) is one of
// PrimvarRefiner's Interpolate calls and count(level) the number of rows at that level.
template <typename Interpolate, typename Count>
std::vector<double> refineRows(std::vector<double> values, int width, int levels,
                               Interpolate interpolate, Count count) {
  for (int level = 1; level <= levels; ++level) {
    std::vector<double> next(static_cast<size_t>(count(level)) * width);
    Rows src{values.data(), width}, dst{next.data(), width};
    interpolate(level, src, dst);
    values.swap(next);
  }
  return values;
}

}  // namespace

Mesh subdivideOpenSubdiv(const Mesh& cage, const Options& options, int levels) {
  checkRequest(cage, options, levels);
  if (levels == 0) return cage;
  auto refiner = refine(cage, options, levels);
  Far::PrimvarRefinerReal<double> primvar(*refiner);

  // (as subdivide(): points near the ends of double's range refined scaled by a power of two)
  const int e = core::meshFrame(cage, core::kRefinementWindow);
  std::vector<double> scaled;
  if (e) scaled = cage.points(), core::scaleByPowerOfTwo(scaled, -e);
  std::vector<double> points = refineRows(
      e ? scaled : cage.points(), 3, levels,
      [&](int l, const Rows& src, Rows& dst) { primvar.Interpolate(l, src, dst); },
      [&](int l) { return refiner->GetLevel(l).GetNumVertices(); });
  core::scaleByPowerOfTwo(points, e);

  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  const int32_t nf = last.GetNumFaces(), ne = last.GetNumEdges(), nv = last.GetNumVertices();
  std::vector<int32_t> faceSizes(nf), faceVertices, faceEdges, edgeVertices(2 * ne);
  faceVertices.reserve(last.GetNumFaceVertices());
  faceEdges.reserve(last.GetNumFaceVertices());
  for (int32_t f = 0; f < nf; ++f) {
    auto verts = last.GetFaceVertices(f);
    auto edges = last.GetFaceEdges(f);  // edge k joins corners k and k+1, as in lisse
    faceSizes[f] = verts.size();
    faceVertices.insert(faceVertices.end(), verts.begin(), verts.end());
    faceEdges.insert(faceEdges.end(), edges.begin(), edges.end());
  }
  for (int32_t e = 0; e < ne; ++e) {
    auto ends = last.GetEdgeVertices(e);
    edgeVertices[2 * e] = ends[0];
    edgeVertices[2 * e + 1] = ends[1];
  }
  std::vector<int32_t> faceOffsets = faceOffsetsOf(faceSizes);

  // OpenSubdiv also stores sharpness it derives from the options and the topology at every
  // level: boundary and non-manifold edges infinitely sharp, topological corners pinned by
  // edge-and-corner, non-manifold vertices. Those are not the user's tags and every refinement
  // derives them again, so the output keeps only what the cage's own tags became.
  const bool pinCorners = options.boundary == Boundary::EdgeAndCorner;
  std::vector<double> edgeSharpness(ne, 0.0), vertexSharpness(nv, 0.0);
  for (int32_t e = 0; e < ne; ++e)
    if (!last.IsEdgeBoundary(e) && !last.IsEdgeNonManifold(e))
      edgeSharpness[e] = last.GetEdgeSharpness(e);
  for (int32_t v = 0; v < nv; ++v) {
    const bool corner = last.GetVertexFaces(v).size() == 1 && last.GetVertexEdges(v).size() == 2;
    if (!(pinCorners && corner) && !last.IsVertexNonManifold(v))
      vertexSharpness[v] = last.GetVertexSharpness(v);
  }
  // Holes as Far tags them: the user's and their children, and (boundary none) the faces at
  // boundary vertices that Far excludes from the limit surface, at every level. A file written
  // from the result then shows only the faces a renderer of OpenSubdiv's semantics draws.
  std::vector<uint8_t> holes(nf, 0);
  for (int32_t f = 0; f < nf; ++f) holes[f] = last.IsFaceHole(f) ? 1 : 0;

  Mesh out = Mesh::fromTrusted(std::move(points), std::move(faceSizes), std::move(faceOffsets),
                               std::move(faceVertices), std::move(edgeVertices),
                               std::move(faceEdges), std::move(edgeSharpness),
                               std::move(vertexSharpness), std::move(holes));
  out.tags() = cage.tags();

  if (const auto& fvar = cage.faceVarying()) {
    FaceVarying refined;
    refined.width = fvar->width;
    refined.values = refineRows(
        fvar->values, fvar->width, levels,
        [&](int l, const Rows& src, Rows& dst) { primvar.InterpolateFaceVarying(l, src, dst); },
        [&](int l) { return refiner->GetLevel(l).GetNumFVarValues(); });
    refined.indices.reserve(out.numCorners());
    for (int32_t f = 0; f < nf; ++f) {
      auto values = last.GetFaceFVarValues(f);
      refined.indices.insert(refined.indices.end(), values.begin(), values.end());
    }
    out.setFaceVarying(std::move(refined));
  }
  return out;
}

SparseMatrix openSubdivStencils(const Mesh& cage, const Options& options, int levels) {
  checkRequest(cage, options, levels);
  SparseMatrix m;
  m.cols = cage.numVertices();
  if (levels == 0) {  // the identity: OpenSubdiv makes no stencils without refinement
    m.rows = m.cols;
    m.rowOffsets.resize(m.cols + 1);
    for (int32_t v = 0; v <= m.cols; ++v) m.rowOffsets[v] = v;
    for (int32_t v = 0; v < m.cols; ++v) m.columns.push_back(v);
    m.weights.assign(m.cols, 1.0);
    return m;
  }
  auto refiner = refine(cage, options, levels);

  Far::StencilTableFactoryReal<double>::Options so;
  so.generateIntermediateLevels = false;  // rows for the finest level only
  so.factorizeIntermediateLevels = true;  // columns are base vertices
  so.generateOffsets = true;
  so.maxLevel = levels;
  osd::startMessages();
  std::unique_ptr<const Far::StencilTableReal<double>> table(
      Far::StencilTableFactoryReal<double>::Create(*refiner, so));
  if (!table) throw std::runtime_error("OpenSubdiv could not build stencils: " + osd::messages());

  m.rows = table->GetNumStencils();
  const auto& sizes = table->GetSizes();
  const auto& offsets = table->GetOffsets();
  const auto& indices = table->GetControlIndices();
  const auto& weights = table->GetWeights();
  m.rowOffsets.resize(m.rows + 1, 0);
  m.columns.reserve(indices.size());
  m.weights.reserve(weights.size());
  for (int64_t r = 0; r < m.rows; ++r) {
    for (int k = 0; k < sizes[r]; ++k) {
      m.columns.push_back(indices[offsets[r] + k]);
      m.weights.push_back(weights[offsets[r] + k]);
    }
    m.rowOffsets[r + 1] = static_cast<int64_t>(m.columns.size());
  }
  return m;
}

}  // namespace lisse::subdiv
