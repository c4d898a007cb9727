#include "lisse/mesh/edges.hpp"

#include <memory>
#include <stdexcept>
#include <utility>

#include "lisse/core/interrupt.hpp"

namespace lisse {

EdgeNumbering numberEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                          const std::vector<int32_t>& faceVertices) {
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  const size_t numCorners = faceVertices.size();
  // Each vertex v gets at most 2 * (its corners) edge slots: every edge at v is created by a
  // corner leaving v or entering v. Each slot keeps the edge and its other end, so the search for
  // an existing edge reads one contiguous run.
  std::vector<int64_t> start(static_cast<size_t>(numVertices) + 1, 0);
  for (int32_t v : faceVertices) start[v + 1] += 2;
  for (int32_t v = 0; v < numVertices; ++v) start[v + 1] += start[v];
  std::vector<int64_t> fill(numVertices, 0);
  // Left uninitialised (each slot is written before it is read): zero-filling gigabytes for a
  // mesh of tens of millions of faces would take seconds no Ctrl-C poll could interrupt.
  std::unique_ptr<int32_t[]> slotEdge(new int32_t[2 * numCorners]),
      slotOther(new int32_t[2 * numCorners]);
  std::vector<int32_t> lastFace;  // per edge: the last face that used it
  lastFace.reserve(numCorners / 2 + 16);

  EdgeNumbering out;
  out.edgeVertices.reserve(numCorners + 32);
  out.faceEdges.reserve(numCorners);  // filled corner by corner, in order
  auto add = [&](int32_t v, int32_t e, int32_t other) {
    const int64_t s = start[v] + fill[v]++;
    slotEdge[s] = e;
    slotOther[s] = other;
  };
  for (int32_t f = 0; f < numFaces; ++f) {
    if ((f & 0xffff) == 0) core::pollInterrupt();  // Ctrl-C on a mesh of millions of faces
    const int32_t begin = faceOffsets[f], end = faceOffsets[f + 1];
    for (int32_t c = begin; c < end; ++c) {
      const int32_t a = faceVertices[c], b = faceVertices[c + 1 < end ? c + 1 : begin];
      int32_t e = -1;
      if (a != b) {
        // Both ends list the edge in creation order, so the first match in either list is the
        // first edge on the pair (Far searches a's); the shorter list keeps a vertex of huge
        // valence (a fan of a million faces) from making this quadratic.
        const int32_t s = fill[a] <= fill[b] ? a : b, t = s == a ? b : a;
        const int32_t* other = slotOther.get() + start[s];
        for (int64_t i = 0, n = fill[s]; i < n; ++i)
          if (other[i] == t) {
            e = slotEdge[start[s] + i];
            break;
          }
        if (e >= 0 && lastFace[e] == f) e = -1;  // this face runs along a, b again
      }
      if (e < 0) {
        e = static_cast<int32_t>(lastFace.size());
        out.edgeVertices.push_back(a);
        out.edgeVertices.push_back(b);
        lastFace.push_back(f);
        add(a, e, b);
        add(b, e, a);
      }
      lastFace[e] = f;
      out.faceEdges.push_back(e);
    }
  }
  return out;
}

VertexEdges vertexEdgesOf(int32_t numVertices, const std::vector<int32_t>& edgeVertices) {
  const int32_t numEdges = static_cast<int32_t>(edgeVertices.size() / 2);
  VertexEdges ve;
  ve.offsets.assign(static_cast<size_t>(numVertices) + 1, 0);
  for (int32_t e = 0; e < numEdges; ++e) {
    const int32_t a = edgeVertices[2 * e], b = edgeVertices[2 * e + 1];
    ++ve.offsets[a + 1];
    if (b != a) ++ve.offsets[b + 1];
  }
  for (int32_t v = 0; v < numVertices; ++v) ve.offsets[v + 1] += ve.offsets[v];
  ve.edges.resize(static_cast<size_t>(ve.offsets.back()));
  std::vector<int64_t> fill(ve.offsets.begin(), ve.offsets.end() - 1);
  for (int32_t e = 0; e < numEdges; ++e) {  // increasing e: each vertex's list comes out sorted
    const int32_t a = edgeVertices[2 * e], b = edgeVertices[2 * e + 1];
    ve.edges[fill[a]++] = e;
    if (b != a) ve.edges[fill[b]++] = e;
  }
  return ve;
}

int32_t findEdgeIn(const VertexEdges& ve, const std::vector<int32_t>& edgeVertices, int32_t a,
                   int32_t b) {
  const int32_t numVertices = static_cast<int32_t>(ve.offsets.size()) - 1;
  if (a < 0 || a >= numVertices || b < 0 || b >= numVertices) return -1;
  // Each list is increasing: the first match in the shorter one is the lowest edge on the pair.
  if (ve.offsets[b + 1] - ve.offsets[b] < ve.offsets[a + 1] - ve.offsets[a]) std::swap(a, b);
  for (int64_t i = ve.offsets[a]; i < ve.offsets[a + 1]; ++i) {
    const int32_t e = ve.edges[i];
    const int32_t u = edgeVertices[2 * e], v = edgeVertices[2 * e + 1];
    if ((u == a && v == b) || (u == b && v == a)) return e;
  }
  return -1;
}

}  // namespace lisse
