#include "lisse/mesh/manifold.hpp"
#include <algorithm>

#include "lisse/mesh/mesh.hpp"

namespace lisse {

std::vector<uint8_t> manifoldEdgeFlags(const Mesh& mesh) {
  const auto& fv = mesh.faceVertices();
  const auto& fe = mesh.faceEdges();
  const auto& ev = mesh.edgeVertices();
  const int32_t ne = mesh.numEdges();
  std::vector<uint8_t> along(ne, 0), against(ne, 0);  // saturating counts of corners
  for (size_t c = 0; c < fv.size(); ++c) {
    const int32_t e = fe[c];
    uint8_t& n = ev[2 * e] == fv[c] ? along[e] : against[e];
    if (n < 2) ++n;
  }
  std::vector<uint8_t> ok(ne, 0);
  for (int32_t e = 0; e < ne; ++e)
    ok[e] = ev[2 * e] != ev[2 * e + 1] && along[e] + against[e] <= 2 && along[e] <= 1 &&
            against[e] <= 1;
  // OpenSubdiv's extra edges on a vertex pair (a face running along it twice): the pair's first
  // edge is what findEdge gives; every other edge on the pair and that first one are non-manifold.
  for (int32_t e = 0; e < ne; ++e) {
    if (ev[2 * e] == ev[2 * e + 1]) continue;
    const int32_t first = mesh.findEdge(ev[2 * e], ev[2 * e + 1]);
    if (first != e) ok[e] = ok[first] = 0;
  }
  return ok;
}

std::vector<int32_t> cornerFans(const Mesh& mesh, const std::vector<uint8_t>& manifoldEdge) {
  const auto& off = mesh.faceOffsets();
  const auto& fv = mesh.faceVertices();
  const auto& fe = mesh.faceEdges();
  const int32_t nc = static_cast<int32_t>(fv.size());
  std::vector<int32_t> cornerFace(nc);
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) cornerFace[c] = f;
  auto nextCorner = [&](int32_t c) {
    const int32_t f = cornerFace[c];
    return c + 1 < off[f + 1] ? c + 1 : off[f];
  };
  // The first corner on each manifold edge; the second joins it across the edge.
  std::vector<int32_t> firstCorner(mesh.numEdges(), -1);
  std::vector<int32_t> parent(nc);
  for (int32_t c = 0; c < nc; ++c) parent[c] = c;
  auto find = [&](int32_t c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  auto join = [&](int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (int32_t c = 0; c < nc; ++c) {
    const int32_t e = fe[c];
    if (!manifoldEdge[e]) continue;
    const int32_t d = firstCorner[e];
    if (d < 0) {
      firstCorner[e] = c;
      continue;
    }
    // c runs a -> b and d runs b -> a: c and next(d) sit at a, next(c) and d at b.
    join(c, nextCorner(d));
    join(nextCorner(c), d);
  }
  std::vector<int32_t> fan(nc);
  for (int32_t c = 0; c < nc; ++c) fan[c] = find(c);
  return fan;
}

std::vector<int32_t> nonManifoldEdges(const Mesh& mesh) {
  const std::vector<uint8_t> ok = manifoldEdgeFlags(mesh);
  std::vector<int32_t> out;
  for (int32_t e = 0; e < mesh.numEdges(); ++e)
    if (!ok[e]) out.push_back(e);
  return out;
}

std::vector<int32_t> nonManifoldVertices(const Mesh& mesh) {
  const std::vector<uint8_t> ok = manifoldEdgeFlags(mesh);
  const auto& ev = mesh.edgeVertices();
  const auto& off = mesh.faceOffsets();
  const auto& fv = mesh.faceVertices();
  const int32_t nv = mesh.numVertices();
  std::vector<uint8_t> bad(nv, 0);
  for (int32_t e = 0; e < mesh.numEdges(); ++e)
    if (!ok[e]) bad[ev[2 * e]] = bad[ev[2 * e + 1]] = 1;
  std::vector<int32_t> lastFace(nv, -1);
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      if (lastFace[fv[c]] == f) bad[fv[c]] = 1;
      lastFace[fv[c]] = f;
    }
  const std::vector<int32_t> fan = cornerFans(mesh, ok);
  std::vector<int32_t> firstFan(nv, -1);
  for (size_t c = 0; c < fv.size(); ++c) {
    int32_t& first = firstFan[fv[c]];
    if (first < 0)
      first = fan[c];
    else if (first != fan[c])
      bad[fv[c]] = 1;
  }
  std::vector<int32_t> out;
  for (int32_t v = 0; v < nv; ++v)
    if (bad[v]) out.push_back(v);
  return out;
}

}  // namespace lisse
