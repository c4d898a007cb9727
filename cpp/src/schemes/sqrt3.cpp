// Kobbelt's sqrt(3) subdivision (2000), as CGAL's Sqrt3_subdivision and OpenMesh's Sqrt3T:
// a centroid in every face, interior vertices relaxed to (1 - a) v + (a / n) sum(neighbours)
// with a = (4 - 2 cos(2 pi / n)) / 9, every interior old edge flipped. Boundaries (Kobbelt's
// rule) only on every second step: each boundary edge s-t is trisected at
// (16 s + 10 t + s') / 27 and (10 s + 16 t + t') / 27 (s', t' the next boundary vertices),
// boundary vertices move to (4 s' + 19 s + 4 t) / 27 and their face gets no centroid; on the
// other steps boundary vertices stay and boundary edges are kept.
#include <algorithm>
#include <climits>
#include <cmath>
#include <string>

#include "lisse/core/errors.hpp"
#include "topo.hpp"

namespace lisse::schemes::detail {

namespace {

// Every sqrt3 level is triangles (faces 3f .. 3f+2), so corners are walked arithmetically; the
// intermediate children carry no off/cface (and no edgeV, ringC/ringE/ringPos: unread here).
inline int32_t tnext(int32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline int32_t tprev(int32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }
inline int32_t tface(int32_t c) { return c / 3; }
inline int32_t numEdgesOf(const Topo& t) { return static_cast<int32_t>(t.edgeC.size() / 2); }

int32_t otherBoundaryNeighbour(const Topo& t, int32_t v, int32_t u) {
  const int32_t first = t.ringV[t.ringOff[v]], last = t.ringV[t.ringOff[v + 1] - 1];
  return first == u ? last : first;
}

// The rings of a child made by sqrt3Topology (ringOff, ringV; vstart of an interior vertex
// moved to its lowest corner, as finishTopo and buildTopo do).
void triangleRings(Topo& t) {
  const int32_t nv = t.nv;
  t.ringOff = freshVector<int32_t>(static_cast<size_t>(nv) + 1);
  parallelFor(nv, [&](int64_t v) {
    t.ringOff[v + 1] = ringSizeFromStart(t, static_cast<int32_t>(v), tprev);
  });
  for (int32_t v = 0; v < nv; ++v) t.ringOff[v + 1] += t.ringOff[v];
  t.ringV = freshVector<int32_t>(t.ringOff[nv]);
  parallelFor(nv, [&](int64_t v) {
    if (t.vstart[v] >= 0)
      writeRing<false>(t, static_cast<int32_t>(v), t.vstart[v], INT32_MAX, tnext, tprev);
  });
}

// The child topology when no face has a trisected boundary edge (every step of a closed mesh,
// and the non-border steps): faces T1 = (a, qg, qf), T2 = (b, qf, qg) per interior edge a->b
// (corners c in f, d in g), (a, b, qf) per boundary edge. Child edges: the spoke fv[k] - q of
// every parent corner k (id k), then one per parent edge (the flipped edge, or the kept boundary
// edge; id #C + e). first(e): the first child face of parent edge e.
// rings (the child is refined again): twin, edgeC, vboundary, vstart and rings, no off/edgeV;
// otherwise (the last level) off, fv, cedge and edgeV only, the big arrays faulted in by both
// cores (freshVector) and each value written once.
template <typename First>
Topo sqrt3Topology(const Topo& t, First first, bool rings) {
  Topo o;
  const int32_t nv = t.nv, nf = t.nf, ne = numEdgesOf(t), nc = t.numCorners();
  o.nv = nv + nf;
  o.nf = first(ne);
  const bool full = rings;
  const size_t ncOut = 3 * static_cast<size_t>(o.nf), neOut = static_cast<size_t>(nc) + ne;
  o.fv = freshVector<int32_t>(ncOut);
  o.cedge = freshVector<int32_t>(ncOut);
  if (full) {
    o.twin = freshVector<int32_t>(ncOut);
    o.edgeC = freshVector<int32_t>(2 * neOut);
  } else {
    o.off = freshVector<int32_t>(static_cast<size_t>(o.nf) + 1);
    parallelFor(o.nf + 1, [&](int64_t f) { o.off[f] = static_cast<int32_t>(3 * f); });
    o.edgeV = freshVector<int32_t>(2 * neOut);
  }
  auto q = [&](int32_t k) { return nv + tface(k); };
  // The spoke half-edges of parent corner k: out(k) = q -> fv[k], in(k) = fv[k] -> q.
  auto out = [&](int32_t k) {
    const int32_t e = t.cedge[k];
    return k == t.edgeC[2 * e] ? 3 * first(e) + 2 : 3 * (first(e) + 1) + 2;
  };
  auto inn = [&](int32_t k) {
    const int32_t p = tprev(k), e = t.cedge[p];
    if (p != t.edgeC[2 * e]) return 3 * first(e);
    return t.edgeC[2 * e + 1] < 0 ? 3 * first(e) + 1 : 3 * (first(e) + 1);
  };
  parallelFor(ne, [&](int64_t ei) {
    const int32_t e = static_cast<int32_t>(ei), c = t.edgeC[2 * e], d = t.edgeC[2 * e + 1];
    const int32_t a = t.fv[c], nc1 = tnext(c), b = t.fv[nc1], f1 = 3 * first(e), id = nc + e;
    if (d >= 0) {
      const int32_t nd = tnext(d), f2 = f1 + 3, qf = q(c), qg = q(d);
      o.fv[f1] = a, o.fv[f1 + 1] = qg, o.fv[f1 + 2] = qf;
      o.fv[f2] = b, o.fv[f2 + 1] = qf, o.fv[f2 + 2] = qg;
      o.cedge[f1] = nd, o.cedge[f1 + 1] = id, o.cedge[f1 + 2] = c;
      o.cedge[f2] = nc1, o.cedge[f2 + 1] = id, o.cedge[f2 + 2] = d;
      if (!full) {
        o.edgeV[2 * id] = qg, o.edgeV[2 * id + 1] = qf;
        return;
      }
      o.twin[f1] = out(nd), o.twin[f1 + 1] = f2 + 1, o.twin[f1 + 2] = inn(c);
      o.twin[f2] = out(nc1), o.twin[f2 + 1] = f1 + 1, o.twin[f2 + 2] = inn(d);
      o.edgeC[2 * id] = f1 + 1, o.edgeC[2 * id + 1] = f2 + 1;
    } else {
      o.fv[f1] = a, o.fv[f1 + 1] = b, o.fv[f1 + 2] = q(c);
      o.cedge[f1] = id, o.cedge[f1 + 1] = nc1, o.cedge[f1 + 2] = c;
      if (!full) {
        o.edgeV[2 * id] = a, o.edgeV[2 * id + 1] = b;
        return;
      }
      o.twin[f1] = -1, o.twin[f1 + 1] = out(nc1), o.twin[f1 + 2] = inn(c);
      o.edgeC[2 * id] = f1, o.edgeC[2 * id + 1] = -1;
    }
  });
  parallelFor(nc, [&](int64_t ki) {
    const int32_t k = static_cast<int32_t>(ki);
    if (full)
      o.edgeC[2 * k] = inn(k), o.edgeC[2 * k + 1] = out(k);
    else
      o.edgeV[2 * k] = t.fv[k], o.edgeV[2 * k + 1] = q(k);
  });
  if (!full) return o;
  o.vboundary = freshVector<uint8_t>(o.nv);
  o.vstart = freshVector<int32_t>(o.nv);
  parallelFor(nv, [&](int64_t v) {
    o.vboundary[v] = t.vboundary[v];
    const int32_t s = t.vstart[v];
    o.vstart[v] = s < 0 ? -1 : t.twin[s] < 0 ? 3 * first(t.cedge[s]) : inn(s);
  });
  parallelFor(nf, [&](int64_t f) { o.vstart[nv + f] = out(static_cast<int32_t>(3 * f)); });
  triangleRings(o);
  return o;
}

}  // namespace

StepOut sqrt3Step(const Topo& t, bool borderStep, const StepIn& in) {
  StepOut o;
  const int32_t nf = t.nf, ne = numEdgesOf(t), nv = t.nv;
  const bool open = std::find(t.vboundary.begin(), t.vboundary.end(), 1) != t.vboundary.end();
  // Kobbelt's a(n) per valence, computed once.
  int32_t maxValence = 0;
  for (int32_t v = 0; v < nv; ++v) maxValence = std::max(maxValence, t.valence(v));
  std::vector<double> alpha(static_cast<size_t>(maxValence) + 1, 0.0);
  for (int32_t n = 1; n <= maxValence; ++n) alpha[n] = (4.0 - 2.0 * std::cos(2.0 * M_PI / n)) / 9.0;
  // Faces, per old edge: two after the flip (interior), one (boundary).
  std::vector<int32_t> first;
  if (open) {
    first.assign(static_cast<size_t>(ne) + 1, 0);
    for (int32_t e = 0; e < ne; ++e) first[e + 1] = first[e] + (t.boundaryEdge(e) ? 1 : 2);
  }
  if (!(borderStep && open)) {
    // No boundary edge is trisected: old vertices, then one centroid per face (nv + f).
    const int32_t onv = nv + nf;
    auto oldRow = [&](int32_t r, int32_t* cols, double* w) -> int32_t {
      const int32_t n = t.valence(r);
      cols[0] = r;
      if (n == 0 || t.vboundary[r]) return w[0] = 1.0, 1;  // isolated, or a kept boundary vertex
      const double a = alpha[n];
      w[0] = 1.0 - a;
      for (int32_t i = 0; i < n; ++i) cols[1 + i] = t.ringV[t.ringOff[r] + i], w[1 + i] = a / n;
      return n + 1;
    };
    if (in.matrix) {
      computeRows(
          o, onv, nv,
          [&](int32_t r) -> int32_t { return r < nv ? (t.vboundary[r] ? 1 : t.valence(r) + 1) : 3; },
          [&](int32_t r, int32_t* cols, double* w) -> int32_t {
            if (r < nv) return oldRow(r, cols, w);
            for (int32_t k = 0; k < 3; ++k) cols[k] = t.fv[3 * (r - nv) + k], w[k] = 1.0 / 3;
            return 3;
          }, in);
    } else {
      // The points straight from the stencils (the sums of computeRows, term by term).
      const double* p = in.points->data();
      o.points = freshVector<double>(3 * static_cast<size_t>(onv));
      double* pts = o.points.data();
      parallelFor(nv, [&](int64_t r) {
        const int32_t n = t.valence(static_cast<int32_t>(r));
        const double* x0 = p + 3 * r;
        double x = 0, y = 0, z = 0;
        if (n == 0 || t.vboundary[r]) {
          x += 1.0 * x0[0], y += 1.0 * x0[1], z += 1.0 * x0[2];
        } else {
          const double a = alpha[n], w0 = 1.0 - a, wn = a / n;
          x += w0 * x0[0], y += w0 * x0[1], z += w0 * x0[2];
          const int32_t* ring = t.ringV.data() + t.ringOff[r];
          for (int32_t i = 0; i < n; ++i) {
            const double* u = p + 3 * static_cast<int64_t>(ring[i]);
            x += wn * u[0], y += wn * u[1], z += wn * u[2];
          }
        }
        double* d = pts + 3 * r;
        d[0] = x, d[1] = y, d[2] = z;
      });
      parallelFor(nf, [&](int64_t f) {
        const int32_t* c = t.fv.data() + 3 * f;
        const double w = 1.0 / 3;
        double x = 0, y = 0, z = 0;
        for (int32_t k = 0; k < 3; ++k) {
          const double* u = p + 3 * static_cast<int64_t>(c[k]);
          x += w * u[0], y += w * u[1], z += w * u[2];
        }
        double* d = pts + 3 * (nv + f);
        d[0] = x, d[1] = y, d[2] = z;
      });
    }
    if (open)
      o.child = sqrt3Topology(t, [&](int32_t e) { return first[e]; }, in.childRings);
    else
      o.child = sqrt3Topology(t, [](int32_t e) { return 2 * e; }, in.childRings);
    return o;
  }
  // A border step with boundary edges. The boundary corner of each face (-1: none): at most one.
  std::vector<int32_t> bcorner(nf, -1), base(static_cast<size_t>(nf) + 1, 0);
  parallelFor(nf, [&](int64_t f) {
    int32_t n = 0;
    for (int32_t c = static_cast<int32_t>(3 * f); c < 3 * f + 3; ++c)
      if (t.twin[c] < 0) bcorner[f] = c, ++n;
    if (n > 1)
      throw TopologyError("face " + std::to_string(f) + " has " + std::to_string(n) +
                          " boundary edges at a sqrt3 boundary step (at most one allowed)");
  });
  for (int32_t f = 0; f < nf; ++f) base[f + 1] = base[f] + (bcorner[f] >= 0 ? 2 : 1);
  const int32_t onv = nv + base[nf];
  // Vertex rows: old vertices, then each face's one or two new points.
  std::vector<int32_t> rowFace(base[nf]);
  parallelFor(nf, [&](int64_t f) {
    for (int32_t i = base[f]; i < base[f + 1]; ++i) rowFace[i] = static_cast<int32_t>(f);
  });
  computeRows(
      o, onv, nv,
      [&](int32_t r) -> int32_t {
        if (r < nv) return t.vboundary[r] ? 3 : t.valence(r) + 1;
        return 3;
      },
      [&](int32_t r, int32_t* cols, double* w) -> int32_t {
        if (r < nv) {
          const int32_t n = t.valence(r);
          cols[0] = r;
          if (n == 0) return w[0] = 1.0, 1;  // isolated vertex
          if (t.vboundary[r]) {
            w[0] = 19.0 / 27;
            cols[1] = t.ringV[t.ringOff[r]];
            cols[2] = t.ringV[t.ringOff[r + 1] - 1];
            w[1] = w[2] = 4.0 / 27;
            return 3;
          }
          const double a = alpha[n];
          w[0] = 1.0 - a;
          for (int32_t i = 0; i < n; ++i) cols[1 + i] = t.ringV[t.ringOff[r] + i], w[1 + i] = a / n;
          return n + 1;
        }
        const int32_t i = r - nv, f = rowFace[i];
        if (bcorner[f] < 0) {
          for (int32_t k = 0; k < 3; ++k) cols[k] = t.fv[3 * f + k], w[k] = 1.0 / 3;
          return 3;
        }
        const int32_t c = bcorner[f];
        int32_t s = t.fv[c], u = t.fv[tnext(c)];  // boundary edge s -> u
        if (i != base[f]) std::swap(s, u);         // second point: near u
        cols[0] = s, w[0] = 16.0 / 27;
        cols[1] = u, w[1] = 10.0 / 27;
        cols[2] = otherBoundaryNeighbour(t, s, u), w[2] = 1.0 / 27;
        return 3;
      }, in);
  // The faces, and the connectivity found generically.
  const int32_t nfo = first[ne];
  std::vector<int32_t> off, fv;
  off.resize(static_cast<size_t>(nfo) + 1);
  parallelFor(nfo + 1, [&](int64_t f) { off[f] = static_cast<int32_t>(3 * f); });
  fv.resize(3 * static_cast<size_t>(nfo));
  // The new vertex of face f's child beside corner c's edge.
  auto q = [&](int32_t c) -> int32_t {
    const int32_t f = tface(c), b = bcorner[f];
    if (b < 0) return nv + base[f];
    if (c == tnext(b)) return nv + base[f] + 1;  // beside the trisected edge's end
    return nv + base[f];                         // c == prev(b)
  };
  parallelFor(ne, [&](int64_t e) {
    const int32_t c = t.edgeC[2 * e], d = t.edgeC[2 * e + 1];
    const int32_t a = t.fv[c], b = t.fv[tnext(c)];
    int32_t* out = fv.data() + 3 * first[e];
    if (d >= 0) {
      const int32_t qf = q(c), qg = q(d);
      out[0] = a, out[1] = qg, out[2] = qf;
      out[3] = b, out[4] = qf, out[5] = qg;
    } else {
      const int32_t f = tface(c);
      out[0] = nv + base[f], out[1] = nv + base[f] + 1, out[2] = t.fv[tprev(c)];
    }
  });
  o.child = buildTopo(onv, std::move(off), std::move(fv), in.childRings);
  return o;
}

}  // namespace lisse::schemes::detail
