// Crease logic and masks, transcribed from the behaviour of OpenSubdiv 3.5's Sdc. Float
// sharpness arithmetic keeps Sdc's operation order: the sums run over the incident edges in
// OpenSubdiv's vertex-edge order, which the topology reproduces.
#include "subdiv/rules.hpp"

#include <cmath>
#include <vector>

namespace lisse::subdiv::rules {

float childEdgeSharpnessAtVertex(bool chaikin, float s, int n, const float* ring) {
  if (!chaikin || n < 2) return decrement(s);
  if (s <= kSmooth) return kSmooth;
  if (s >= kInfinite) return kInfinite;
  float sum = 0.0f;
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (isSemiSharp(ring[i])) {
      ++count;
      sum += ring[i];
    }
  if (count > 1) {
    // Chaikin: 3/4 of the edge's own sharpness plus 1/4 of the average of the others.
    const float others = (sum - s) / static_cast<float>(count - 1);
    s = (0.75f * s) + (0.25f * others);
  }
  s -= 1.0f;
  return isSharp(s) ? s : kSmooth;
}

void childEdgeSharpnessAroundVertex(bool chaikin, int n, const float* parent, float* child) {
  if (!chaikin || n < 2) {
    for (int i = 0; i < n; ++i) child[i] = decrement(parent[i]);
    return;
  }
  float sum = 0.0f;
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (isSemiSharp(parent[i])) {
      ++count;
      sum += parent[i];
    }
  if (count == 0) {
    for (int i = 0; i < n; ++i) child[i] = parent[i];
    return;
  }
  for (int i = 0; i < n; ++i) {
    const float p = parent[i];
    if (p <= kSmooth) {
      child[i] = kSmooth;
    } else if (p >= kInfinite) {
      child[i] = kInfinite;
    } else if (count == 1) {
      child[i] = decrement(p);
    } else {
      const float others = (sum - p) / static_cast<float>(count - 1);
      float c = ((0.75f * p) + (0.25f * others)) - 1.0f;
      child[i] = c <= kSmooth ? kSmooth : c;
    }
  }
}

float fractionalWeight(bool chaikin, float parentVertex, float childVertex, int n,
                       const float* parent, const float* child) {
  int count = 0;
  float sum = 0.0f;
  if (isSharp(parentVertex) && childVertex <= kSmooth) {
    count = 1;
    sum = parentVertex;
  }
  for (int i = 0; i < n; ++i) {
    const bool decays = chaikin ? (isSharp(parent[i]) && child[i] <= kSmooth)
                                : (isSharp(parent[i]) && parent[i] <= 1.0f);
    if (decays) {
      sum += parent[i];
      ++count;
    }
  }
  if (count == 0) return 0.0f;
  const float w = sum / static_cast<float>(count);
  return w > 1.0f ? 1.0f : w;
}

void loopSmoothWeights(int n, double& vertexWeight, double& edgeWeight) {
  if (n == 6) {
    edgeWeight = 0.0625;
    vertexWeight = 0.625;
    return;
  }
  // Same expression order as Sdc's Loop scheme (HbrLoopSubdivision), for identical weights.
  const double valence = static_cast<double>(n);
  const double inv = 1.0 / valence;
  const double cosTheta = std::cos(M_PI * 2.0 * inv);
  const double beta = 0.25 * cosTheta + 0.375;
  edgeWeight = (0.625 - (beta * beta)) * inv;
  vertexWeight = 1.0 - (edgeWeight * valence);
}

EdgeMask edgeMask(const Options& options, float sharpness, bool childCrease, int numFaces,
                  int faceSize0, int faceSize1) {
  EdgeMask m;
  if (options.scheme == Scheme::Bilinear) return m;  // always the midpoint
  const bool smoothParent = sharpness <= 0.0f;
  if (!smoothParent && childCrease) return m;  // crease: midpoint
  // Smooth mask (numFaces is 2 here: boundary edges are infinitely sharp).
  m.numFaces = numFaces;
  if (options.scheme == Scheme::CatmullClark) {
    const bool tri0 = faceSize0 == 3, tri1 = faceSize1 == 3;
    if (options.triangleRule == TriangleRule::Smooth && numFaces == 2 && (tri0 || tri1)) {
      const double kTri = 0.470;
      const double w0 = tri0 ? kTri : 0.25, w1 = tri1 ? kTri : 0.25;
      const double fw = 0.5 * (w0 + w1);
      const double vw = 0.5 * (1.0 - 2.0 * fw);
      m.v0 = m.v1 = vw;
      m.f0 = m.f1 = fw;
    } else {
      m.v0 = m.v1 = 0.25;
      m.f0 = m.f1 = numFaces == 2 ? 0.25 : 0.5 / numFaces;
    }
  } else {  // Loop: face weights on the vertices opposite the edge
    m.v0 = m.v1 = 0.375;
    m.f0 = m.f1 = numFaces == 2 ? 0.125 : 0.125 * (2.0 / numFaces);
  }
  if (smoothParent) return m;
  // Crease to smooth: blend with the parent sharpness itself as the weight (unclamped, as Sdc).
  const double p = static_cast<double>(sharpness), c = 1.0 - p;
  m.v0 = p * 0.5 + c * m.v0;
  m.v1 = p * 0.5 + c * m.v1;
  m.f0 *= c;
  m.f1 *= c;
  return m;
}

namespace {

struct LocalMask {
  double v = 0;
  std::vector<double> e, f;
  bool hasEdges = false, hasFaces = false;
};

void assign(const Options& o, Rule rule, int numEdges, int numFaces, const float* edgeSharpness,
            LocalMask& m) {
  m.e.assign(numEdges, 0.0);
  m.f.assign(numFaces, 0.0);
  m.hasEdges = m.hasFaces = false;
  if (rule == kRuleSmooth || rule == kRuleDart) {
    if (o.scheme == Scheme::CatmullClark) {
      const int n = numFaces;
      m.v = static_cast<double>(n - 2) / static_cast<double>(n);
      const double w = 1.0 / static_cast<double>(n * n);
      for (auto& x : m.e) x = w;
      for (auto& x : m.f) x = w;
      m.hasEdges = m.hasFaces = true;
    } else {
      double vw, ew;
      loopSmoothWeights(numFaces, vw, ew);
      m.v = vw;
      for (auto& x : m.e) x = ew;
      m.hasEdges = true;
    }
  } else if (rule == kRuleCrease) {
    int a = 0, b = numEdges - 1;  // first and last sharp edges (GetSharpEdgePairOfCrease)
    while (edgeSharpness[a] <= 0.0f) ++a;
    while (edgeSharpness[b] <= 0.0f) --b;
    m.v = 0.75;
    m.e[a] = 0.125;
    m.e[b] = 0.125;
    m.hasEdges = true;
  } else {
    m.v = 1.0;
  }
}

}  // namespace

void vertexMask(const Options& o, int numEdges, int numFaces, float parentVertex,
                const float* parentEdge, Rule parentRule, Rule childRule, VertexMaskOut& out) {
  for (int i = 0; i < numEdges; ++i) out.e[i] = 0.0;
  for (int i = 0; i < numFaces; ++i) out.f[i] = 0.0;
  if (o.scheme == Scheme::Bilinear) {  // the corner mask, always
    out.v = 1.0;
    out.hasEdges = out.hasFaces = false;
    return;
  }
  LocalMask p;
  assign(o, parentRule, numEdges, numFaces, parentEdge, p);
  if (parentRule == kRuleSmooth || parentRule == kRuleDart || childRule == parentRule) {
    out.v = p.v;
    for (int i = 0; i < numEdges; ++i) out.e[i] = p.e[i];
    for (int i = 0; i < numFaces; ++i) out.f[i] = p.f[i];
    out.hasEdges = p.hasEdges;
    out.hasFaces = p.hasFaces;
    return;
  }
  // Transition: the child rule from the decayed sharpness, blended by the fractional weight.
  const bool chaikin = o.creaseMethod == CreaseMethod::Chaikin;
  std::vector<float> childEdge(numEdges);
  childEdgeSharpnessAroundVertex(chaikin, numEdges, parentEdge, childEdge.data());
  const float childVertex = decrement(parentVertex);
  LocalMask c;
  assign(o, childRule, numEdges, numFaces, childEdge.data(), c);
  const double pw =
      fractionalWeight(chaikin, parentVertex, childVertex, numEdges, parentEdge, childEdge.data());
  const double cw = 1.0 - pw;
  // Sdc's CombineVertexVertexMasks: weights missing from the parent mask count as zero.
  out.v = pw * p.v + cw * c.v;
  for (int i = 0; i < numEdges; ++i)
    out.e[i] = c.hasEdges ? (p.hasEdges ? pw * p.e[i] + cw * c.e[i] : cw * c.e[i]) : p.e[i];
  for (int i = 0; i < numFaces; ++i)
    out.f[i] = c.hasFaces ? (p.hasFaces ? pw * p.f[i] + cw * c.f[i] : cw * c.f[i]) : p.f[i];
  out.hasEdges = p.hasEdges || c.hasEdges;
  out.hasFaces = p.hasFaces || c.hasFaces;
}

}  // namespace lisse::subdiv::rules
