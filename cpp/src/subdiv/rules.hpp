#pragma once
/// Crease logic and masks, as OpenSubdiv's Sdc (sdc/crease.h, crease.cpp, scheme.h,
/// catmarkScheme.h, loopScheme.h, bilinearScheme.h). Sharpness arithmetic is in float exactly as
/// Sdc does it (same operations in the same order), so decayed values match bit for bit; mask
/// weights are double, as in PrimvarRefinerReal<double>.
#include <cstdint>

#include "lisse/subdiv/options.hpp"

namespace lisse::subdiv::rules {

constexpr float kSmooth = 0.0f;
constexpr float kInfinite = 10.0f;

/// Sdc::Crease::Rule bits.
enum Rule : uint8_t { kRuleSmooth = 1, kRuleDart = 2, kRuleCrease = 4, kRuleCorner = 8 };

inline bool isSharp(float s) { return s > kSmooth; }
inline bool isInfinite(float s) { return s >= kInfinite; }
inline bool isSemiSharp(float s) { return kSmooth < s && s < kInfinite; }

/// Uniform decay: smooth stays smooth, infinite stays 10, else s - 1 clamped at 0.
inline float decrement(float s) {
  if (s <= kSmooth) return kSmooth;
  if (s >= kInfinite) return kInfinite;
  if (s > 1.0f) return s - 1.0f;
  return kSmooth;
}

/// Crease::DetermineVertexVertexRule(vertexSharpness, sharpEdgeCount).
inline Rule ruleOf(float vertexSharpness, int sharpEdgeCount) {
  if (isSharp(vertexSharpness)) return kRuleCorner;
  return sharpEdgeCount > 2 ? kRuleCorner : static_cast<Rule>(1 << sharpEdgeCount);
}

/// Crease::SubdivideEdgeSharpnessAtVertex: the child of edge sharpness s at a vertex whose n
/// incident edges (OpenSubdiv's order) have sharpness ring[0..n).
float childEdgeSharpnessAtVertex(bool chaikin, float s, int n, const float* ring);

/// Crease::SubdivideEdgeSharpnessesAroundVertex.
void childEdgeSharpnessAroundVertex(bool chaikin, int n, const float* parent, float* child);

/// Crease::ComputeFractionalWeightAtVertex.
float fractionalWeight(bool chaikin, float parentVertex, float childVertex, int n,
                       const float* parent, const float* child);

/// An edge-vertex mask: weights of the edge's two vertices and of its (at most two) faces: face
/// centres for Catmull-Clark, the vertices opposite the edge for Loop, none for bilinear.
struct EdgeMask {
  double v0 = 0.5, v1 = 0.5;
  double f0 = 0, f1 = 0;
  int numFaces = 0;  ///< face weights used (0, 1 or 2)
};

/// Scheme::ComputeEdgeVertexMask with the parent rule from the edge sharpness and the child rule
/// from its two child edges (childCrease: both child edges sharp). faceSize0/1: sizes of the
/// edge's faces (for the smooth-triangle rule), numFaces: 1 or 2.
EdgeMask edgeMask(const Options& options, float sharpness, bool childCrease, int numFaces,
                  int faceSize0, int faceSize1);

/// A vertex-vertex mask in ring order: vertex weight, one weight per incident edge (for its far
/// vertex) and one per incident face (Catmull-Clark face centres). Buffers hold n entries.
struct VertexMaskOut {
  double v = 1.0;
  double* e = nullptr;  ///< numEdges entries, zero when unused
  double* f = nullptr;  ///< numFaces entries, zero when unused
  bool hasEdges = false, hasFaces = false;
};

/// Scheme::ComputeVertexVertexMask with the parent rule and the child rule known.
/// parentEdge: sharpness of the incident edges in ring order; parentVertex: vertex sharpness.
void vertexMask(const Options& options, int numEdges, int numFaces, float parentVertex,
                const float* parentEdge, Rule parentRule, Rule childRule, VertexMaskOut& out);

/// Loop's smooth vertex weights for valence n (edge weight; the vertex weight is 1 - n*e).
void loopSmoothWeights(int n, double& vertexWeight, double& edgeWeight);

}  // namespace lisse::subdiv::rules
