// A level restricted to some of its faces, topology and tags kept as they are (see topology.hpp).
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "subdiv/rules.hpp"
#include "subdiv/topology.hpp"

namespace lisse::subdiv {

namespace {

// old index -> new index, -1 when absent; cleared by resetting the touched entries only.
struct DenseMap {
  std::vector<int32_t> slot, touched;
  void prepare(int32_t n) {
    if (static_cast<int32_t>(slot.size()) < n) slot.resize(n, -1);
  }
  // (iterator-like pair as unordered_map::emplace gives: the value and whether it is new)
  struct Hit {
    int32_t second;
  };
  std::pair<Hit, bool> emplace(int32_t k, int32_t v) {
    if (slot[k] >= 0) return {Hit{slot[k]}, false};
    slot[k] = v;
    touched.push_back(k);
    return {Hit{v}, true};
  }
  int32_t get(int32_t k) const { return slot[k]; }
  void clear() {
    for (int32_t k : touched) slot[k] = -1;
    touched.clear();
  }
};

// Position of x in the ascending list, or -1.
int64_t find(const std::vector<int32_t>& ascending, int32_t x) {
  const auto it = std::lower_bound(ascending.begin(), ascending.end(), x);
  return it != ascending.end() && *it == x ? it - ascending.begin() : -1;
}

}  // namespace

// The level-wide lists (sharp edges and vertices, non-manifold edges; ascending) are looked up
// per element of the region, never walked: a walk per region cost the level's size, and a
// one-ring taken from a large level (a triangle soup's, where every edge is a boundary and so
// sharp) cost that level's sharp edges each time.
Level restrictLevel(const Level& L, const std::vector<int32_t>& faces,
                    std::vector<int32_t>& vertexMap) {
  Level R;
  R.numFaces = static_cast<int32_t>(faces.size());
  bool uniform = !faces.empty();
  const int32_t size0 = faces.empty() ? 0 : L.faceLength(faces[0]);
  for (int32_t f : faces) uniform = uniform && L.faceLength(f) == size0;
  R.faceSize = uniform && (size0 == 3 || size0 == 4) ? size0 : 0;

  // New numbers in order of first appearance along the faces: dense old -> new maps, one per
  // thread, reset after use (regions are small, levels may be large; no hashing per corner).
  thread_local DenseMap vnew, enew, cnew;
  vnew.prepare(L.numVertices), enew.prepare(L.numEdges),
      cnew.prepare(static_cast<int32_t>(L.numCorners()));
  struct Reset {
    ~Reset() { vnew.clear(), enew.clear(), cnew.clear(); }
  } reset;
  vertexMap.clear();
  std::vector<int32_t> edgeOld;
  if (R.faceSize == 0) R.faceOffsets.push_back(0);
  for (int32_t g = 0; g < R.numFaces; ++g) {
    const int32_t f = faces[g], b = L.faceBegin(f), n = L.faceLength(f);
    for (int32_t c = b; c < b + n; ++c) {
      cnew.emplace(c, static_cast<int32_t>(R.cornerVert.size()));
      const int32_t v = L.cornerVert[c], e = L.edgeOf(c);
      auto [vi, vfresh] = vnew.emplace(v, static_cast<int32_t>(vertexMap.size()));
      if (vfresh) vertexMap.push_back(v);
      auto [ei, efresh] = enew.emplace(e, static_cast<int32_t>(edgeOld.size()));
      if (efresh) edgeOld.push_back(e);
      R.cornerVert.push_back(vi.second);
      R.cornerEdge.push_back(2 * ei.second + L.dirOf(c));
      if (R.faceSize == 0) R.cornerFace.push_back(g);
    }
    if (R.faceSize == 0) R.faceOffsets.push_back(static_cast<int32_t>(R.cornerVert.size()));
  }
  R.numVertices = static_cast<int32_t>(vertexMap.size());
  R.numEdges = static_cast<int32_t>(edgeOld.size());
  auto corner = [&](int32_t c) { return cnew.get(c); };

  // Twins inside the region; an edge that loses a face there is a border edge.
  const int64_t nC = R.numCorners();
  R.cornerTwin.assign(nC, -1);
  std::vector<uint8_t> border(R.numEdges, 0);
  for (int32_t g = 0; g < R.numFaces; ++g) {
    const int32_t f = faces[g], b = L.faceBegin(f), n = L.faceLength(f);
    for (int32_t c = b; c < b + n; ++c)
      if (L.cornerTwin[c] >= 0) {
        const int32_t t = corner(L.cornerTwin[c]);
        R.cornerTwin[cnew.get(c)] = t;
        if (t < 0) border[enew.get(L.edgeOf(c))] = 1;
      }
  }
  R.edgeVerts.resize(2 * R.numEdges);
  R.edgeCorner.assign(R.numEdges, -1);
  for (int32_t e = 0; e < R.numEdges; ++e) {
    R.edgeVerts[2 * e] = vnew.get(L.edgeVerts[2 * edgeOld[e]]);
    R.edgeVerts[2 * e + 1] = vnew.get(L.edgeVerts[2 * edgeOld[e] + 1]);
    R.edgeCorner[e] = corner(L.edgeCorner[edgeOld[e]]);
  }
  for (int64_t c = 0; c < nC; ++c)
    if (R.edgeCorner[R.edgeOf(static_cast<int32_t>(c))] < 0)
      R.edgeCorner[R.edgeOf(static_cast<int32_t>(c))] = static_cast<int32_t>(c);
  // A non-manifold edge keeps its corners in the region (no twins), in the level's order.
  {
    std::vector<std::pair<int32_t, size_t>> kept;
    if (!L.nonManifoldEdgeList.empty())
      for (int32_t e = 0; e < R.numEdges; ++e) {
        const int64_t k = find(L.nonManifoldEdgeList, edgeOld[e]);
        if (k >= 0) kept.emplace_back(e, static_cast<size_t>(k));
      }
    std::sort(kept.begin(), kept.end());
    R.nonManifoldEdgeCornerOffsets.assign(1, 0);
    for (const auto& [e, k] : kept) {
      R.nonManifoldEdgeList.push_back(e);
      for (int32_t i = L.nonManifoldEdgeCornerOffsets[k]; i < L.nonManifoldEdgeCornerOffsets[k + 1]; ++i) {
        const int32_t c = corner(L.nonManifoldEdgeCorners[i]);
        if (c >= 0) R.nonManifoldEdgeCorners.push_back(c);
        else border[e] = 1;
      }
      R.nonManifoldEdgeCornerOffsets.push_back(static_cast<int32_t>(R.nonManifoldEdgeCorners.size()));
    }
  }

  // Vertices: those with all their corners in the region keep their ring (or explicit lists);
  // the others, on the region's border, get explicit lists of what is left and become corners
  // (their points are not the level's anyway: only the interior of a region is evaluated).
  std::vector<int32_t> regionCorners(R.numVertices, 0);
  for (int64_t c = 0; c < nC; ++c) ++regionCorners[R.cornerVert[c]];
  R.vertCorner.assign(R.numVertices, -1);
  std::vector<uint8_t> partial(R.numVertices, 0);
  std::vector<int32_t> edges, corners;
  std::vector<int32_t> explicitVerts;
  for (int32_t v = 0; v < R.numVertices; ++v) {
    const int32_t old = vertexMap[v];
    edges.clear(), corners.clear();
    vertexEdges(L, old, edges, &corners);
    partial[v] = static_cast<int32_t>(corners.size()) != regionCorners[v];
    if (!partial[v] && L.vertCorner[old] >= 0) R.vertCorner[v] = corner(L.vertCorner[old]);
    else explicitVerts.push_back(v);
  }
  R.nonManifoldOffsets.assign(1, 0);
  R.nonManifoldCornerOffsets.assign(1, 0);
  for (int32_t v : explicitVerts) {  // ascending
    edges.clear(), corners.clear();
    vertexEdges(L, vertexMap[v], edges, &corners);
    R.nonManifoldVerts.push_back(v);
    for (int32_t e : edges) {
      const int32_t k = enew.get(e);
      if (k >= 0) R.nonManifoldEdges.push_back(k);
    }
    for (int32_t c : corners) {
      const int32_t k = corner(c);
      if (k >= 0) R.nonManifoldCorners.push_back(k);
    }
    R.nonManifoldOffsets.push_back(static_cast<int32_t>(R.nonManifoldEdges.size()));
    R.nonManifoldCornerOffsets.push_back(static_cast<int32_t>(R.nonManifoldCorners.size()));
  }

  // Sharpness as in the level; border edges and vertices infinitely sharp (like a boundary).
  R.edgeSharpness.resize(R.numEdges);
  std::vector<uint8_t> derived(std::max(R.numEdges, R.numVertices), 0);
  if (!L.sharpEdgeDerived.empty())
    for (int32_t e = 0; e < R.numEdges; ++e) {
      const int64_t k = L.edgeSharpness[edgeOld[e]] > 0.0f ? find(L.sharpEdges, edgeOld[e]) : -1;
      if (k >= 0) derived[e] = L.sharpEdgeDerived[k];
    }
  for (int32_t e = 0; e < R.numEdges; ++e) {
    R.edgeSharpness[e] = border[e] ? rules::kInfinite : L.edgeSharpness[edgeOld[e]];
    if (R.edgeSharpness[e] > 0.0f) {
      R.sharpEdges.push_back(e);
      R.sharpEdgeDerived.push_back(border[e] ? 1 : derived[e]);
    }
  }
  std::fill(derived.begin(), derived.end(), 0);
  if (!L.sharpVertDerived.empty())
    for (int32_t v = 0; v < R.numVertices; ++v) {
      const int32_t old = vertexMap[v];
      const int64_t k = L.vertSharpness[old] > 0.0f ? find(L.sharpVerts, old) : -1;
      if (k >= 0) derived[v] = L.sharpVertDerived[k];
    }
  R.vertSharpness.resize(R.numVertices);
  for (int32_t v = 0; v < R.numVertices; ++v) {
    R.vertSharpness[v] = partial[v] ? rules::kInfinite : L.vertSharpness[vertexMap[v]];
    if (R.vertSharpness[v] > 0.0f) {
      R.sharpVerts.push_back(v);
      R.sharpVertDerived.push_back(partial[v] ? 1 : derived[v]);
    }
  }
  if (L.hasHoles()) {
    R.holes.resize(R.numFaces);
    for (int32_t g = 0; g < R.numFaces; ++g) R.holes[g] = L.holes[faces[g]];
  }
  tagRules(R);
  return R;
}

}  // namespace lisse::subdiv
