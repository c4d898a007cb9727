// Doo-Sabin (1978), as CGAL's DooSabin_subdivision: one new vertex per face corner, at
//   quads:   (9 v_k + 3 v_{k+1} + v_{k+2} + 3 v_{k-1}) / 16,
//   n-gons:  a_0 = (n + 5) / (4n), a_j = (3 + 2 cos(2 pi j / n)) / (4n),
// and three kinds of faces: one per face (its corner points), one quad per interior edge, one
// n-gon per interior vertex of valence n. Boundary edges and boundary vertices make no face
// (what CGAL's DQQ host leaves after removing the faces along the border).
#include <cmath>
#include <string>

#include "lisse/core/errors.hpp"
#include "lisse/core/interrupt.hpp"

#include "topo.hpp"

namespace lisse::schemes::detail {

StepOut dooSabinStep(const Topo& t, const StepIn& in) {
  StepOut o;
  for (int32_t v = 0; v < t.nv; ++v)
    if (!t.vboundary[v] && t.valence(v) > 0 && t.valence(v) < 3)
      throw TopologyError("vertex " + std::to_string(v) + " has valence " +
                          std::to_string(t.valence(v)) +
                          ": Doo-Sabin would make a face of fewer than 3 sides there");
  const int32_t nc = t.numCorners();
  Topo& ch = o.child;
  ch.nv = nc;
  // Weights per face size, computed once per size present (as CGAL: from 5/n + 1 and cos).
  int32_t maxSize = 0;
  for (int32_t f = 0; f < t.nf; ++f) maxSize = std::max(maxSize, t.size(f));
  // (every size up to the largest, present or not, was n cosines each: a 16,000-gon cost 1.3e8
  // cosines, 5 s)
  std::vector<std::vector<double>> w(static_cast<size_t>(maxSize) + 1);
  std::vector<uint8_t> present(static_cast<size_t>(maxSize) + 1, 0);
  for (int32_t f = 0; f < t.nf; ++f) present[t.size(f)] = 1;
  for (int32_t n = 3; n <= maxSize; ++n) {
    if (!present[n]) continue;
    w[n].resize(n);
    if (n == 4) {
      w[n] = {9.0 / 16, 3.0 / 16, 1.0 / 16, 3.0 / 16};
      continue;
    }
    for (int32_t j = 0; j < n; ++j)
      w[n][j] = (j == 0 ? 5.0 / n + 1 : (3 + 2 * std::cos(2 * j * M_PI / n)) / n) / 4;
  }
  // A face's mask is dense (each of its n corners weighs all n vertices): n^2 terms, minutes
  // for one 100,000-gon. Without a matrix to build, a face above kDense sides sums its points
  // once instead: with S = sum v_m, C = sum cos(2 pi m / n) v_m, Sn = sum sin(2 pi m / n) v_m,
  // corner k is v_k / 4 + (3 S + 2 (cos(2 pi k / n) C + sin(2 pi k / n) Sn)) / (4 n), the
  // same weights regrouped (equal up to rounding).
  constexpr int32_t kDense = 64;
  auto row = [&](int32_t c, int32_t* cols, double* ws) {
    const int32_t f = t.cface[c], b = t.off[f], n = t.size(f), k = c - b;
    for (int32_t j = 0; j < n; ++j) {
      cols[j] = t.fv[b + (k + j) % n];
      ws[j] = w[n][j];
    }
    return n;
  };
  if (in.matrix || maxSize <= kDense) {
    computeRows(o, nc, t.nv, [&](int32_t c) { return t.size(t.cface[c]); }, row, in);
  } else {
    const double* p = in.points->data();
    o.points.resize(3 * static_cast<size_t>(nc));
    parallelFor(t.nf, [&](int64_t f) {
      const int32_t b = t.off[f], n = t.size(static_cast<int32_t>(f));
      double* out = o.points.data() + 3 * static_cast<size_t>(b);
      if (n <= kDense) {
        std::vector<int32_t> cols(n);
        std::vector<double> ws(n);
        for (int32_t k = 0; k < n; ++k) {
          row(b + k, cols.data(), ws.data());
          for (int a = 0; a < 3; ++a) {
            double x = 0;
            for (int32_t j = 0; j < n; ++j) x += ws[j] * p[3 * static_cast<size_t>(cols[j]) + a];
            out[3 * k + a] = x;
          }
        }
        return;
      }
      double S[3] = {0, 0, 0}, C[3] = {0, 0, 0}, Sn[3] = {0, 0, 0};
      for (int32_t m = 0; m < n; ++m) {
        if (m % 65536 == 0) core::pollInterrupt();
        const double* q = p + 3 * static_cast<size_t>(t.fv[b + m]);
        const double cm = std::cos(2 * m * M_PI / n), sm = std::sin(2 * m * M_PI / n);
        for (int a = 0; a < 3; ++a) S[a] += q[a], C[a] += cm * q[a], Sn[a] += sm * q[a];
      }
      for (int32_t k = 0; k < n; ++k) {
        const double* q = p + 3 * static_cast<size_t>(t.fv[b + k]);
        const double ck = std::cos(2 * k * M_PI / n), sk = std::sin(2 * k * M_PI / n);
        for (int a = 0; a < 3; ++a)
          out[3 * k + a] = q[a] / 4 + (3 * S[a] + 2 * (ck * C[a] + sk * Sn[a])) / (4.0 * n);
      }
    });
  }
  // Faces: F-faces (the corners of each face), E-faces (interior edges), V-faces (interior
  // vertices, corners in ring order). Child vertex = parent corner. Child edges: A(c) = c ->
  // next(c) (F-face side, id c), and per interior edge e (index ie) the E-face sides at its two
  // ends (ids #C + 2 ie + 0 at edgeV[2e], + 1 at edgeV[2e+1]), shared with the V-faces.
  const int32_t ne = t.numEdges();
  std::vector<int32_t> ie(ne), vFace(t.nv);
  int32_t count = t.nf, nie = 0;
  for (int32_t e = 0; e < ne; ++e) ie[e] = t.boundaryEdge(e) ? -1 : nie++;
  const int32_t firstV = t.nf + nie;
  count = firstV;
  for (int32_t v = 0; v < t.nv; ++v)
    vFace[v] = (t.vboundary[v] || t.valence(v) == 0) ? -1 : count++;
  ch.nf = count;
  ch.off.assign(static_cast<size_t>(count) + 1, 0);
  for (int32_t f = 0; f < t.nf; ++f) ch.off[f + 1] = t.off[f + 1];
  for (int32_t k = 0; k < nie; ++k) ch.off[t.nf + k + 1] = t.off[t.nf] + 4 * (k + 1);
  for (int32_t v = 0, f = firstV; v < t.nv; ++v)
    if (vFace[v] >= 0) ch.off[f + 1] = ch.off[f] + t.valence(v), ++f;
  const int32_t cnc = ch.off[count], cne = nc + 2 * nie;
  const bool full = in.childRings;  // the last level needs only faces and edges
  ch.fv.resize(cnc);
  ch.twin.resize(cnc);
  ch.cedge.resize(cnc);
  ch.edgeV.resize(2 * static_cast<size_t>(cne));
  ch.edgeC.resize(full ? 2 * static_cast<size_t>(cne) : 0);
  auto eBase = [&](int32_t e) { return t.off[t.nf] + 4 * ie[e]; };
  // The V-face corner of vertex v whose side is shared with the E-face of the edge of corner
  // k (k leaves v): the ring entry before k.
  auto vCorner = [&](int32_t v, int32_t k) {
    const int32_t n = t.valence(v);
    return ch.off[vFace[v]] + (t.ringPos[k] + n - 1) % n;
  };
  parallelFor(nc, [&](int64_t ci) {
    const int32_t c = static_cast<int32_t>(ci), e = t.cedge[c], nx = t.next(c);
    ch.fv[c] = c;
    ch.cedge[c] = c;
    ch.twin[c] = ie[e] < 0 ? -1 : eBase(e) + (c == t.edgeC[2 * e] ? 0 : 2);
    ch.edgeV[2 * c] = c, ch.edgeV[2 * c + 1] = nx;
    if (full) ch.edgeC[2 * c] = c, ch.edgeC[2 * c + 1] = ch.twin[c];
  });
  parallelFor(ne, [&](int64_t ei) {
    const int32_t e = static_cast<int32_t>(ei);
    if (ie[e] < 0) return;
    const int32_t c = t.edgeC[2 * e], d = t.edgeC[2 * e + 1], B = eBase(e);
    const int32_t a = t.fv[c], b = t.fv[d], id = nc + 2 * ie[e];
    int32_t* q = ch.fv.data() + B;
    q[0] = t.next(c), q[1] = c, q[2] = t.next(d), q[3] = d;
    ch.cedge[B] = c, ch.twin[B] = c;
    ch.cedge[B + 1] = id, ch.twin[B + 1] = vFace[a] < 0 ? -1 : vCorner(a, c);
    ch.cedge[B + 2] = d, ch.twin[B + 2] = d;
    ch.cedge[B + 3] = id + 1, ch.twin[B + 3] = vFace[b] < 0 ? -1 : vCorner(b, d);
    ch.edgeV[2 * id] = c, ch.edgeV[2 * id + 1] = t.next(d);
    ch.edgeV[2 * id + 2] = d, ch.edgeV[2 * id + 3] = t.next(c);
    if (!full) return;
    ch.edgeC[2 * id] = B + 1, ch.edgeC[2 * id + 1] = ch.twin[B + 1];
    ch.edgeC[2 * id + 2] = B + 3, ch.edgeC[2 * id + 3] = ch.twin[B + 3];
  });
  parallelFor(t.nv, [&](int64_t v) {
    if (vFace[v] < 0) return;
    const int32_t O = ch.off[vFace[v]], r0 = t.ringOff[v], n = t.valence(static_cast<int32_t>(v));
    for (int32_t i = 0; i < n; ++i) {
      const int32_t k = t.ringC[r0 + (i + 1) % n], e = t.cedge[k];
      ch.fv[O + i] = t.ringC[r0 + i];
      const bool firstSide = k == t.edgeC[2 * e];
      ch.twin[O + i] = eBase(e) + (firstSide ? 1 : 3);
      ch.cedge[O + i] = nc + 2 * ie[e] + (firstSide ? 0 : 1);
    }
  });
  if (!full) return o;
  ch.vboundary.resize(nc);
  ch.vstart.resize(nc);
  parallelFor(nc, [&](int64_t ci) {
    const int32_t c = static_cast<int32_t>(ci), a = t.fv[c], e = t.cedge[c];
    ch.vboundary[c] = t.vboundary[a];
    ch.vstart[c] = (ch.twin[c] < 0 || !t.vboundary[a])
                       ? c
                       : eBase(e) + (c == t.edgeC[2 * e] ? 1 : 3);
  });
  finishTopo(ch, in.childRings);
  return o;
}

}  // namespace lisse::schemes::detail
