// One level of vertex data. Dense loops take the smooth fast paths and skip sharp components;
// sparse loops over the sharp edges and special vertices apply the general masks. Each output
// row is written by one task, so results do not depend on the thread count.
#include "subdiv/interpolate.hpp"

#include <tbb/parallel_for.h>

#include <vector>

#include "subdiv/refine.hpp"
#include "subdiv/rules.hpp"
#include "parallel.hpp"

namespace lisse::subdiv {
namespace {


// W > 0: compile-time width (3 for points); W == 0: runtime width.
template <int W, int N>
struct Kernel {
  const Level& P;
  const Level& C;
  const Options& o;
  const double* __restrict__ src;
  double* __restrict__ dst;
  int width;
  int32_t fBase, eBase;

  int w() const { return W > 0 ? W : width; }
  int32_t next(int32_t c) const { return N == 4 ? (c & ~3) | ((c + 1) & 3) : P.next(c); }
  int32_t prev(int32_t c) const { return N == 4 ? (c & ~3) | ((c + 3) & 3) : P.prev(c); }
  int32_t face(int32_t c) const { return N == 4 ? c >> 2 : N == 3 ? c / 3 : P.cornerFace[c]; }
  const double* s(int32_t v) const { return src + static_cast<int64_t>(v) * w(); }
  double* d(int32_t v) const { return dst + static_cast<int64_t>(v) * w(); }

  void faces() const {
    parallelFor(P.numFaces, [&](int32_t f) {
      const int32_t b = P.faceBegin(f), n = N ? N : P.faceLength(f);
      const double inv = 1.0 / n;
      double* out = d(fBase + f);
      for (int k = 0; k < w(); ++k) out[k] = 0.0;
      for (int32_t i = 0; i < n; ++i) {
        const double* x = s(P.cornerVert[b + i]);
        for (int k = 0; k < w(); ++k) out[k] += x[k];
      }
      for (int k = 0; k < w(); ++k) out[k] *= inv;
    });
  }

  void smoothEdges(bool loop) const {
    parallelFor(P.numEdges, [&](int32_t e) {
      if (P.edgeSharpness[e] > 0.0f) return;  // sparse pass
      const int32_t c = P.edgeCorner[e], t = P.cornerTwin[c];
      const double* a = s(P.edgeVerts[2 * e]);
      const double* b = s(P.edgeVerts[2 * e + 1]);
      double* out = d(eBase + e);
      if (loop) {
        const double* p = s(P.cornerVert[prev(c)]);
        const double* q = s(P.cornerVert[prev(t)]);
        for (int k = 0; k < w(); ++k) out[k] = 0.375 * (a[k] + b[k]) + 0.125 * (p[k] + q[k]);
      } else {
        const double* p = d(fBase + face(c));
        const double* q = d(fBase + face(t));
        for (int k = 0; k < w(); ++k) out[k] = 0.25 * (a[k] + b[k] + p[k] + q[k]);
      }
    });
  }

  // Edges through the general mask: sharp ones, or all of them for the smooth-triangle rule.
  void maskedEdge(int32_t e, bool childCrease, bool loop) const {
    const int32_t c = P.edgeCorner[e], t = P.cornerTwin[c];
    const float sharp = P.edgeSharpness[e];
    const int nf = t < 0 ? 1 : 2;
    const int32_t f0 = face(c), f1 = t < 0 ? -1 : face(t);
    const rules::EdgeMask m = rules::edgeMask(o, sharp, childCrease, nf, P.faceLength(f0),
                                              f1 < 0 ? 0 : P.faceLength(f1));
    const double* a = s(P.edgeVerts[2 * e]);
    const double* b = s(P.edgeVerts[2 * e + 1]);
    double* out = d(eBase + e);
    for (int k = 0; k < w(); ++k) out[k] = m.v0 * a[k] + m.v1 * b[k];
    if (m.numFaces == 0) return;
    const double* p = loop ? s(P.cornerVert[prev(c)]) : d(fBase + f0);
    for (int k = 0; k < w(); ++k) out[k] += m.f0 * p[k];
    if (m.numFaces < 2) return;
    const double* q = loop ? s(P.cornerVert[prev(t)]) : d(fBase + f1);
    for (int k = 0; k < w(); ++k) out[k] += m.f1 * q[k];
  }

  void smoothVertices(bool loop) const {
    parallelFor(P.numVertices, [&](int32_t v) {
      const uint8_t rule = P.vertRule[v];
      if (!(rule & (rules::kRuleSmooth | rules::kRuleDart))) return;  // sparse pass
      const int32_t start = P.vertCorner[v];
      double* out = d(v);
      for (int k = 0; k < w(); ++k) out[k] = 0.0;
      int n = 0;
      int32_t c = start;
      do {  // smooth vertices are interior and manifold: the walk closes
        const double* x = s(P.cornerVert[next(c)]);
        for (int k = 0; k < w(); ++k) out[k] += x[k];
        if (!loop) {
          const double* y = d(fBase + face(c));
          for (int k = 0; k < w(); ++k) out[k] += y[k];
        }
        ++n;
        c = P.cornerTwin[prev(c)];
      } while (c != start);
      const double* x = s(v);
      if (loop) {
        double vw, ew;
        rules::loopSmoothWeights(n, vw, ew);
        for (int k = 0; k < w(); ++k) out[k] = ew * out[k] + vw * x[k];
      } else {
        const double vw = static_cast<double>(n - 2) / n, ew = 1.0 / (n * n);
        for (int k = 0; k < w(); ++k) out[k] = ew * out[k] + vw * x[k];
      }
    });
  }

  void specialVertices() const {
    const auto& list = P.specialVerts;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, list.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        VertexStencil st;
                        for (size_t i = r.begin(); i < r.end(); ++i) special(list[i], st);
                      });
  }

  void special(int32_t v, VertexStencil& st) const {
    double* out = d(v);
    const double* x = s(v);
    const rules::Rule pRule = static_cast<rules::Rule>(P.vertRule[v]);
    if (pRule == rules::kRuleCorner && rules::decrement(P.vertSharpness[v]) > 0.0f) {
      for (int k = 0; k < w(); ++k) out[k] = x[k];  // stays a corner
      return;
    }
    vertexStencil(P, o, v, st);
    const rules::VertexMaskOut& m = st.mask;
    const auto& edges = st.edges;
    const auto& corners = st.corners;
    const auto& ew = st.edgeWeights;
    const auto& fw = st.faceWeights;
    const int ne = static_cast<int>(edges.size()), nf = static_cast<int>(corners.size());
    // Sdc's application order: faces, edges, then the vertex itself.
    for (int k = 0; k < w(); ++k) out[k] = 0.0;
    if (m.hasFaces)
      for (int i = 0; i < nf; ++i) {
        const double* y = d(fBase + face(corners[i]));
        for (int k = 0; k < w(); ++k) out[k] += fw[i] * y[k];
      }
    if (m.hasEdges)
      for (int i = 0; i < ne; ++i) {
        const int32_t e = edges[i];
        const int32_t a = P.edgeVerts[2 * e];
        const double* y = s(a == v ? P.edgeVerts[2 * e + 1] : a);
        for (int k = 0; k < w(); ++k) out[k] += ew[i] * y[k];
      }
    for (int k = 0; k < w(); ++k) out[k] += m.v * x[k];
  }

  void run() const {
    const bool loop = o.scheme == Scheme::Loop;
    if (o.scheme == Scheme::Bilinear) {
      faces();
      parallelFor(P.numEdges, [&](int32_t e) {
        const double* a = s(P.edgeVerts[2 * e]);
        const double* b = s(P.edgeVerts[2 * e + 1]);
        double* out = d(eBase + e);
        for (int k = 0; k < w(); ++k) out[k] = 0.5 * a[k] + 0.5 * b[k];
      });
      parallelFor(P.numVertices, [&](int32_t v) {
        for (int k = 0; k < w(); ++k) d(v)[k] = s(v)[k];
      });
      return;
    }
    if (!loop) faces();
    const bool triRule = !loop && o.triangleRule == TriangleRule::Smooth && N != 4;
    if (triRule) {
      parallelFor(P.numEdges, [&](int32_t e) {
        if (P.edgeSharpness[e] <= 0.0f) maskedEdge(e, false, loop);
      });
    } else {
      smoothEdges(loop);
    }
    const auto& list = P.sharpEdges;
    parallelFor(static_cast<int64_t>(list.size()),
                [&](int32_t i) { maskedEdge(list[i], C.parentCrease[i] != 0, loop); });
    smoothVertices(loop);
    specialVertices();
  }
};

template <int W>
void dispatch(const Level& P, const Level& C, const Options& o, const double* src, double* dst,
              int width) {
  const int32_t fBase = P.numVertices, eBase = firstChildOfEdges(P, o.scheme);
  if (P.faceSize == 4) {
    Kernel<W, 4>{P, C, o, src, dst, width, fBase, eBase}.run();
  } else if (P.faceSize == 3) {
    Kernel<W, 3>{P, C, o, src, dst, width, fBase, eBase}.run();
  } else {
    Kernel<W, 0>{P, C, o, src, dst, width, fBase, eBase}.run();
  }
}

}  // namespace

void vertexStencil(const Level& P, const Options& o, int32_t v, VertexStencil& st) {
  st.edges.clear();
  st.corners.clear();
  vertexEdges(P, v, st.edges, &st.corners);
  const int ne = static_cast<int>(st.edges.size()), nf = static_cast<int>(st.corners.size());
  st.sharp.resize(ne);
  st.childSharp.resize(ne);
  for (int i = 0; i < ne; ++i) st.sharp[i] = P.edgeSharpness[st.edges[i]];
  // The child rule from the child's sharpness (decayed vertex, child edges at v).
  rules::childEdgeSharpnessAroundVertex(o.creaseMethod == CreaseMethod::Chaikin, ne,
                                        st.sharp.data(), st.childSharp.data());
  int count = 0;
  for (float cs : st.childSharp) count += cs > 0.0f;
  const rules::Rule pRule = static_cast<rules::Rule>(P.vertRule[v]);
  const rules::Rule cRule = rules::ruleOf(rules::decrement(P.vertSharpness[v]), count);
  st.edgeWeights.assign(ne, 0.0);
  st.faceWeights.assign(nf, 0.0);
  st.mask = rules::VertexMaskOut();
  st.mask.e = st.edgeWeights.data();
  st.mask.f = st.faceWeights.data();
  rules::vertexMask(o, ne, nf, P.vertSharpness[v], st.sharp.data(), pRule, cRule, st.mask);
}

void interpolate(const Level& parent, const Level& child, const Options& options,
                 const double* src, double* dst, int width) {
  if (width == 3) {
    dispatch<3>(parent, child, options, src, dst, width);
  } else if (width == 1) {
    dispatch<1>(parent, child, options, src, dst, width);
  } else {
    dispatch<0>(parent, child, options, src, dst, width);
  }
}

}  // namespace lisse::subdiv
