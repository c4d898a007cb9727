// Corner-based half-edges for the scheme kernels: twins found through per-vertex buckets of
// outgoing corners (linear time), edges numbered in corner order, rings by corner walks.
#include <algorithm>
#include <climits>
#include <string>

#include "lisse/core/errors.hpp"
#include "topo.hpp"

namespace lisse::schemes::detail {

Topo buildTopo(int32_t nv, std::vector<int32_t> off, std::vector<int32_t> fv, bool rings) {
  Topo t;
  t.nv = nv;
  t.nf = static_cast<int32_t>(off.size()) - 1;
  t.off = std::move(off);
  t.fv = std::move(fv);
  const int32_t nc = t.numCorners();
  t.cface.resize(nc);
  parallelFor(t.nf, [&](int64_t f) {
    for (int32_t c = t.off[f]; c < t.off[f + 1]; ++c) t.cface[c] = static_cast<int32_t>(f);
  });
  // Outgoing corners bucketed by their vertex.
  std::vector<int32_t> outOff(static_cast<size_t>(nv) + 1, 0), out(nc);
  for (int32_t c = 0; c < nc; ++c) ++outOff[t.fv[c] + 1];
  for (int32_t v = 0; v < nv; ++v) outOff[v + 1] += outOff[v];
  {
    std::vector<int32_t> fill(outOff.begin(), outOff.end() - 1);
    for (int32_t c = 0; c < nc; ++c) out[fill[t.fv[c]]++] = c;
  }
  // The twin of corner c (a -> b) is the first corner of b's bucket that runs back to a. A
  // bucket longer than kScan is sorted by (far vertex, corner) and searched by bisection, with
  // the same answer: scanned, the centre of an n-gon's fan (valence n) cost n^2, and the first
  // four-eight step of one 100,000-gon took minutes.
  constexpr int32_t kScan = 32;
  auto far = [&t](int32_t d) { return t.fv[t.next(d)]; };
  parallelFor(nv, [&](int64_t v) {
    if (outOff[v + 1] - outOff[v] > kScan)
      std::sort(out.begin() + outOff[v], out.begin() + outOff[v + 1], [&](int32_t d, int32_t e) {
        return far(d) < far(e) || (far(d) == far(e) && d < e);
      });
  });
  t.twin.assign(nc, -1);
  parallelFor(nc, [&](int64_t ci) {
    const int32_t c = static_cast<int32_t>(ci);
    const int32_t a = t.fv[c], b = t.fv[t.next(c)];
    if (outOff[b + 1] - outOff[b] > kScan) {
      const auto first = out.begin() + outOff[b], last = out.begin() + outOff[b + 1];
      const auto it = std::lower_bound(first, last, a, [&](int32_t d, int32_t x) { return far(d) < x; });
      if (it != last && far(*it) == a) t.twin[c] = *it;
      return;
    }
    for (int32_t i = outOff[b]; i < outOff[b + 1]; ++i) {
      const int32_t d = out[i];
      if (far(d) == a) {
        t.twin[c] = d;
        break;
      }
    }
  });
  t.cedge.resize(nc);
  int32_t ne = 0;
  for (int32_t c = 0; c < nc; ++c)
    if (t.twin[c] < 0 || c < t.twin[c]) t.cedge[c] = ne++;
  t.edgeV.resize(2 * static_cast<size_t>(ne));
  t.edgeC.resize(2 * static_cast<size_t>(ne));
  parallelFor(nc, [&](int64_t ci) {
    const int32_t c = static_cast<int32_t>(ci), d = t.twin[c];
    if (d < 0 || c < d) {
      const int32_t e = t.cedge[c];
      t.edgeV[2 * e] = t.fv[c];
      t.edgeV[2 * e + 1] = t.fv[t.next(c)];
      t.edgeC[2 * e] = c;
      t.edgeC[2 * e + 1] = d;
    }
  });
  parallelFor(nc, [&](int64_t ci) {
    const int32_t c = static_cast<int32_t>(ci), d = t.twin[c];
    if (d >= 0 && d < c) t.cedge[c] = t.cedge[d];
  });
  // Boundary vertices and each vertex's first corner (a boundary one when there is one).
  std::vector<int32_t> start(nv, -1);
  t.vboundary.assign(nv, 0);
  parallelFor(nv, [&](int64_t v) {
    for (int32_t i = outOff[v]; i < outOff[v + 1]; ++i) {
      const int32_t c = out[i];
      if (t.twin[c] < 0) {
        if (t.vboundary[v]) {
          throw TopologyError("vertex " + std::to_string(v) +
                              " is non-manifold (two boundary fans meet there)");
        }
        t.vboundary[v] = 1;
        start[v] = c;
      }
    }
    if (start[v] < 0 && outOff[v] < outOff[v + 1])  // the lowest corner (sorted buckets too)
      start[v] = *std::min_element(out.begin() + outOff[v], out.begin() + outOff[v + 1]);
  });
  t.vstart = start;
  if (!rings) return t;
  t.ringPos.assign(nc, -1);
  t.ringOff.assign(static_cast<size_t>(nv) + 1, 0);
  for (int32_t v = 0; v < nv; ++v)
    t.ringOff[v + 1] = t.ringOff[v] + (outOff[v + 1] - outOff[v]) + t.vboundary[v];
  t.ringV.resize(t.ringOff[nv]);
  t.ringC.resize(t.ringOff[nv]);
  t.ringE.resize(t.ringOff[nv]);
  auto next = [&t](int32_t c) { return t.next(c); };
  auto prev = [&t](int32_t c) { return t.prev(c); };
  parallelFor(nv, [&](int64_t v) {
    if (start[v] < 0) return;
    const int32_t outgoing = outOff[v + 1] - outOff[v];
    if (writeRing<true>(t, static_cast<int32_t>(v), start[v], outgoing, next, prev) != outgoing)
      throw TopologyError("vertex " + std::to_string(v) +
                          " is non-manifold (its faces form more than one fan)");
  });
  return t;
}

void finishTopo(Topo& t, bool rings) {
  t.cface.resize(t.fv.size());
  parallelFor(t.nf, [&](int64_t f) {
    for (int32_t c = t.off[f]; c < t.off[f + 1]; ++c) t.cface[c] = static_cast<int32_t>(f);
  });
  if (!rings) return;
  const int32_t nv = t.nv;
  auto next = [&t](int32_t c) { return t.next(c); };
  auto prev = [&t](int32_t c) { return t.prev(c); };
  t.ringOff.assign(static_cast<size_t>(nv) + 1, 0);
  parallelFor(nv, [&](int64_t v) {
    t.ringOff[v + 1] = ringSizeFromStart(t, static_cast<int32_t>(v), prev);
  });
  for (int32_t v = 0; v < nv; ++v) t.ringOff[v + 1] += t.ringOff[v];
  t.ringV.resize(t.ringOff[nv]);
  t.ringC.resize(t.ringOff[nv]);
  t.ringE.resize(t.ringOff[nv]);
  t.ringPos.assign(t.fv.size(), -1);
  parallelFor(nv, [&](int64_t v) {
    if (t.vstart[v] >= 0)
      writeRing<true>(t, static_cast<int32_t>(v), t.vstart[v], INT32_MAX, next, prev);
  });
}

namespace {

// The generic path: twins searched, then renumbered to the mesh's edges. Used when the mesh's
// own edges cannot be trusted (sizes off) or a vertex is non-manifold (its error message).
Topo buildTopoSearched(const Mesh& mesh, bool rings) {
  Topo t = buildTopo(mesh.numVertices(), mesh.faceOffsets(), mesh.faceVertices(), rings);
  // Renumber the edges as the mesh does (a kernel output read back keeps its numbering, so
  // refining level by level equals refining in one call), edge direction as the mesh's where
  // a corner runs that way.
  const auto& fe = mesh.faceEdges();
  const auto& ev = mesh.edgeVertices();
  const int32_t ne = t.numEdges(), nc = t.numCorners();
  if (mesh.numEdges() != ne || static_cast<int32_t>(fe.size()) != nc) return t;
  std::vector<int32_t> map(ne);
  parallelFor(nc, [&](int64_t c) { map[t.cedge[c]] = fe[c]; });
  std::vector<int32_t> edgeV(2 * static_cast<size_t>(ne)), edgeC(2 * static_cast<size_t>(ne));
  parallelFor(ne, [&](int64_t g) {
    const int32_t m = map[g], c = t.edgeC[2 * g], d = t.edgeC[2 * g + 1];
    const bool flip = d >= 0 && t.fv[c] != ev[2 * m];
    edgeC[2 * m] = flip ? d : c;
    edgeC[2 * m + 1] = flip ? c : d;
    edgeV[2 * m] = t.fv[edgeC[2 * m]];
    edgeV[2 * m + 1] = t.fv[t.next(edgeC[2 * m])];
  });
  parallelFor(static_cast<int64_t>(t.ringE.size()), [&](int64_t i) { t.ringE[i] = map[t.ringE[i]]; });
  t.cedge = fe;
  t.edgeV = std::move(edgeV);
  t.edgeC = std::move(edgeC);
  return t;
}

}  // namespace

Topo buildTopo(const Mesh& mesh, bool rings) { return buildTopo(mesh, rings, true); }

Topo buildTopo(const Mesh& mesh, bool rings, bool ringExtras) {
  const auto& fe = mesh.faceEdges();
  const auto& ev = mesh.edgeVertices();
  const int32_t nv = mesh.numVertices(), ne = mesh.numEdges();
  if (!rings || static_cast<int64_t>(fe.size()) != mesh.numCorners() ||
      ev.size() != 2 * static_cast<size_t>(ne))
    return buildTopoSearched(mesh, rings);
  Topo t;
  t.nv = nv;
  t.nf = mesh.numFaces();
  t.off = freshCopy(mesh.faceOffsets());
  t.fv = freshCopy(mesh.faceVertices());
  const int32_t nc = t.numCorners();
  t.cface = freshVector<int32_t>(nc);
  parallelFor(t.nf, [&](int64_t f) {
    for (int32_t c = t.off[f]; c < t.off[f + 1]; ++c) t.cface[c] = static_cast<int32_t>(f);
  });
  // The corners on either side of each mesh edge: slot 2e runs ev[2e] -> ev[2e+1] (half-edge
  // 2e), slot 2e+1 the other way; each slot is written by at most one corner (manifold edges).
  std::vector<int32_t> side = freshVector<int32_t>(2 * static_cast<size_t>(ne), -1);
  parallelFor(nc, [&](int64_t c) {
    const int32_t e = fe[c];
    side[2 * e + (t.fv[c] == ev[2 * e] ? 0 : 1)] = static_cast<int32_t>(c);
  });
  t.twin = freshVector<int32_t>(nc);
  std::vector<uint8_t> bad = freshVector<uint8_t>(nc);
  parallelFor(nc, [&](int64_t c) {
    const int32_t e = fe[c], s = t.fv[c] == ev[2 * e] ? 0 : 1;
    bad[c] = side[2 * e + s] != c;
    t.twin[c] = side[2 * e + 1 - s];
  });
  if (std::find(bad.begin(), bad.end(), 1) != bad.end()) return buildTopoSearched(mesh, rings);
  // Edges as the mesh numbers them, the first corner the one running the mesh's way (or the
  // only one on a boundary).
  parallelFor(ne, [&](int64_t e) {
    if (side[2 * e] < 0) side[2 * e] = side[2 * e + 1], side[2 * e + 1] = -1;
  });
  t.edgeC = std::move(side);
  t.edgeV = freshVector<int32_t>(2 * static_cast<size_t>(ne));
  parallelFor(ne, [&](int64_t e) {
    const int32_t c = t.edgeC[2 * e];
    t.edgeV[2 * e] = c < 0 ? -1 : t.fv[c];
    t.edgeV[2 * e + 1] = c < 0 ? -1 : t.fv[t.next(c)];
  });
  t.cedge = freshCopy(fe);
  // Per vertex: its corner count and lowest corner (an interior ring starts there), its
  // boundary corner (the ring start of a boundary vertex) found by walking the fan backwards.
  std::vector<int32_t> count(nv, 0), low(nv, -1);
  for (int32_t c = nc - 1; c >= 0; --c) {
    const int32_t v = t.fv[c];
    ++count[v];
    low[v] = c;
  }
  t.vboundary.assign(nv, 0);
  t.vstart.assign(nv, -1);
  t.ringOff.assign(static_cast<size_t>(nv) + 1, 0);
  std::vector<uint8_t> vbad(nv, 0);
  parallelFor(nv, [&](int64_t v) {
    const int32_t n = count[v];
    if (n == 0) return;
    int32_t c0 = low[v];
    bool boundary = false;
    for (int32_t i = 0, c = c0; i < n; ++i) {
      if (t.twin[c] < 0) {
        boundary = true;
        c0 = c;
        break;
      }
      c = t.next(t.twin[c]);
    }
    int32_t visited = 0;
    for (int32_t c = c0;;) {
      ++visited;
      const int32_t q = t.twin[t.prev(c)];
      if (q < 0 || q == c0 || visited > n) break;
      c = q;
    }
    if (visited != n) vbad[v] = 1;
    t.vboundary[v] = boundary;
    t.vstart[v] = c0;
    t.ringOff[v + 1] = n + boundary;
  });
  if (std::find(vbad.begin(), vbad.end(), 1) != vbad.end()) return buildTopoSearched(mesh, rings);
  for (int32_t v = 0; v < nv; ++v) t.ringOff[v + 1] += t.ringOff[v];
  t.ringV = freshVector<int32_t>(t.ringOff[nv]);
  if (ringExtras) {
    t.ringC = freshVector<int32_t>(t.ringOff[nv]);
    t.ringE = freshVector<int32_t>(t.ringOff[nv]);
    t.ringPos = freshVector<int32_t>(nc, -1);
  }
  auto next = [&t](int32_t c) { return t.next(c); };
  auto prev = [&t](int32_t c) { return t.prev(c); };
  parallelFor(nv, [&](int64_t v) {
    const int32_t c0 = t.vstart[v], u = static_cast<int32_t>(v);
    if (c0 < 0) return;
    if (ringExtras) writeRing<true>(t, u, c0, INT32_MAX, next, prev);
    else writeRing<false>(t, u, c0, INT32_MAX, next, prev);
  });
  return t;
}

}  // namespace lisse::schemes::detail
