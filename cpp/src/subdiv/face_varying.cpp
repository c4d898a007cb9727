// The face-varying channel as a cage of its own (Vtr's FVarLevel rules for the six linear
// interpolation modes as sharpness), and its refinement by a Plan.
#include "lisse/subdiv/face_varying.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "lisse/subdiv/plan.hpp"
#include "subdiv/topology.hpp"

namespace lisse::subdiv {
namespace {
constexpr double kInfinite = 10.0;  // OpenSubdiv's infinitely sharp
}

FaceVaryingCage faceVaryingCage(const Mesh& mesh, const std::vector<double>& values, int width,
                                const std::vector<int32_t>& indices, FVarLinear mode,
                                Boundary boundary) {
  const auto& fv = mesh.faceVertices();
  const auto& off = mesh.faceOffsets();
  const auto& fe = mesh.faceEdges();
  const int64_t C = mesh.numCorners();
  const int32_t nv = mesh.numVertices(), nf = mesh.numFaces();
  if (width < 1) throw std::invalid_argument("values: expected at least one column");
  const int64_t T = static_cast<int64_t>(values.size()) / width;
  if (static_cast<int64_t>(indices.size()) != C)
    throw std::invalid_argument("indices: expected one per face corner (" + std::to_string(C) +
                                "), got " + std::to_string(indices.size()));
  for (int64_t c = 0; c < C; ++c)
    if (indices[c] < 0 || indices[c] >= T)
      throw std::invalid_argument("indices: values out of range 0.." + std::to_string(T - 1) +
                                  " (corner " + std::to_string(c) + " has " +
                                  std::to_string(indices[c]) + ")");
  std::vector<int32_t> next(C);
  for (int32_t f = 0; f < nf; ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) next[c] = c + 1 < off[f + 1] ? c + 1 : off[f];

  // (vertex, value) pairs, numbered in (vertex, value) order: the face-varying cage's vertices.
  std::vector<int64_t> key(C);
  for (int64_t c = 0; c < C; ++c) key[c] = static_cast<int64_t>(fv[c]) * T + indices[c];
  std::vector<int64_t> order(C);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return key[a] < key[b] || (key[a] == key[b] && a < b);
  });
  std::vector<int32_t> pair(C);
  std::vector<int32_t> pairVertex, pairValue;
  for (int64_t k = 0; k < C; ++k) {
    const int64_t c = order[k];
    if (k == 0 || key[c] != key[order[k - 1]]) {
      pairVertex.push_back(fv[c]);
      pairValue.push_back(indices[c]);
    }
    pair[c] = static_cast<int32_t>(pairVertex.size()) - 1;
  }
  const int32_t P = static_cast<int32_t>(pairVertex.size());
  std::vector<int32_t> cornersOfPair(P, 0), facesOfVertex(nv, 0), valuesOfVertex(nv, 0);
  for (int64_t c = 0; c < C; ++c) ++cornersOfPair[pair[c]], ++facesOfVertex[fv[c]];
  for (int32_t p = 0; p < P; ++p) ++valuesOfVertex[pairVertex[p]];

  // Per corner: faces on its vertex edge, faces on its face-varying edge (same pair of pairs).
  std::vector<int32_t> edgeFaces(mesh.numEdges(), 0);
  for (int64_t c = 0; c < C; ++c) ++edgeFaces[fe[c]];
  std::vector<int64_t> pkey(C);
  for (int64_t c = 0; c < C; ++c) {
    const int64_t a = pair[c], b = pair[next[c]];
    pkey[c] = std::min(a, b) * P + std::max(a, b);
  }
  std::vector<int64_t> sortedKeys(pkey);
  std::sort(sortedKeys.begin(), sortedKeys.end());
  auto pfaces = [&](int64_t c) {
    const auto range = std::equal_range(sortedKeys.begin(), sortedKeys.end(), pkey[c]);
    return static_cast<int32_t>(range.second - range.first);
  };
  // Non-manifold edges and vertices as Vtr sees them: such an edge is infinitely sharp in the
  // channel as in the mesh, and every value of a non-manifold vertex whose values are not all
  // one is a corner (FVarLevel's "allCornersAreSharp" for _nonManifold vertices).
  std::vector<uint8_t> nonManifoldCorner(C, 0), nonManifoldVertex(nv, 0);
  {
    Options vertexOptions;
    vertexOptions.boundary = boundary;
    const Level L = buildBaseLevel(mesh, vertexOptions);
    for (int32_t v : L.nonManifoldVerts) nonManifoldVertex[v] = 1;
    if (!L.nonManifoldEdgeList.empty())
      for (int32_t c : L.nonManifoldEdgeCorners) nonManifoldCorner[c] = 1;
  }
  const auto& es = mesh.edgeSharpness();
  auto cornerSharp = [&](int64_t c) {
    return nonManifoldCorner[c] ? kInfinite : es.empty() ? 0.0 : es[fe[c]];
  };

  std::vector<uint8_t> mismatch(nv, 0), geoBoundary(nv, 0);
  std::vector<int32_t> infEdges(P, 0);
  for (int64_t c = 0; c < C; ++c) {
    const int32_t vf = edgeFaces[fe[c]], pf = pfaces(c);
    const int32_t va = fv[c], vb = fv[next[c]];
    if (vf >= 2 && pf < vf) mismatch[va] = mismatch[vb] = 1;  // a seam
    if (vf == 1) geoBoundary[va] = geoBoundary[vb] = 1;
    if (pf >= 2 && cornerSharp(c) >= kInfinite) ++infEdges[pair[c]], ++infEdges[pair[next[c]]];
  }

  std::vector<double> vsharp(nv, 0.0);
  if (!mesh.vertexSharpness().empty()) vsharp = mesh.vertexSharpness();
  if (boundary == Boundary::EdgeAndCorner)  // Far sharpens topological corners (1 face, 2 edges)
    for (int32_t v = 0; v < nv; ++v)
      if (facesOfVertex[v] == 1 && geoBoundary[v]) vsharp[v] = kInfinite;
  std::vector<double> sharpPair(P);
  std::vector<uint8_t> inf(P, 0);
  for (int32_t p = 0; p < P; ++p) sharpPair[p] = vsharp[pairVertex[p]];
  if (mode == FVarLinear::All) {
    std::fill(inf.begin(), inf.end(), 1);
  } else if (mode == FVarLinear::Boundaries) {
    for (int32_t p = 0; p < P; ++p) inf[p] = mismatch[pairVertex[p]] || geoBoundary[pairVertex[p]];
  } else if (mode != FVarLinear::None) {
    for (int32_t p = 0; p < P; ++p) inf[p] = cornersOfPair[p] == 1;
    if (mode == FVarLinear::CornersPlus1 || mode == FVarLinear::CornersPlus2) {
      // a vertex with two values: its values are corners when either has an infinitely sharp
      // interior edge in its span (plus2: or is a single-face span); darts (one value at a
      // mismatched interior vertex) are corners under plus2
      std::vector<uint8_t> dep(nv, 0);
      for (int32_t p = 0; p < P; ++p) {
        const int32_t v = pairVertex[p];
        if (!mismatch[v]) continue;
        const int32_t nvals = valuesOfVertex[v];
        if (nvals > 2) inf[p] = 1;
        if (nvals == 2) {
          dep[v] |= infEdges[p] > 0;
          if (mode == FVarLinear::CornersPlus2) dep[v] |= cornersOfPair[p] == 1;
        }
        if (mode == FVarLinear::CornersPlus2 && nvals == 1 && !geoBoundary[v]) inf[p] = 1;
      }
      for (int32_t p = 0; p < P; ++p) {
        const int32_t v = pairVertex[p];
        if (mismatch[v] && valuesOfVertex[v] == 2 && dep[v]) inf[p] = 1;
      }
    }
  }
  for (int32_t p = 0; p < P; ++p)
    if (mismatch[pairVertex[p]] && nonManifoldVertex[pairVertex[p]]) inf[p] = 1;
  for (int32_t p = 0; p < P; ++p)
    if (inf[p]) sharpPair[p] = kInfinite;

  FaceVaryingCage out;
  out.cage = Mesh(std::vector<double>(3 * static_cast<size_t>(P), 0.0), mesh.faceSizes(),
                  std::vector<int32_t>(pair.begin(), pair.end()));
  // corner c of the cage is corner c of the mesh: its edge takes the mesh edge's sharpness
  std::vector<double> esharp(out.cage.numEdges(), 0.0);
  const auto& cfe = out.cage.faceEdges();
  for (int64_t c = 0; c < C; ++c)
    esharp[cfe[c]] = mode == FVarLinear::All ? kInfinite : cornerSharp(c);
  out.cage.setAllEdgeSharpness(std::move(esharp));
  out.cage.setAllVertexSharpness(std::move(sharpPair));
  if (mesh.hasHoles()) out.cage.setAllHoles(mesh.holes());
  out.values.resize(static_cast<size_t>(P) * width);
  for (int32_t p = 0; p < P; ++p)
    std::copy_n(values.begin() + static_cast<int64_t>(pairValue[p]) * width, width,
                out.values.begin() + static_cast<int64_t>(p) * width);
  return out;
}

FaceVaryingLevel refineFaceVarying(const Mesh& mesh, const Options& options, int level,
                                   const std::vector<double>& values, int width,
                                   const std::vector<int32_t>& indices) {
  const FVarLinear mode =
      options.scheme == Scheme::Bilinear ? FVarLinear::All : options.fvarLinear;
  FaceVaryingCage fc = faceVaryingCage(mesh, values, width, indices, mode, options.boundary);
  // corners are sharpened explicitly in the cage, so its own boundary rule is edge-only
  Options o = options;
  o.boundary = Boundary::EdgeOnly;
  // All linear: Far refines the values linearly at every level (face centroids, edge midpoints,
  // vertices kept), which the bilinear scheme is; sharpening alone does not make the smooth
  // edges inside a refined non-quad linear from the second level on.
  if (mode == FVarLinear::All && o.scheme == Scheme::CatmullClark) o.scheme = Scheme::Bilinear;
  const Plan plan(fc.cage, o, level);
  FaceVaryingLevel out;
  out.values = plan.refine(fc.values, width);
  out.indices = plan.mesh().faceVertices();
  return out;
}

}  // namespace lisse::subdiv
