#pragma once
/// The limit surface of a subdivision cage: limit points (positions and tangents of the vertices
/// of a refined level), exact evaluation at (face, u, v) of base faces, and face-varying data,
/// each from our own kernels or, as the reference, through OpenSubdiv's Far and Bfr.
///
/// Parameterisation (Bfr's): quads on [0,1]^2 with corner k of the face at (0,0), (1,0), (1,1),
/// (0,1); triangles (Loop) on the unit triangle u, v >= 0, u + v <= 1; other n-gons (Catmull-Clark)
/// as n quad sub-faces, sub-face i on [c, c + 1/2] x [r, r + 1/2] with c = i % d, r = i / d,
/// d = ceil(sqrt(n)) (Bfr's QUAD_SUBFACES); sub-face i is the level-1 child face at corner i.
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/face_varying.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit {

/// Limit positions, (unnormalised) tangents and unit normals du x dv / |du x dv| (0 where the
/// tangents are parallel): each #N by 3. The normals are made in the unit frame (see Scale
/// below), so they are finite and unit where the tangents of a cage near 1e308 are not.
struct LimitPoints {
  std::vector<double> positions, du, dv, normals;
};

/// The limit of every vertex of the cage refined `level` times (vertex order of
/// subdiv::subdivide), by the limit masks of Sdc (Catmull-Clark, Loop; bilinear: the points).
/// Exact once every semi-sharp value has decayed at that level.
LimitPoints limitPoints(const Mesh& cage, const subdiv::Options& options, int level);
/// The same through Far: RefineUniform(level) + PrimvarRefinerReal<double>::Limit(P, T1, T2).
LimitPoints limitPointsOpenSubdiv(const Mesh& cage, const subdiv::Options& options, int level);

/// An allocator whose resize leaves doubles uninitialised (every evaluation output is written
/// once, so zero-filling the large buffers first would only cost time); Base allocates.
template <typename T, template <typename> class Base = std::allocator>
struct DefaultInitAllocator : Base<T> {
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U, Base>;
  };
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U, Base>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using Buffer = std::vector<double, DefaultInitAllocator<double>>;

/// Scale: every evaluation here (and tessellate, closestPoints) treats a cage whose largest
/// coordinate lies outside [2^-64, 2^64] in a frame scaled by a power of two and multiplies
/// positions and derivatives back: exact, so the results scale with the cage (squared lengths
/// and cross products no longer overflow or vanish in the denormals). Values that exceed
/// double's range after that (a tangent of a cage near 1e308) come back infinite.
/// Evaluation results: #N by 3 each; derivatives present as asked (else empty), and with the
/// first derivatives the unit normals (as LimitPoints', finite for such a cage too).
struct Evaluation {
  Buffer positions, du, dv, duu, duv, dvv, normals;
};

/// Our own exact evaluation. Catmull-Clark: regular bicubic B-spline patches (with boundary /
/// infinitely sharp crease / corner phantom points); Loop: regular quartic box-spline
/// triangles (interior, 12 points). Elsewhere the face's one-ring is refined locally with our
/// kernel until the point lies in a regular sub-patch (at most maxDepth levels; points within
/// 2^-maxDepth of an irregular vertex take the (bi)linear blend of the limit points of their
/// sub-face). Face-varying data: evaluateFaceVarying.
/// faces: #N; uv: #N by 2; derivatives 0, 1 or 2. Throws std::invalid_argument for a face out of
/// range, a hole, or (u,v) outside the face's domain.
Evaluation evaluate(const Mesh& cage, const subdiv::Options& options, const int32_t* faces,
                    const double* uv, int64_t n, int derivatives, int maxDepth = 30);
/// The same through Bfr::RefinerSurfaceFactory / Surface<double> (approximation levels given).
/// Bfr's cost per face grows as k^2 with k the faces at the face's busiest vertex (its manifold
/// fan there), so a request is refused with lisse::TopologyError (naming the vertex and k) when
/// a face asked has k > 1000, or when the sum over the distinct faces asked of k^2 (/ 30 for a
/// quad whose other corners are regular) exceeds 5e7 (seconds); our evaluate() is linear
/// in the valence. evaluateFaceVaryingOpenSubdiv has the same bound.
Evaluation evaluateOpenSubdiv(const Mesh& cage, const subdiv::Options& options,
                              const int32_t* faces, const double* uv, int64_t n, int derivatives,
                              int approxSmooth = 10, int approxSharp = 10);

/// Checks (face, u, v) requests; throws std::invalid_argument naming the first bad one.
void checkLocations(const Mesh& cage, const subdiv::Options& options, const int32_t* faces,
                    const double* uv, int64_t n);

/// Face-varying data refined `level` times (ours: subdiv::refineFaceVarying).
using subdiv::FaceVaryingLevel;
/// Through Far: PrimvarRefinerReal<double>::InterpolateFaceVarying with options.fvarLinear.
/// values: #T by width; indices: one per base corner.
FaceVaryingLevel refineFaceVaryingOpenSubdiv(const Mesh& cage, const subdiv::Options& options,
                                             int level, const std::vector<double>& values,
                                             int width, const std::vector<int32_t>& indices);
/// Face-varying limit at (face, u, v) by our kernel: subdiv::faceVaryingCage (mode =
/// options.fvarLinear) evaluated as a surface, three columns at a time: #N by width. Checks the
/// locations against the mesh (its holes, boundary "none"'s implicit holes) as evaluate() does.
std::vector<double> evaluateFaceVarying(const Mesh& cage, const subdiv::Options& options,
                                        const std::vector<double>& values, int width,
                                        const std::vector<int32_t>& indices, const int32_t* faces,
                                        const double* uv, int64_t n);
/// Face-varying limit at (face, u, v) through Bfr's InitFaceVaryingSurface: #N by width.
std::vector<double> evaluateFaceVaryingOpenSubdiv(const Mesh& cage, const subdiv::Options& options,
                                                  const std::vector<double>& values, int width,
                                                  const std::vector<int32_t>& indices,
                                                  const int32_t* faces, const double* uv,
                                                  int64_t n, int approxSmooth = 10,
                                                  int approxSharp = 10);

}  // namespace lisse::limit
