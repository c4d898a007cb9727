#include "lisse/mesh/split_non_manifold.hpp"

#include <algorithm>
#include <stdexcept>

#include "lisse/mesh/manifold.hpp"

namespace lisse {
namespace {

Mesh withFaces(const Mesh& like, const std::vector<int32_t>& vertexMap,
               std::vector<int32_t> faceVertices) {
  const auto& p = like.points();
  std::vector<double> points(3 * vertexMap.size());
  for (size_t v = 0; v < vertexMap.size(); ++v)
    std::copy_n(p.begin() + 3 * static_cast<size_t>(vertexMap[v]), 3, points.begin() + 3 * v);
  return Mesh(std::move(points), like.faceSizes(), std::move(faceVertices));
}

// One round: a vertex per fan, a vertex of its own for a corner whose face already visits that
// fan, and for each non-manifold edge a vertex of its own for the corner entering it in each
// face but its first face and the first one running against that. Returns false when the
// mesh was already manifold (nothing changed).
bool splitOnce(const Mesh& mesh, std::vector<int32_t>& vertexMap,
               std::vector<int32_t>& faceVertices) {
  const std::vector<uint8_t> ok = manifoldEdgeFlags(mesh);
  const std::vector<int32_t> fan = cornerFans(mesh, ok);
  const auto& fv = mesh.faceVertices();
  const auto& fe = mesh.faceEdges();
  const auto& ev = mesh.edgeVertices();
  const auto& off = mesh.faceOffsets();
  const int32_t nc = static_cast<int32_t>(fv.size());

  // Corners that must leave their fan: those starting a non-manifold edge in a face beyond the
  // edge's first face and its first opposite one.
  std::vector<uint8_t> detach(nc, 0);
  {
    std::vector<int32_t> first(mesh.numEdges(), -1), opposite(mesh.numEdges(), -1);
    for (int32_t c = 0; c < nc; ++c) {
      const int32_t e = fe[c];
      if (ok[e]) continue;
      const bool along = fv[c] == ev[2 * e];
      if (first[e] < 0) {
        first[e] = c;
      } else if (opposite[e] < 0 && ev[2 * e] != ev[2 * e + 1] &&
                 along != (fv[first[e]] == ev[2 * e])) {
        opposite[e] = c;
      } else {
        detach[c] = 1;
      }
    }
  }
  bool changed = std::find(detach.begin(), detach.end(), 1) != detach.end();
  const size_t before = vertexMap.size();
  std::vector<int32_t> fanVertex(nc, -1);  // per fan root corner: its output vertex
  std::vector<uint8_t> taken(mesh.numVertices(), 0);
  std::vector<int32_t> lastFace(vertexMap.size() + nc, -1);  // per output vertex: last face seen
  std::vector<int32_t> out(nc);
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      int32_t w = -1;
      if (!detach[c]) {
        int32_t& fw = fanVertex[fan[c]];
        if (fw < 0) {
          if (!taken[fv[c]]) {
            taken[fv[c]] = 1;
            fw = fv[c];
          } else {
            fw = static_cast<int32_t>(vertexMap.size());
            vertexMap.push_back(vertexMap[fv[c]]);
          }
        }
        w = fw;
      }
      if (w < 0 || lastFace[w] == f) {  // detached, or its face visits this fan again
        w = static_cast<int32_t>(vertexMap.size());
        vertexMap.push_back(vertexMap[fv[c]]);
      }
      lastFace[w] = f;
      out[c] = w;
    }
  changed = changed || vertexMap.size() != before;
  faceVertices = std::move(out);
  return changed;
}

}  // namespace

SplitNonManifold splitNonManifold(const Mesh& mesh) {
  SplitNonManifold r;
  r.vertexMap.resize(mesh.numVertices());
  for (int32_t v = 0; v < mesh.numVertices(); ++v) r.vertexMap[v] = v;
  std::vector<int32_t> faceVertices;
  const Mesh* current = &mesh;
  // Each round that changes anything adds a vertex, and a mesh whose corners all have vertices
  // of their own is manifold, so this ends within #corners rounds (in practice one or two).
  for (int64_t round = 0; round <= mesh.numCorners(); ++round) {
    if (!splitOnce(*current, r.vertexMap, faceVertices)) break;
    r.mesh = withFaces(mesh, r.vertexMap, std::move(faceVertices));
    current = &r.mesh;
  }
  if (current == &mesh) r.mesh = Mesh(mesh.points(), mesh.faceSizes(), mesh.faceVertices());
  if (!r.mesh.isManifold()) throw std::logic_error("splitNonManifold: did not converge");

  // Tags: by corner for edges (output corner c is input corner c), by vertex map for corners.
  Mesh& out = r.mesh;
  std::vector<double> edgeSharpness(out.numEdges(), 0.0);
  for (size_t c = 0; c < out.faceEdges().size(); ++c) {
    double& s = edgeSharpness[out.faceEdges()[c]];
    s = std::max(s, mesh.edgeSharpness()[mesh.faceEdges()[c]]);
  }
  out.setAllEdgeSharpness(std::move(edgeSharpness));
  std::vector<double> vertexSharpness(out.numVertices());
  for (int32_t v = 0; v < out.numVertices(); ++v)
    vertexSharpness[v] = mesh.vertexSharpness()[r.vertexMap[v]];
  out.setAllVertexSharpness(std::move(vertexSharpness));
  out.setAllHoles(mesh.holes());
  out.tags() = mesh.tags();
  out.setFaceVarying(mesh.faceVarying());
  return r;
}

}  // namespace lisse
