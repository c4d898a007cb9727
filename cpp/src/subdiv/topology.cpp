// Level 0 of the hierarchy from a Mesh, with the base-level tagging of Far's
// TopologyRefinerFactoryBase::prepareComponentTagsAndSharpness, and the vertex rules.
#include "subdiv/topology.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "lisse/core/errors.hpp"
#include "subdiv/rules.hpp"

namespace lisse::subdiv {

void vertexEdges(const Level& L, int32_t v, std::vector<int32_t>& edges,
                 std::vector<int32_t>* corners) {
  const int32_t start = L.vertCorner[v];
  if (start < 0) {  // isolated or non-manifold: the explicit lists
    auto it = std::lower_bound(L.nonManifoldVerts.begin(), L.nonManifoldVerts.end(), v);
    if (it == L.nonManifoldVerts.end() || *it != v) return;
    const size_t k = it - L.nonManifoldVerts.begin();
    for (int32_t i = L.nonManifoldOffsets[k]; i < L.nonManifoldOffsets[k + 1]; ++i)
      edges.push_back(L.nonManifoldEdges[i]);
    if (corners)
      for (int32_t i = L.nonManifoldCornerOffsets[k]; i < L.nonManifoldCornerOffsets[k + 1]; ++i)
        corners->push_back(L.nonManifoldCorners[i]);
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

namespace {

// Vtr's edges from the face vertices alone (Level::completeTopologyFromFaceVertices): faces in
// order, each corner's edge found among its first vertex's edges so far (either direction) or
// made new. An edge becomes non-manifold on its third face, on a second face that runs it in
// the same direction, or on meeting its own face again (which then gets a new instance of the
// edge); a degenerate edge (v, v) is always new and non-manifold.
struct FarEdges {
  std::vector<int32_t> edgeVerts, cornerEdge;
  std::vector<uint8_t> nonManifold;
};

FarEdges farEdges(const Mesh& cage) {
  FarEdges out;
  const auto& fv = cage.faceVertices();
  const auto& off = cage.faceOffsets();
  const int32_t nF = cage.numFaces();
  const uint64_t nV = static_cast<uint64_t>(cage.numVertices());
  // Vtr searches the first vertex's edges in creation order, so it finds the earliest edge of
  // the pair: a hash map of the first edge per vertex pair (no quadratic search at big fans).
  std::unordered_map<uint64_t, int32_t> firstOfPair;
  firstOfPair.reserve(fv.size());
  std::vector<int32_t> lastFace, faceCount;
  out.cornerEdge.resize(fv.size());
  for (int32_t f = 0; f < nF; ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      const int32_t v0 = fv[c], v1 = fv[c + 1 < off[f + 1] ? c + 1 : off[f]];
      const uint64_t key = static_cast<uint64_t>(std::min(v0, v1)) * nV + std::max(v0, v1);
      int32_t e = -1;
      if (v0 != v1) {
        auto it = firstOfPair.find(key);
        if (it != firstOfPair.end()) e = it->second;
      }
      bool nonManifold = v0 == v1;
      if (e >= 0) {
        if (lastFace[e] == f) {
          out.nonManifold[e] = 1;
          nonManifold = true;
          e = -1;
        } else if (faceCount[e] > 1 || out.edgeVerts[2 * e] == v0) {
          out.nonManifold[e] = 1;
        }
      }
      if (e < 0) {
        e = static_cast<int32_t>(lastFace.size());
        out.edgeVerts.insert(out.edgeVerts.end(), {v0, v1});
        out.nonManifold.push_back(nonManifold);
        lastFace.push_back(-1);
        faceCount.push_back(0);
        if (v0 != v1) firstOfPair.emplace(key, e);  // keeps an earlier edge of the pair
      }
      lastFace[e] = f;
      ++faceCount[e];
      out.cornerEdge[c] = e;
    }
  return out;
}

// True when the cage's own edges are Vtr's kind: each in one face, or in two faces running it
// in opposite directions (then the kernel keeps the cage's numbering).
bool manifoldEdges(const Mesh& cage) {
  const auto& fe = cage.faceEdges();
  const auto& fv = cage.faceVertices();
  const auto& ev = cage.edgeVertices();
  std::vector<int32_t> first(cage.numEdges(), -1);
  std::vector<uint8_t> count(cage.numEdges(), 0);
  for (size_t c = 0; c < fe.size(); ++c) {
    const int32_t e = fe[c];
    if (ev[2 * e] == ev[2 * e + 1] || ++count[e] > 2) return false;
    if (count[e] == 1) {
      first[e] = static_cast<int32_t>(c);
    } else if ((ev[2 * e] == fv[c]) == (ev[2 * e] == fv[first[e]])) {
      return false;  // same direction (or the same face twice, which runs it both ways only
                     // when the face doubles back, a case Vtr also splits)
    }
  }
  // An edge twice in one face: Vtr makes a second instance.
  const auto& off = cage.faceOffsets();
  for (int32_t f = 0; f < cage.numFaces(); ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c)
      if (count[fe[c]] == 2 && first[fe[c]] >= off[f] && first[fe[c]] != c) return false;
  return true;
}

}  // namespace

Level buildBaseLevel(const Mesh& cage, const Options& options) {
  Level L;
  const int32_t nV = cage.numVertices(), nF = cage.numFaces();
  const int64_t nC = cage.numCorners();
  L.numVertices = nV;
  L.numFaces = nF;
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

  // Edges: the cage's when they are all manifold, else Vtr's rebuilt from the face vertices.
  const bool own = !manifoldEdges(cage);
  FarEdges far;
  if (own) far = farEdges(cage);
  L.edgeVerts = own ? far.edgeVerts : cage.edgeVertices();
  const std::vector<int32_t>& faceEdges = own ? far.cornerEdge : cage.faceEdges();
  const int32_t nE = static_cast<int32_t>(L.edgeVerts.size() / 2);
  L.numEdges = nE;
  std::vector<uint8_t> edgeNonManifold = own ? far.nonManifold : std::vector<uint8_t>(nE, 0);
  std::vector<int32_t> edgeFaces(nE, 0);
  L.cornerEdge.resize(nC);
  L.edgeCorner.assign(nE, -1);
  L.cornerTwin.assign(nC, -1);
  for (int64_t c = 0; c < nC; ++c) {
    const int32_t e = faceEdges[c];
    const int32_t dir = L.edgeVerts[2 * e] == L.cornerVert[c] ? 0 : 1;
    L.cornerEdge[c] = 2 * e + dir;
    ++edgeFaces[e];
    if (L.edgeCorner[e] < 0) L.edgeCorner[e] = static_cast<int32_t>(c);
  }
  for (int64_t c = 0; c < nC; ++c) {  // twins across manifold interior edges only
    const int32_t e = faceEdges[c], first = L.edgeCorner[e];
    if (edgeFaces[e] == 2 && !edgeNonManifold[e] && first != c) {
      L.cornerTwin[c] = first;
      L.cornerTwin[first] = static_cast<int32_t>(c);
    }
  }
  if (own) {
    for (int32_t e = 0; e < nE; ++e)
      if (edgeNonManifold[e]) L.nonManifoldEdgeList.push_back(e);
    L.nonManifoldEdgeCornerOffsets.assign(1, 0);
    std::vector<int32_t> slot(nE, -1);
    for (size_t k = 0; k < L.nonManifoldEdgeList.size(); ++k) {
      const int32_t e = L.nonManifoldEdgeList[k];
      slot[e] = static_cast<int32_t>(k);
      L.nonManifoldEdgeCornerOffsets.push_back(L.nonManifoldEdgeCornerOffsets.back() +
                                               edgeFaces[e]);
    }
    L.nonManifoldEdgeCorners.resize(L.nonManifoldEdgeCornerOffsets.back());
    std::vector<int32_t> fill(L.nonManifoldEdgeList.size(), 0);
    for (int64_t c = 0; c < nC; ++c) {
      const int32_t k = slot[faceEdges[c]];
      if (k >= 0) L.nonManifoldEdgeCorners[L.nonManifoldEdgeCornerOffsets[k] + fill[k]++] =
          static_cast<int32_t>(c);
    }
  }

  // Vertex rings: OpenSubdiv starts an interior vertex at its first face and a boundary vertex
  // at the face whose leading edge is on the boundary. A vertex on a non-manifold edge, whose
  // faces do not form one fan, or that has none, is non-manifold.
  std::vector<int32_t> cornerCount(nV, 0), firstCorner(nV, -1), boundaryStart(nV, -1);
  std::vector<uint8_t> nonManifold(nV, 0);
  for (int32_t e : L.nonManifoldEdgeList) nonManifold[L.edgeVerts[2 * e]] =
      nonManifold[L.edgeVerts[2 * e + 1]] = 1;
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
    // Non-manifold vertices keep Vtr's creation order: edges by ascending index (a degenerate
    // edge twice), faces by corner.
    for (int32_t v = 0; v < nV; ++v)
      if (nonManifold[v]) L.nonManifoldVerts.push_back(v);
    const size_t nM = L.nonManifoldVerts.size();
    std::vector<int32_t> slot(nV, -1);
    for (size_t k = 0; k < nM; ++k) slot[L.nonManifoldVerts[k]] = static_cast<int32_t>(k);
    std::vector<std::vector<int32_t>> edges(nM), corners(nM);
    if (nM)
      for (int32_t e = 0; e < nE; ++e)
        for (int k = 0; k < 2; ++k) {
          const int32_t s = slot[L.edgeVerts[2 * e + k]];
          if (s >= 0) edges[s].push_back(e);
        }
    if (nM)
      for (int64_t c = 0; c < nC; ++c) {
        const int32_t s = slot[L.cornerVert[c]];
        if (s >= 0) corners[s].push_back(static_cast<int32_t>(c));
      }
    L.nonManifoldOffsets.assign(1, 0);
    L.nonManifoldCornerOffsets.assign(1, 0);
    for (size_t k = 0; k < nM; ++k) {
      L.nonManifoldEdges.insert(L.nonManifoldEdges.end(), edges[k].begin(), edges[k].end());
      L.nonManifoldOffsets.push_back(static_cast<int32_t>(L.nonManifoldEdges.size()));
      L.nonManifoldCorners.insert(L.nonManifoldCorners.end(), corners[k].begin(),
                                  corners[k].end());
      L.nonManifoldCornerOffsets.push_back(static_cast<int32_t>(L.nonManifoldCorners.size()));
    }
  }

  // Sharpness in float, as Far stores it (a rebuilt edge takes the sharpness of the cage edge
  // at its corners).
  const auto& es = cage.edgeSharpness();
  const auto& vs = cage.vertexSharpness();
  L.edgeSharpness.assign(nE, 0.0f);
  if (!es.empty()) {
    if (own) {
      const auto& cageEdges = cage.faceEdges();
      for (int64_t c = 0; c < nC; ++c)
        L.edgeSharpness[faceEdges[c]] = static_cast<float>(es[cageEdges[c]]);
    } else {
      for (int32_t e = 0; e < nE; ++e) L.edgeSharpness[e] = static_cast<float>(es[e]);
    }
  }
  L.vertSharpness.resize(nV);
  for (int32_t v = 0; v < nV; ++v) L.vertSharpness[v] = static_cast<float>(vs.empty() ? 0.0 : vs[v]);
  const auto& holes = cage.holes();
  if (std::any_of(holes.begin(), holes.end(), [](uint8_t h) { return h != 0; })) L.holes = holes;

  // Boundary "none" (Catmull-Clark, Loop): before any sharpening, the faces at a vertex with a
  // boundary edge (one face) that the user did not make infinitely sharp become holes.
  if (options.boundary == Boundary::None && options.scheme != Scheme::Bilinear) {
    std::vector<uint8_t> excluded(nV, 0);
    bool any = false;
    for (int32_t e = 0; e < nE; ++e)
      if (edgeFaces[e] == 1 && !rules::isInfinite(L.edgeSharpness[e])) {
        excluded[L.edgeVerts[2 * e]] = excluded[L.edgeVerts[2 * e + 1]] = 1;
        any = true;
      }
    if (any) {
      L.holes.resize(nF, 0);
      for (int64_t c = 0; c < nC; ++c)
        if (excluded[L.cornerVert[c]]) L.holes[L.faceOf(static_cast<int32_t>(c))] = 1;
    }
  }

  std::vector<uint8_t> derived(std::max(nE, nV), 0);
  for (int32_t e = 0; e < nE; ++e)
    if (edgeFaces[e] < 2 || edgeNonManifold[e]) {
      L.edgeSharpness[e] = rules::kInfinite;  // boundaries are always sharpened, as are
      derived[e] = 1;                         // non-manifold edges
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
    if (corner && options.boundary == Boundary::EdgeAndCorner) {
      L.vertSharpness[v] = rules::kInfinite;
      derived[v] = 1;
    }
  }
  for (size_t k = 0; k < L.nonManifoldVerts.size(); ++k) {
    const int32_t v = L.nonManifoldVerts[k];
    int boundaryEdges = 0, nonManifoldEdges = 0;
    const int edgeCount = L.nonManifoldOffsets[k + 1] - L.nonManifoldOffsets[k];
    for (int32_t i = L.nonManifoldOffsets[k]; i < L.nonManifoldOffsets[k + 1]; ++i) {
      const int32_t e = L.nonManifoldEdges[i];
      boundaryEdges += edgeFaces[e] < 2;
      nonManifoldEdges += edgeNonManifold[e];
    }
    const int faceCount = L.nonManifoldCornerOffsets[k + 1] - L.nonManifoldCornerOffsets[k];
    const bool corner = faceCount == 1 && edgeCount == 2;
    // OpenSubdiv 3.5 leaves the vertices of an interior non-manifold crease (a fin) unsharpened.
    const bool fin = nonManifoldEdges == 2 && boundaryEdges == 0 && faceCount > edgeCount;
    if ((corner && options.boundary == Boundary::EdgeAndCorner) || !fin)
      L.vertSharpness[v] = rules::kInfinite;
    derived[v] = 1;  // the output keeps no sharpness at non-manifold vertices, as the backend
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
