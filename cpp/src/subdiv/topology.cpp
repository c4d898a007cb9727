// Level 0 of the hierarchy from a Mesh, with the base-level tagging of Far's
// TopologyRefinerFactoryBase::prepareComponentTagsAndSharpness, and the vertex rules.
#include "subdiv/topology.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lisse/core/errors.hpp"
#include "subdiv/rules.hpp"

namespace lisse::subdiv {

void vertexEdges(const Level& L, int32_t v, std::vector<int32_t>& edges,
                 std::vector<int32_t>* corners) {
  const int32_t start = L.vertCorner[v];
  if (start < 0) {  // isolated or non-manifold: the explicit list
    auto it = std::lower_bound(L.nonManifoldVerts.begin(), L.nonManifoldVerts.end(), v);
    if (it == L.nonManifoldVerts.end() || *it != v) return;
    const size_t k = it - L.nonManifoldVerts.begin();
    for (int32_t i = L.nonManifoldOffsets[k]; i < L.nonManifoldOffsets[k + 1]; ++i)
      edges.push_back(L.nonManifoldEdges[i]);
    return;
  }
  // OpenSubdiv's order: the leading edge of each face, then (on a boundary) the trailing edge of
  // the last face.
  int32_t c = start;
  for (;;) {
    edges.push_back(L.edgeOf(c));
    if (corners) corners->push_back(c);
    const int32_t p = L.prev(c);
    const int32_t t = L.cornerTwin[p];
    if (t < 0) {
      edges.push_back(L.edgeOf(p));
      return;
    }
    if (t == start) return;
    c = t;
  }
}

void tagRules(Level& L) {
  L.vertRule.assign(L.numVertices, rules::kRuleSmooth);
  L.specialVerts.clear();
  // Count sharp edges per vertex through the sparse list (the byte array doubles as counter).
  std::vector<int32_t> touched;
  std::vector<uint8_t> count(L.numVertices, 0);
  for (int32_t e : L.sharpEdges)
    for (int k = 0; k < 2; ++k) {
      const int32_t v = L.edgeVerts[2 * e + k];
      if (count[v] == 0) touched.push_back(v);
      if (count[v] < 3) ++count[v];
    }
  for (int32_t v : L.sharpVerts)
    if (count[v] == 0) {
      touched.push_back(v);
      count[v] = 0;
    }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  for (int32_t v : touched) {
    const rules::Rule r = rules::ruleOf(L.vertSharpness[v], count[v]);
    L.vertRule[v] = r;
    if (r != rules::kRuleSmooth) L.specialVerts.push_back(v);
  }
}

Level buildBaseLevel(const Mesh& cage, const Options& options) {
  Level L;
  const int32_t nV = cage.numVertices(), nF = cage.numFaces(), nE = cage.numEdges();
  const int64_t nC = cage.numCorners();
  L.numVertices = nV;
  L.numFaces = nF;
  L.numEdges = nE;
  const auto& sizes = cage.faceSizes();
  int uniform = nF > 0 ? sizes[0] : 4;
  for (int32_t f = 0; f < nF; ++f)
    if (sizes[f] != uniform) {
      uniform = 0;
      break;
    }
  if (options.scheme == Scheme::Loop)
    for (int32_t f = 0; f < nF; ++f)
      if (sizes[f] != 3)
        throw TopologyError("face " + std::to_string(f) + " has " + std::to_string(sizes[f]) +
                            " vertices; the loop scheme takes triangles only");
  L.faceSize = (uniform == 3 || uniform == 4) ? uniform : 0;
  if (L.faceSize == 0) {
    L.faceOffsets = cage.faceOffsets();
    L.cornerFace.resize(nC);
    for (int32_t f = 0; f < nF; ++f)
      for (int32_t c = L.faceOffsets[f]; c < L.faceOffsets[f + 1]; ++c) L.cornerFace[c] = f;
  }
  L.cornerVert = cage.faceVertices();
  L.edgeVerts = cage.edgeVertices();
  const auto& faceEdges = cage.faceEdges();
  L.cornerEdge.resize(nC);
  L.edgeCorner.assign(nE, -1);
  L.cornerTwin.assign(nC, -1);
  for (int64_t c = 0; c < nC; ++c) {
    const int32_t e = faceEdges[c];
    const int32_t dir = L.edgeVerts[2 * e] == L.cornerVert[c] ? 0 : 1;
    L.cornerEdge[c] = 2 * e + dir;
    if (L.edgeCorner[e] < 0) {
      L.edgeCorner[e] = static_cast<int32_t>(c);
    } else {
      L.cornerTwin[c] = L.edgeCorner[e];
      L.cornerTwin[L.edgeCorner[e]] = static_cast<int32_t>(c);
    }
  }

  // Vertex rings: OpenSubdiv starts an interior vertex at its first face and a boundary vertex
  // at the face whose leading edge is on the boundary. A vertex whose faces do not form one fan
  // (or that has none) is non-manifold.
  std::vector<int32_t> cornerCount(nV, 0), firstCorner(nV, -1), boundaryStart(nV, -1);
  std::vector<uint8_t> nonManifold(nV, 0);
  for (int64_t c = 0; c < nC; ++c) {
    const int32_t v = L.cornerVert[c];
    ++cornerCount[v];
    if (firstCorner[v] < 0) firstCorner[v] = static_cast<int32_t>(c);
    if (L.cornerTwin[c] < 0) {
      if (boundaryStart[v] >= 0) nonManifold[v] = 1;  // two fans
      boundaryStart[v] = static_cast<int32_t>(c);
    }
  }
  L.vertCorner.assign(nV, -1);
  for (int32_t v = 0; v < nV; ++v) {
    if (cornerCount[v] == 0) {
      nonManifold[v] = 1;
      continue;
    }
    if (nonManifold[v]) continue;
    const int32_t start = boundaryStart[v] >= 0 ? boundaryStart[v] : firstCorner[v];
    int32_t faces = 0, c = start;
    for (;;) {
      ++faces;
      const int32_t t = L.cornerTwin[L.prev(c)];
      if (t < 0 || t == start || faces > cornerCount[v]) break;
      c = t;
    }
    if (faces != cornerCount[v] || (boundaryStart[v] < 0 && L.cornerTwin[L.prev(c)] != start)) {
      nonManifold[v] = 1;
      continue;
    }
    L.vertCorner[v] = start;
  }
  {
    // Non-manifold vertices keep their edges in OpenSubdiv's creation order: ascending index.
    std::vector<std::vector<int32_t>> lists;
    for (int32_t v = 0; v < nV; ++v)
      if (nonManifold[v]) L.nonManifoldVerts.push_back(v);
    lists.resize(L.nonManifoldVerts.size());
    if (!lists.empty())
      for (int32_t e = 0; e < nE; ++e)
        for (int k = 0; k < 2; ++k) {
          const int32_t v = L.edgeVerts[2 * e + k];
          if (!nonManifold[v]) continue;
          auto it = std::lower_bound(L.nonManifoldVerts.begin(), L.nonManifoldVerts.end(), v);
          lists[it - L.nonManifoldVerts.begin()].push_back(e);
        }
    L.nonManifoldOffsets.assign(1, 0);
    for (auto& list : lists) {
      L.nonManifoldEdges.insert(L.nonManifoldEdges.end(), list.begin(), list.end());
      L.nonManifoldOffsets.push_back(static_cast<int32_t>(L.nonManifoldEdges.size()));
    }
  }

  // Sharpness in float, as Far stores it.
  const auto& es = cage.edgeSharpness();
  const auto& vs = cage.vertexSharpness();
  L.edgeSharpness.resize(nE);
  for (int32_t e = 0; e < nE; ++e) L.edgeSharpness[e] = static_cast<float>(es.empty() ? 0.0 : es[e]);
  L.vertSharpness.resize(nV);
  for (int32_t v = 0; v < nV; ++v) L.vertSharpness[v] = static_cast<float>(vs.empty() ? 0.0 : vs[v]);
  const auto& holes = cage.holes();
  if (std::any_of(holes.begin(), holes.end(), [](uint8_t h) { return h != 0; })) L.holes = holes;

  std::vector<uint8_t> derived(std::max(nE, nV), 0);
  for (int32_t e = 0; e < nE; ++e)
    if (L.cornerTwin[L.edgeCorner[e]] < 0) {
      L.edgeSharpness[e] = rules::kInfinite;  // boundaries are always sharpened
      derived[e] = 1;
    }
  for (int32_t e = 0; e < nE; ++e)
    if (L.edgeSharpness[e] > 0.0f) {
      L.sharpEdges.push_back(e);
      L.sharpEdgeDerived.push_back(derived[e]);
    }
  std::fill(derived.begin(), derived.end(), 0);
  for (int32_t v = 0; v < nV; ++v) {
    // A topological corner: one face and two edges (a single corner at a manifold vertex).
    const bool corner = cornerCount[v] == 1 && !nonManifold[v];
    if ((corner && options.boundary == Boundary::EdgeAndCorner) || nonManifold[v]) {
      L.vertSharpness[v] = rules::kInfinite;
      derived[v] = 1;
    }
  }
  for (int32_t v = 0; v < nV; ++v)
    if (L.vertSharpness[v] > 0.0f) {
      L.sharpVerts.push_back(v);
      L.sharpVertDerived.push_back(derived[v]);
    }
  tagRules(L);
  return L;
}

}  // namespace lisse::subdiv
