#include "lisse/mesh/half_edges.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/edges.hpp"

namespace lisse {
namespace {

std::string edgeName(int32_t a, int32_t b) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

int32_t nextCorner(const std::vector<int32_t>& faceOffsets, int32_t face, int32_t corner) {
  return corner + 1 < faceOffsets[face + 1] ? corner + 1 : faceOffsets[face];
}

// A half-edge mesh visits each vertex of a face once.
void checkFacesVisitVerticesOnce(const std::vector<int32_t>& faceOffsets,
                                 const std::vector<int32_t>& faceVertices) {
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  std::vector<int32_t> sorted;
  for (int32_t f = 0; f < numFaces; ++f) {
    const int32_t begin = faceOffsets[f], end = faceOffsets[f + 1];
    sorted.assign(faceVertices.begin() + begin, faceVertices.begin() + end);
    std::sort(sorted.begin(), sorted.end());
    auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup != sorted.end())
      throw TopologyError("face " + std::to_string(f) + " repeats vertex " + std::to_string(*dup) +
                          "; a half-edge mesh cannot hold it");
  }
}

// Each edge in at most two faces, running along it in opposite directions. Faces visit each
// vertex once (checked before), so there are no degenerate or duplicated edges here.
void checkEdgesHaveTwoOppositeFaces(const std::vector<int32_t>& faceOffsets,
                                    const std::vector<int32_t>& faceVertices,
                                    const std::vector<int32_t>& faceEdges,
                                    const std::vector<int32_t>& edgeVertices) {
  const int32_t numEdges = static_cast<int32_t>(edgeVertices.size() / 2);
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  std::vector<uint8_t> along(numEdges, 0), against(numEdges, 0);  // saturating counts
  for (size_t c = 0; c < faceVertices.size(); ++c) {
    const int32_t e = faceEdges[c];
    uint8_t& n = edgeVertices[2 * e] == faceVertices[c] ? along[e] : against[e];
    if (n < 3) ++n;
  }
  int32_t bad = -1;
  for (int32_t e = 0; e < numEdges && bad < 0; ++e)
    if (along[e] + against[e] > 2 || along[e] > 1 || against[e] > 1) bad = e;
  if (bad < 0) return;
  const int32_t a = edgeVertices[2 * bad], b = edgeVertices[2 * bad + 1];
  std::string list;
  int count = 0;
  for (int32_t f = 0; f < numFaces; ++f)
    for (int32_t c = faceOffsets[f]; c < faceOffsets[f + 1]; ++c)
      if (faceEdges[c] == bad) list += (count++ ? ", " : "") + std::to_string(f);
  if (count > 2)
    throw TopologyError("edge " + edgeName(a, b) + " is shared by " + std::to_string(count) +
                        " faces (" + list + "); a half-edge mesh holds at most two");
  throw TopologyError("faces " + list + " both run along edge " + edgeName(a, b) +
                      " in the same direction (inconsistent orientation)");
}

// Given edgeVertices and cornerHalfedge, derives origin, face, next (boundary loops included),
// vertexHalfedge and faceHalfedge.
void finish(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
            const std::vector<int32_t>& faceVertices, HalfEdges& he) {
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  const int32_t numHalfedges = 2 * he.numEdges();
  he.origin.resize(numHalfedges);
  for (int32_t e = 0; e < he.numEdges(); ++e) {
    he.origin[2 * e] = he.edgeVertices[2 * e];
    he.origin[2 * e + 1] = he.edgeVertices[2 * e + 1];
  }
  he.face.assign(numHalfedges, -1);
  he.next.assign(numHalfedges, -1);
  he.faceHalfedge.resize(numFaces);
  for (int32_t f = 0; f < numFaces; ++f) {
    he.faceHalfedge[f] = he.cornerHalfedge[faceOffsets[f + 1] - 1];  // enters corner 0
    for (int32_t c = faceOffsets[f]; c < faceOffsets[f + 1]; ++c) {
      const int32_t h = he.cornerHalfedge[c];
      he.face[h] = f;
      he.next[h] = he.cornerHalfedge[nextCorner(faceOffsets, f, c)];
    }
  }

  // Boundary half-edges leaving each vertex, bucketed by vertex (counting sort keeps the order
  // deterministic). Every vertex on the boundary leaves by a boundary half-edge.
  std::vector<int32_t> start(numVertices + 1, 0);
  for (int32_t h = 0; h < numHalfedges; ++h)
    if (he.face[h] < 0) ++start[he.origin[h] + 1];
  for (int32_t v = 0; v < numVertices; ++v) start[v + 1] += start[v];
  std::vector<int32_t> boundaryOut(start.back());
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t h = 0; h < numHalfedges; ++h)
      if (he.face[h] < 0) boundaryOut[fill[he.origin[h]]++] = h;
  }

  he.vertexHalfedge.assign(numVertices, -1);
  for (int32_t c = static_cast<int32_t>(faceVertices.size()) - 1; c >= 0; --c)
    he.vertexHalfedge[faceVertices[c]] = he.cornerHalfedge[c];  // first outgoing in corner order
  std::vector<int32_t> fanEnd;
  for (int32_t v = 0; v < numVertices; ++v) {
    const int32_t first = start[v], count = start[v + 1] - first;
    if (count == 0) continue;
    he.vertexHalfedge[v] = boundaryOut[first];
    // Each fan of faces around v starts at a boundary half-edge o leaving v and ends at a
    // boundary half-edge entering v; walk the fan to find it. Linking each fan's end to the next
    // fan's start makes one cycle around v, so circulation visits every fan (as OpenMesh does).
    fanEnd.assign(count, -1);
    for (int32_t k = 0; k < count; ++k) {
      int32_t g = he.next[HalfEdges::twin(boundaryOut[first + k])];
      for (int32_t steps = 0; he.face[HalfEdges::twin(g)] >= 0; ++steps) {
        if (steps > numHalfedges) throw std::logic_error("half-edge fan walk did not end");
        g = he.next[HalfEdges::twin(g)];
      }
      fanEnd[k] = HalfEdges::twin(g);
    }
    for (int32_t k = 0; k < count; ++k) he.next[fanEnd[k]] = boundaryOut[first + (k + 1) % count];
  }

  // Circulation from vertexHalfedge must reach every face at the vertex. It does not when one of
  // several fans is closed (no boundary half-edge links it to the others): two solids sharing a
  // vertex, or a closed fan touching an open one.
  std::vector<int32_t> incident(numVertices, 0);
  for (int32_t v : faceVertices) ++incident[v];
  for (int32_t v = 0; v < numVertices; ++v) {
    const int32_t h0 = he.vertexHalfedge[v];
    if (h0 < 0) continue;
    int32_t reached = 0, h = h0;
    do {
      if (he.face[h] >= 0) ++reached;
      h = he.next[HalfEdges::twin(h)];
    } while (h != h0 && reached <= incident[v]);
    if (reached != incident[v])
      throw TopologyError("vertex " + std::to_string(v) +
                          ": its faces form several fans, one of them closed; a half-edge mesh "
                          "cannot hold it");
  }
}

}  // namespace

HalfEdges buildHalfEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                         const std::vector<int32_t>& faceVertices) {
  EdgeNumbering edges = numberEdges(numVertices, faceOffsets, faceVertices);
  return buildHalfEdgesFromEdges(numVertices, faceOffsets, faceVertices, edges.faceEdges,
                                 std::move(edges.edgeVertices));
}

HalfEdges buildHalfEdgesFromEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                                  const std::vector<int32_t>& faceVertices,
                                  const std::vector<int32_t>& faceEdges,
                                  std::vector<int32_t> edgeVertices) {
  checkFacesVisitVerticesOnce(faceOffsets, faceVertices);
  checkEdgesHaveTwoOppositeFaces(faceOffsets, faceVertices, faceEdges, edgeVertices);
  HalfEdges he;
  he.edgeVertices = std::move(edgeVertices);
  he.cornerHalfedge.resize(faceVertices.size());
  for (size_t c = 0; c < faceVertices.size(); ++c) {
    const int32_t e = faceEdges[c];
    he.cornerHalfedge[c] = 2 * e + (he.edgeVertices[2 * e] == faceVertices[c] ? 0 : 1);
  }
  finish(numVertices, faceOffsets, faceVertices, he);
  return he;
}

}  // namespace lisse
