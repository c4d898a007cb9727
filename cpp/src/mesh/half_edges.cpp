#include "lisse/mesh/half_edges.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lisse/core/errors.hpp"

namespace lisse {
namespace {

std::string edgeName(int32_t a, int32_t b) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

int32_t nextCorner(const std::vector<int32_t>& faceOffsets, int32_t face, int32_t corner) {
  return corner + 1 < faceOffsets[face + 1] ? corner + 1 : faceOffsets[face];
}

void checkFaces(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                const std::vector<int32_t>& faceVertices) {
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  if (numFaces < 0 || static_cast<size_t>(faceOffsets.back()) != faceVertices.size())
    throw std::invalid_argument("face_vertices: length does not match the sum of face_sizes");
  std::vector<int32_t> sorted;
  for (int32_t f = 0; f < numFaces; ++f) {
    const int32_t begin = faceOffsets[f], end = faceOffsets[f + 1];
    if (end - begin < 3)
      throw std::invalid_argument("face " + std::to_string(f) + " has " +
                                  std::to_string(end - begin) + " vertices; at least 3 needed");
    for (int32_t c = begin; c < end; ++c) {
      const int32_t v = faceVertices[c];
      if (v < 0 || v >= numVertices)
        throw std::invalid_argument("face " + std::to_string(f) + " uses vertex " +
                                    std::to_string(v) + ", out of range [0, " +
                                    std::to_string(numVertices) + ")");
    }
    sorted.assign(faceVertices.begin() + begin, faceVertices.begin() + end);
    std::sort(sorted.begin(), sorted.end());
    auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup != sorted.end())
      throw TopologyError("face " + std::to_string(f) + " repeats vertex " + std::to_string(*dup) +
                          "; a half-edge mesh cannot hold it");
  }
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
}

}  // namespace

HalfEdges buildHalfEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                         const std::vector<int32_t>& faceVertices) {
  checkFaces(numVertices, faceOffsets, faceVertices);
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  const int32_t numCorners = static_cast<int32_t>(faceVertices.size());

  std::vector<int32_t> cornerFace(numCorners), dest(numCorners);
  for (int32_t f = 0; f < numFaces; ++f)
    for (int32_t c = faceOffsets[f]; c < faceOffsets[f + 1]; ++c) {
      cornerFace[c] = f;
      dest[c] = faceVertices[nextCorner(faceOffsets, f, c)];
    }
  // Corners bucketed by the vertex they leave.
  std::vector<int32_t> outStart(numVertices + 1, 0), outCorners(numCorners);
  for (int32_t c = 0; c < numCorners; ++c) ++outStart[faceVertices[c] + 1];
  for (int32_t v = 0; v < numVertices; ++v) outStart[v + 1] += outStart[v];
  {
    std::vector<int32_t> fill(outStart.begin(), outStart.end() - 1);
    for (int32_t c = 0; c < numCorners; ++c) outCorners[fill[faceVertices[c]]++] = c;
  }
  // Each bucket sorted by destination (then corner): finding the corners along a -> b is a
  // binary search, so a vertex of valence k costs k log k, not k^2 (a fan of 80,000 triangles
  // around one vertex took 13 s).
  for (int32_t v = 0; v < numVertices; ++v)
    std::sort(outCorners.begin() + outStart[v], outCorners.begin() + outStart[v + 1],
              [&](int32_t x, int32_t y) { return dest[x] < dest[y] || (dest[x] == dest[y] && x < y); });
  auto along = [&](int32_t from, int32_t to) {  // the corners leaving `from` towards `to`
    const auto first = outCorners.begin() + outStart[from], last = outCorners.begin() + outStart[from + 1];
    const auto lo = std::lower_bound(first, last, to, [&](int32_t c, int32_t t) { return dest[c] < t; });
    const auto hi = std::upper_bound(lo, last, to, [&](int32_t t, int32_t c) { return t < dest[c]; });
    return std::make_pair(lo, hi);
  };
  auto facesOnEdge = [&](int32_t a, int32_t b) {
    std::string list;
    int count = 0;
    for (int32_t i = outStart[a]; i < outStart[a + 1]; ++i)
      if (dest[outCorners[i]] == b) list += (count++ ? ", " : "") + std::to_string(cornerFace[outCorners[i]]);
    for (int32_t i = outStart[b]; i < outStart[b + 1]; ++i)
      if (dest[outCorners[i]] == a) list += (count++ ? ", " : "") + std::to_string(cornerFace[outCorners[i]]);
    return std::make_pair(count, list);
  };

  HalfEdges he;
  he.cornerHalfedge.assign(numCorners, -1);
  for (int32_t c = 0; c < numCorners; ++c) {
    if (he.cornerHalfedge[c] >= 0) continue;
    const int32_t a = faceVertices[c], b = dest[c];
    int32_t twinCorner = -1;
    const auto [sameLo, sameHi] = along(a, b);
    for (auto it = sameLo; it != sameHi; ++it) {
      const int32_t other = *it;
      if (other != c) {
        auto [count, list] = facesOnEdge(a, b);
        if (count > 2)
          throw TopologyError("edge " + edgeName(a, b) + " is shared by " + std::to_string(count) +
                              " faces (" + list + "); a half-edge mesh holds at most two");
        throw TopologyError("faces " + list + " both run along edge " + edgeName(a, b) +
                            " in the same direction (inconsistent orientation)");
      }
    }
    const auto [twinLo, twinHi] = along(b, a);
    for (auto it = twinLo; it != twinHi; ++it) {
      const int32_t other = *it;
      if (twinCorner >= 0) {
        auto [count, list] = facesOnEdge(a, b);
        throw TopologyError("edge " + edgeName(a, b) + " is shared by " + std::to_string(count) +
                            " faces (" + list + "); a half-edge mesh holds at most two");
      }
      twinCorner = other;
    }
    const int32_t e = he.numEdges();
    he.edgeVertices.push_back(a);
    he.edgeVertices.push_back(b);
    he.cornerHalfedge[c] = 2 * e;
    if (twinCorner >= 0) he.cornerHalfedge[twinCorner] = 2 * e + 1;
  }
  finish(numVertices, faceOffsets, faceVertices, he);
  return he;
}

HalfEdges buildHalfEdgesFromEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                                  const std::vector<int32_t>& faceVertices,
                                  const std::vector<int32_t>& faceEdges,
                                  std::vector<int32_t> edgeVertices) {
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
