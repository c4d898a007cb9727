// Level -> level refinement. Every child component is written by exactly one parallel task
// (per parent corner, edge or vertex), so the result does not depend on the thread count.
//
// Catmull-Clark child face of parent corner c (vertex v_j of face f, leading edge e_j, trailing
// edge e_{j-1}) has four corners with the roles
//   V : v_j'  -> e_j'     (first half of the parent half-edge c)
//   EN: e_j'  -> f'       (interior edge of face child edge c)
//   F : f'    -> e_{j-1}' (interior edge of face child edge prev(c))
//   EP: e_{j-1}' -> v_j'  (second half of the parent half-edge prev(c))
// stored at positions (rot + role) & 3 with rot = j for quads and 0 otherwise (Vtr keeps a
// quad's children in the parent's orientation). Twins follow from the roles:
//   V(c) <-> EP(next(twin c)),  EN(c) <-> F(next c).
#include "subdiv/refine.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <stdexcept>

#include "subdiv/interpolate.hpp"
#include "subdiv/rules.hpp"
#include "parallel.hpp"

namespace lisse::subdiv {
namespace {

constexpr int kV = 0, kEN = 1, kF = 2, kEP = 3;
constexpr int64_t kGrain = 2048;  // topology loops: more work per block

// Parent face size N: 4 or 3 for uniform levels, 0 for mixed ones (known at compile time so the
// corner arithmetic of the hot levels is shifts and masks).
template <int N>
struct Faces {
  const Level& L;
  int32_t next(int32_t c) const {
    if (N == 4) return (c & ~3) | ((c + 1) & 3);
    return L.next(c);
  }
  int32_t prev(int32_t c) const {
    if (N == 4) return (c & ~3) | ((c + 3) & 3);
    return L.prev(c);
  }
  int32_t face(int32_t c) const { return N == 4 ? c >> 2 : L.faceOf(c); }
  // Rotation of the child face of corner c.
  int32_t rot(int32_t c) const {
    if (N == 4) return c & 3;
    if (N == 3) return 0;
    const int32_t f = L.cornerFace[c];
    return L.faceOffsets[f + 1] - L.faceOffsets[f] == 4 ? c - L.faceOffsets[f] : 0;
  }
  int32_t pos(int32_t c, int role) const { return 4 * c + ((rot(c) + role) & 3); }
};

template <int N>
void quadTopology(const Level& P, Level& C, bool last) {
  const Faces<N> F{P};
  const int32_t nC = static_cast<int32_t>(P.numCorners());
  const int32_t fBase = P.numVertices, eBase = P.numVertices + P.numFaces;
  int32_t* cv = C.cornerVert.data();
  int32_t* ce = C.cornerEdge.data();
  int32_t* ct = C.cornerTwin.data();
  int32_t* ev = C.edgeVerts.data();
  int32_t* ec = C.edgeCorner.data();
  const int32_t* pcv = P.cornerVert.data();
  const int32_t* pce = P.cornerEdge.data();
  const int32_t* pct = P.cornerTwin.data();
  // Edge id (plain or 2*id + dir) as the level needs it.
  auto he = [last](int32_t id, int dir) { return last ? id : 2 * id + dir; };

  parallelFor<kGrain>(nC, [&](int32_t c) {
    const int32_t cp = F.prev(c);
    const int32_t f = F.face(c);
    const int32_t v = pcv[c];
    const int32_t e = pce[c] >> 1, dir = pce[c] & 1;
    const int32_t ep = pce[cp] >> 1, dirp = pce[cp] & 1;
    const int32_t r = F.rot(c), base = 4 * c;
    const int32_t pV = base + ((r + kV) & 3), pEN = base + ((r + kEN) & 3),
                  pF = base + ((r + kF) & 3), pEP = base + ((r + kEP) & 3);
    cv[pV] = v;
    cv[pEN] = eBase + e;
    cv[pF] = fBase + f;
    cv[pEP] = eBase + ep;
    // Child edges: [e', v'] for the halves of parent edges, [f', e'] for face interiors; the
    // corner's direction bit says whether it leaves the edge's second vertex.
    ce[pV] = he(nC + 2 * e + dir, 1);
    ce[pEN] = he(c, 1);
    ce[pF] = he(cp, 0);
    ce[pEP] = he(nC + 2 * ep + (1 - dirp), 0);
    ev[2 * c] = fBase + f;
    ev[2 * c + 1] = eBase + e;
    if (last) return;
    const int32_t t = pct[c], tp = pct[cp];
    ct[pV] = t < 0 ? -1 : F.pos(F.next(t), kEP);
    ct[pEP] = tp < 0 ? -1 : F.pos(tp, kV);
    ct[pEN] = F.pos(F.next(c), kF);
    ct[pF] = F.pos(cp, kEN);
    ec[c] = pEN;
  });
  parallelFor<kGrain>(P.numEdges, [&](int32_t e) {
    const int32_t id0 = nC + 2 * e;
    ev[2 * id0] = eBase + e;
    ev[2 * id0 + 1] = P.edgeVerts[2 * e];
    ev[2 * id0 + 2] = eBase + e;
    ev[2 * id0 + 3] = P.edgeVerts[2 * e + 1];
    if (last) return;
    const int32_t c = P.edgeCorner[e];
    const int32_t dir = pce[c] & 1;
    const int32_t first = F.pos(c, kV), second = F.pos(F.next(c), kEP);
    ec[id0 + dir] = first;
    ec[id0 + 1 - dir] = second;
    C.vertCorner[eBase + e] = second;  // on a boundary this is where the walk must start
  });
  if (last) return;
  parallelFor<kGrain>(P.numFaces, [&](int32_t f) {
    C.vertCorner[fBase + f] = F.pos(P.faceBegin(f), kF);
  });
  parallelFor<kGrain>(P.numVertices, [&](int32_t v) {
    const int32_t s = P.vertCorner[v];
    C.vertCorner[v] = s < 0 ? -1 : F.pos(s, kV);
  });
}

// Loop: triangle f with corners c_k = 3f + k (vertex v_k, edge e_k from v_k to v_{k+1}) has
// children T_k = 4f + k (k < 3) with v_k' at position k, e_k' at k+1, e_{k-1}' at k+2, and the
// middle T_3 = [e_1', e_2', e_0']. Face child edge 3f + j joins e_j' -> e_{j-1}'.
void triTopology(const Level& P, Level& C, bool last) {
  const int32_t nF = P.numFaces;
  const int32_t nFE = 3 * nF;  // child edges from faces
  const int32_t eBase = P.numVertices;
  auto he = [last](int32_t id, int dir) { return last ? id : 2 * id + dir; };
  // Child corner holding the first / second half of parent corner c (face g, local m).
  auto firstHalf = [](int32_t c) { const int32_t g = c / 3, m = c % 3; return 12 * g + 4 * m; };
  auto secondHalf = [](int32_t c) {
    const int32_t g = c / 3, m = c % 3;
    return 12 * g + 3 * ((m + 1) % 3) + m;
  };
  parallelFor<kGrain>(nF, [&](int32_t f) {
    int32_t v[3], e[3], d[3], t[3];
    for (int k = 0; k < 3; ++k) {
      v[k] = P.cornerVert[3 * f + k];
      e[k] = P.cornerEdge[3 * f + k] >> 1;
      d[k] = P.cornerEdge[3 * f + k] & 1;
      if (!last) t[k] = P.cornerTwin[3 * f + k];
    }
    const int32_t base = 12 * f;
    for (int k = 0; k < 3; ++k) {
      const int km = (k + 2) % 3;
      const int32_t b = base + 3 * k;
      const int32_t pk = b + k, pk1 = b + (k + 1) % 3, pk2 = b + (k + 2) % 3;
      C.cornerVert[pk] = v[k];
      C.cornerVert[pk1] = eBase + e[k];
      C.cornerVert[pk2] = eBase + e[km];
      C.cornerEdge[pk] = he(nFE + 2 * e[k] + d[k], 1);
      C.cornerEdge[pk1] = he(3 * f + k, 0);
      C.cornerEdge[pk2] = he(nFE + 2 * e[km] + (1 - d[km]), 0);
      // Middle face, position p = k: e_{k+1}' -> e_{k+2}' along face edge 3f + (k+2)%3.
      C.cornerVert[base + 9 + k] = eBase + e[(k + 1) % 3];
      C.cornerEdge[base + 9 + k] = he(3 * f + (k + 2) % 3, 1);
      const int32_t fe = 3 * f + k;
      C.edgeVerts[2 * fe] = eBase + e[k];
      C.edgeVerts[2 * fe + 1] = eBase + e[km];
      if (last) continue;
      C.cornerTwin[pk] = t[k] < 0 ? -1 : secondHalf(t[k]);
      C.cornerTwin[pk2] = t[km] < 0 ? -1 : firstHalf(t[km]);
      C.cornerTwin[pk1] = base + 9 + (k + 1) % 3;
      C.cornerTwin[base + 9 + (k + 1) % 3] = pk1;
      C.edgeCorner[fe] = pk1;
    }
  });
  parallelFor<kGrain>(P.numEdges, [&](int32_t e) {
    const int32_t id0 = nFE + 2 * e;
    C.edgeVerts[2 * id0] = eBase + e;
    C.edgeVerts[2 * id0 + 1] = P.edgeVerts[2 * e];
    C.edgeVerts[2 * id0 + 2] = eBase + e;
    C.edgeVerts[2 * id0 + 3] = P.edgeVerts[2 * e + 1];
    if (last) return;
    const int32_t c = P.edgeCorner[e];
    const int32_t dir = P.cornerEdge[c] & 1;
    C.edgeCorner[id0 + dir] = firstHalf(c);
    C.edgeCorner[id0 + 1 - dir] = secondHalf(c);
    C.vertCorner[eBase + e] = secondHalf(c);
  });
  if (last) return;
  parallelFor<kGrain>(P.numVertices, [&](int32_t v) {
    const int32_t s = P.vertCorner[v];
    C.vertCorner[v] = s < 0 ? -1 : firstHalf(s);
  });
}

// Child corners of parent corner c in the Catmull-Clark split (role kV, kEN, kF, kEP; a quad's
// children keep its rotation) and in Loop's (first / second half of the corner's edge, and the
// corners of the middle face).
int32_t quadCorner(const Level& P, int32_t c, int role) {
  const int32_t f = P.faceOf(c);
  const int32_t rot = P.faceLength(f) == 4 ? c - P.faceBegin(f) : 0;
  return 4 * c + ((rot + role) & 3);
}
int32_t triFirstHalf(int32_t c) { return 12 * (c / 3) + 4 * (c % 3); }
int32_t triSecondHalf(int32_t c) { return 12 * (c / 3) + 3 * ((c % 3 + 1) % 3) + c % 3; }

// Non-manifold components of the child (Vtr's tags and order, quadRefinement.cpp /
// triRefinement.cpp populateVertex{Edges,Faces}From{ParentVertices,ParentEdges}): the child of a
// non-manifold vertex keeps the children of its edges and faces in order; the child of a
// non-manifold edge is non-manifold, with edges [one half, the first face's interior edge(s),
// the other half, the other faces' interior edges] and faces two (Loop: three) per parent
// face; both halves of a non-manifold edge are non-manifold. Serial: these are few.
void nonManifoldChildren(const Level& P, Level& C, Scheme scheme) {
  const bool loop = scheme == Scheme::Loop;
  const int32_t firstEdgeChild = loop ? 3 * P.numFaces : static_cast<int32_t>(P.numCorners());
  const int32_t eBase = firstChildOfEdges(P, scheme);
  C.nonManifoldVerts.clear();
  C.nonManifoldOffsets.assign(1, 0);
  C.nonManifoldCornerOffsets.assign(1, 0);
  C.nonManifoldEdges.clear();
  C.nonManifoldCorners.clear();
  auto close = [&C](int32_t v) {
    C.nonManifoldVerts.push_back(v);
    C.nonManifoldOffsets.push_back(static_cast<int32_t>(C.nonManifoldEdges.size()));
    C.nonManifoldCornerOffsets.push_back(static_cast<int32_t>(C.nonManifoldCorners.size()));
  };
  for (size_t k = 0; k < P.nonManifoldVerts.size(); ++k) {
    const int32_t v = P.nonManifoldVerts[k];
    for (int32_t i = P.nonManifoldOffsets[k]; i < P.nonManifoldOffsets[k + 1]; ++i) {
      const int32_t e = P.nonManifoldEdges[i];
      // A degenerate edge (v, v) is listed twice: its first and second child.
      const bool second = P.edgeVerts[2 * e] != v ||
                          (P.edgeVerts[2 * e + 1] == v && i > P.nonManifoldOffsets[k] &&
                           P.nonManifoldEdges[i - 1] == e);
      C.nonManifoldEdges.push_back(firstEdgeChild + 2 * e + (second ? 1 : 0));
    }
    for (int32_t i = P.nonManifoldCornerOffsets[k]; i < P.nonManifoldCornerOffsets[k + 1]; ++i) {
      const int32_t c = P.nonManifoldCorners[i];
      C.nonManifoldCorners.push_back(loop ? triFirstHalf(c) : quadCorner(P, c, kV));
    }
    C.vertCorner[v] = -1;
    close(v);
  }
  C.nonManifoldEdgeList.clear();
  C.nonManifoldEdgeCornerOffsets.assign(1, 0);
  C.nonManifoldEdgeCorners.clear();
  for (size_t k = 0; k < P.nonManifoldEdgeList.size(); ++k) {
    const int32_t e = P.nonManifoldEdgeList[k];
    const int32_t b = P.nonManifoldEdgeCornerOffsets[k], n = P.nonManifoldEdgeCornerOffsets[k + 1];
    const int32_t dir0 = P.dirOf(P.nonManifoldEdgeCorners[b]);
    const bool degenerate = P.edgeVerts[2 * e] == P.edgeVerts[2 * e + 1];
    // Vtr: the first half is the one at the edge's second vertex when the first face runs the
    // edge from its first vertex.
    const int32_t lead = degenerate ? 0 : 1 - dir0;
    C.nonManifoldEdges.push_back(firstEdgeChild + 2 * e + lead);
    for (int32_t i = b; i < n; ++i) {
      const int32_t c = P.nonManifoldEdgeCorners[i];
      if (loop) {
        const int32_t f = c / 3, j = c % 3;
        C.nonManifoldEdges.push_back(3 * f + (j + 1) % 3);
        C.nonManifoldEdges.push_back(c);
        C.nonManifoldCorners.push_back(triSecondHalf(c));
        C.nonManifoldCorners.push_back(12 * f + 9 + (j + 2) % 3);
        C.nonManifoldCorners.push_back(12 * f + 3 * j + (j + 1) % 3);
      } else {
        C.nonManifoldEdges.push_back(c);
        C.nonManifoldCorners.push_back(quadCorner(P, P.next(c), kEP));
        C.nonManifoldCorners.push_back(quadCorner(P, c, kEN));
      }
      if (i == b) C.nonManifoldEdges.push_back(firstEdgeChild + 2 * e + 1 - lead);
    }
    C.vertCorner[eBase + e] = -1;
    close(eBase + e);
    // The halves: child edge 2e + k, one child face per parent face.
    for (int h = 0; h < 2; ++h) {
      C.nonManifoldEdgeList.push_back(firstEdgeChild + 2 * e + h);
      for (int32_t i = b; i < n; ++i) {
        const int32_t c = P.nonManifoldEdgeCorners[i];
        const bool first = P.dirOf(c) == h;
        C.nonManifoldEdgeCorners.push_back(loop ? (first ? triFirstHalf(c) : triSecondHalf(c))
                                                : (first ? quadCorner(P, c, kV)
                                                         : quadCorner(P, P.next(c), kEP)));
      }
      C.nonManifoldEdgeCornerOffsets.push_back(static_cast<int32_t>(C.nonManifoldEdgeCorners.size()));
    }
  }
}

// Fresh pages are zeroed and faulted in by the first write, which for a large last level costs
// more than computing it; sizing the arrays concurrently spreads that over the cores.
// The topology (and points, when given), and for a full level its working arrays.
void allocateTopology(Level& C, bool last, std::vector<double>* points, int width) {
  const size_t corners = static_cast<size_t>(C.faceSize) * static_cast<size_t>(C.numFaces);
  tbb::parallel_invoke(
      [&] { C.cornerVert.resize(corners); },
      [&] { C.cornerEdge.resize(corners); },
      [&] { C.edgeVerts.resize(2 * static_cast<size_t>(C.numEdges)); },
      [&] {
        if (!last) C.edgeSharpness.assign(C.numEdges, 0.0f);
      },
      [&] {
        if (!last) C.vertSharpness.assign(C.numVertices, 0.0f);
      },
      [&] {
        if (!last) C.cornerTwin.resize(corners);
      },
      [&] {
        if (points) points->resize(static_cast<size_t>(C.numVertices) * width);
        if (!last) C.edgeCorner.resize(C.numEdges);
      },
      [&] {
        if (!last) C.vertCorner.resize(C.numVertices);
      });
}

// A last level's remaining output arrays (face sizes and offsets, sharpness widened to double
// with the user's values put in), made after the topology so that the parent can be released
// before them.
void allocateOutput(Level& C) {
  tbb::parallel_invoke(
      [&] { C.outEdgeSharpness.assign(C.numEdges, 0.0); },
      [&] { C.outVertSharpness.assign(C.numVertices, 0.0); },
      [&] { C.outFaceSizes.assign(C.numFaces, C.faceSize); },
      [&] {
        C.outFaceOffsets.resize(static_cast<size_t>(C.numFaces) + 1);
        for (size_t i = 0; i < C.outFaceOffsets.size(); ++i)
          C.outFaceOffsets[i] = static_cast<int32_t>(i * C.faceSize);
      });
  for (const auto& [e, s] : C.userEdgeSharpness) C.outEdgeSharpness[e] = s;
  for (const auto& [v, s] : C.userVertSharpness) C.outVertSharpness[v] = s;
  C.userEdgeSharpness = {};
  C.userVertSharpness = {};
}

// The child's counts and face size, before any array is made.
Level childShell(const Level& P, Scheme scheme, bool last) {
  const LevelCounts pc{P.numVertices, P.numEdges, P.numFaces, P.numCorners()};
  const LevelCounts cc = childCounts(pc, scheme);
  if (cc.vertices > INT32_MAX || cc.edges > INT32_MAX || 2 * cc.edges > INT32_MAX ||
      cc.corners > INT32_MAX)
    throw std::invalid_argument("subdivide: the refined mesh would exceed 2^31 elements");
  Level C;
  C.numVertices = static_cast<int32_t>(cc.vertices);
  C.numEdges = static_cast<int32_t>(cc.edges);
  C.numFaces = static_cast<int32_t>(cc.faces);
  C.faceSize = scheme == Scheme::Loop ? 3 : 4;
  C.plainEdges = last;
  return C;
}

void childTopology(const Level& P, Level& C, Scheme scheme, bool last) {
  if (scheme == Scheme::Loop) {
    triTopology(P, C, last);
  } else if (P.faceSize == 4) {
    quadTopology<4>(P, C, last);
  } else if (P.faceSize == 3) {
    quadTopology<3>(P, C, last);
  } else {
    quadTopology<0>(P, C, last);
  }
}

// Holes: children of a hole are holes.
void childHoles(const Level& P, Level& C, Scheme scheme) {
  if (!P.hasHoles()) return;
  C.holes.resize(C.numFaces);
  const int per = scheme == Scheme::Loop ? 4 : 0;
  parallelFor<kGrain>(C.numFaces, [&](int32_t cf) {
    C.holes[cf] = P.holes[per ? cf / 4 : P.faceOf(cf)];
  });
}

// Sharpness: children of faces are smooth; the two children of a sharp edge decay (uniform)
// or follow Chaikin at their end vertex; child vertices of sharp vertices decay. Also the
// parentCrease flags interpolate() reads. A last level records only the user's values (derived
// ones are derived again), as (id, value) pairs for allocateOutput().
void childSharpness(const Level& P, Level& C, const Options& options, bool last) {
  const int32_t firstEdgeChild =
      options.scheme == Scheme::Loop ? 3 * P.numFaces : static_cast<int32_t>(P.numCorners());
  const bool chaikin = options.creaseMethod == CreaseMethod::Chaikin;
  C.parentCrease.assign(P.sharpEdges.size(), 0);
  std::vector<int32_t> ring;
  std::vector<float> ringSharpness;
  for (size_t i = 0; i < P.sharpEdges.size(); ++i) {
    const int32_t e = P.sharpEdges[i];
    const float s = P.edgeSharpness[e];
    int sharpChildren = 0;
    for (int k = 0; k < 2; ++k) {
      float child;
      if (!chaikin || rules::isInfinite(s)) {
        child = rules::decrement(s);
      } else {
        ring.clear();
        vertexEdges(P, P.edgeVerts[2 * e + k], ring);
        ringSharpness.resize(ring.size());
        for (size_t i = 0; i < ring.size(); ++i) ringSharpness[i] = P.edgeSharpness[ring[i]];
        child = rules::childEdgeSharpnessAtVertex(true, s, static_cast<int>(ring.size()),
                                                  ringSharpness.data());
      }
      const int32_t id = firstEdgeChild + 2 * e + k;
      if (last) {
        if (!P.sharpEdgeDerived[i]) C.userEdgeSharpness.emplace_back(id, child);
      } else {
        C.edgeSharpness[id] = child;
      }
      if (child > 0.0f) {
        ++sharpChildren;
        if (!last) {
          C.sharpEdges.push_back(id);
          C.sharpEdgeDerived.push_back(P.sharpEdgeDerived[i]);
        }
      }
    }
    C.parentCrease[i] = sharpChildren == 2;
  }
  for (size_t i = 0; i < P.sharpVerts.size(); ++i) {
    const int32_t v = P.sharpVerts[i];
    const float s = rules::decrement(P.vertSharpness[v]);
    if (last) {
      if (!P.sharpVertDerived[i]) C.userVertSharpness.emplace_back(v, s);
    } else {
      C.vertSharpness[v] = s;
      if (s > 0.0f) {
        C.sharpVerts.push_back(v);
        C.sharpVertDerived.push_back(P.sharpVertDerived[i]);
      }
    }
  }
}

// All but what the last level's topology still reads (corner vertices and edges, edge
// vertices, mixed faces' offsets) and its holes.
void releaseForLastTopology(Level& P) {
  P.cornerTwin = {}, P.edgeCorner = {}, P.vertCorner = {};
  P.nonManifoldVerts = {}, P.nonManifoldOffsets = {}, P.nonManifoldEdges = {};
  P.nonManifoldCornerOffsets = {}, P.nonManifoldCorners = {};
  P.nonManifoldEdgeList = {}, P.nonManifoldEdgeCornerOffsets = {}, P.nonManifoldEdgeCorners = {};
  P.edgeSharpness = {}, P.vertSharpness = {}, P.sharpEdges = {}, P.sharpVerts = {};
  P.sharpEdgeDerived = {}, P.sharpVertDerived = {}, P.holes = {}, P.parentCrease = {};
  P.vertRule = {}, P.specialVerts = {};
}

}  // namespace

LevelCounts childCounts(const LevelCounts& p, Scheme scheme) {
  LevelCounts c;
  if (scheme == Scheme::Loop) {
    c.vertices = p.vertices + p.edges;
    c.faces = 4 * p.faces;
    c.corners = 12 * p.faces;
    c.edges = 2 * p.edges + 3 * p.faces;
  } else {
    c.vertices = p.vertices + p.faces + p.edges;
    c.faces = p.corners;
    c.corners = 4 * p.corners;
    c.edges = 2 * p.edges + p.corners;
  }
  return c;
}

Level refineLevel(const Level& P, const Options& options, bool last,
                  std::vector<double>* points, int width) {
  const Scheme scheme = options.scheme;
  Level C = childShell(P, scheme, last);
  allocateTopology(C, last, points, width);
  childTopology(P, C, scheme, last);
  childHoles(P, C, scheme);
  // A last level has no use for the non-manifold lists (the output Mesh derives its own).
  if (!last && !P.nonManifoldVerts.empty()) nonManifoldChildren(P, C, scheme);
  childSharpness(P, C, options, last);
  if (last) allocateOutput(C);
  else tagRules(C);
  return C;
}

Refined refineLastReleasing(Level&& P, std::vector<double>&& points, const Options& options) {
  const Scheme scheme = options.scheme;
  Level C = childShell(P, scheme, true);
  childHoles(P, C, scheme);
  childSharpness(P, C, options, true);
  // The child's points and topology arrays sized together (concurrent first touch; beside the
  // whole parent they are still less than the output, whose sharpness, face sizes and offsets
  // come last). Points first: interpolate() is what reads the parent's whole topology.
  std::vector<double> next;
  allocateTopology(C, true, &next, 3);
  interpolate(P, C, options, points.data(), next.data(), 3);
  points = {};
  releaseForLastTopology(P);
  childTopology(P, C, scheme, true);
  P = Level{};
  allocateOutput(C);
  return {std::move(C), std::move(next)};
}

}  // namespace lisse::subdiv
