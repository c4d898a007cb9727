#pragma once
/// Closest points of the limit surface to query points.
#include <cstdint>
#include <vector>

#include "lisse/limit/tessellate.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit {

struct ClosestPointOptions {
  int rate = 8;         ///< tessellation rate of the initial guesses (1..256)
  int iterations = 20;  ///< Newton steps at most per candidate (0..1000)
  int candidates = 4;   ///< Newton runs at most per query (1..64)
  Backend backend = Backend::Lisse;
};

/// The nearest limit point to each query: faces #N, uv #N by 2, positions #N by 3, distances #N.
struct ClosestPoints {
  std::vector<int32_t> faces;
  std::vector<double> uv, positions, distances;
};

/// points: #N by 3, finite (a NaN or infinite coordinate is refused with std::invalid_argument
/// naming the row). The limit is tessellated at options.rate (as tessellate(); its deviation from
/// the limit, eps, is measured at the cells' centres) and held in a bounding-volume hierarchy;
/// every cell within (distance to the tessellation + 2 eps) of a query may hold the exact answer,
/// so Newton's method on the squared distance runs from the nearest point of each of the
/// (at most options.candidates) nearest such cells, inside that cell's (sub-)face domain; the
/// nearest result is kept (runs from the same seed are run once; a run does not start exactly
/// at a domain corner, where the derivatives of an irregular vertex are one-sided, but 1e-6 of
/// the domain inside, and ends at the corner if that is nearer; a polar run may start at its
/// pole). Sides of the domain the answer presses against are held (Newton along
/// the free side); in a domain with a corner at a vertex of valence >= 8, Newton works in
/// polar coordinates about that corner. A run ends when a step is below 1e-15 in (u, v), or
/// after an undamped Newton step below 1e-8 (quadratic convergence leaves an error of its
/// square). A query's nearest run that ends on a side with the distance falling outward (or at
/// a corner) continues in the domain across it: the next sub-face of the n-gon, or the face
/// across the cage edge (none at a boundary or non-manifold edge): two such rounds of at most
/// 8 Newton steps.
/// With few queries on many faces (fewer than one query per 32 evaluable faces, and no semi-
/// sharp edge under Chaikin's crease method, whose blend weights can be negative) only faces
/// that may hold an answer are tessellated, each on its own at options.rate: each face's limit
/// lies in the convex hull of the cage points it depends on (every mask is a convex
/// combination), so the distance to that hull bounds the distance to the face from below; a
/// query searches its faces in increasing order of that bound, in rounds of doubling size,
/// until the next face's bound exceeds the distance found (its answer's face is then among
/// them). Rounds that would tessellate more than half of the surface give way to the above on
/// every face for the queries left; so does the whole search when more than a quarter of the
/// faces not at a crowded vertex (below) have no better bound than their influence's box (more
/// than 48 points: faces at vertices of high valence, whose sector's hull is the whole fan).
/// The faces at crowded vertices (more than 1,024 edges) are not ranked by that bound: each
/// query's first round takes the faces of its nearest kCrowdedSectors (256) sectors there,
/// found by a best-first descent of a tree of the sectors (median splits by place; polar radius
/// caps and rings about the vertex) on bounds measured from sampled limit points (the distance
/// to the samples' polygon less twice their largest second difference), pruned by the nearest
/// sample found (closest_point_crowded.hpp). Neither bound nor cap is a certificate, as the
/// answers there are not (below). One query beside an open fan of 10,000 Loop triangles took
/// 4.9 s CPU and 479 MB on every face, 1.5 s and 289 MB so; at 30,000, 47 s and 945 MB, 42 s
/// and 364 MB: there Newton's evaluation calls, each about 0.1 s beside such a vertex
/// whatever its number of points, take most of it.
/// Beside a vertex of 64 to 1,024 edges a query takes 4 times the candidates (at most 64) and its
/// runs up to 40 times the Newton steps (within twice the evaluations of the plain budget):
/// there the answers are exact. Beyond 1,024 edges the limit ripples from sector to sector and
/// each ripple holds a local minimum of the distance: the sectors at such a vertex near each
/// query are also scanned (a polar grid of 148 limit points in the sector's domain about the
/// vertex, evaluated once per call for the union of the queries' sectors): a query's sectors
/// are those whose seed cells come within its answer plus the seeds' measured deviation, at
/// most 1,024 of them, nearest first (so the scan costs the queries, not the valence: one
/// query beside an open fan of 30,000 Loop triangles took 51 s and 1.9 GB when every sector
/// was scanned). Each query runs Newton from the nearest grid cells of its 6 nearest
/// sectors whose measured deviation leaves them nearer than its answer; runs there take up to
/// 40 times the steps within 8 times the plain budget's evaluations. Those answers are the
/// nearest found, not certified (the cells' deviation exceeds the gaps between the minima): on
/// fans of 6,000 faces (open and closed; Catmull-Clark triangles and quads, Loop), of 300
/// queries 0.01 off the limit near the centre, 0 to 4 ended up to 3.3e-8 farther than 0.01
/// (before: 22 to 279 of the open fans' up to 1.4e-3; Loop 9.6e-3), Catmull-Clark in 1.4 to 2.2
/// times the CPU time, Loop in 2.5 to 12 times (the most for queries nearest the vertex: 26 s).
/// The Python layer warns when an answer lies in a face at such a vertex; a C++ caller can test
/// the valences of its answer faces' corners against kMaxCertifiedValence the same way.
/// Beside vertices of high valence (at most 8 of them), the regions our evaluator refines there
/// are kept for all of Newton's evaluation calls (prepareEvaluationBase, keepSharedLevels).
/// Results do not depend on the thread count.
/// The valence up to which answers beside a vertex are exact (see closestPoints).
constexpr int32_t kMaxCertifiedValence = 1024;

ClosestPoints closestPoints(const Mesh& cage, const subdiv::Options& options, const double* points,
                            int64_t n, const ClosestPointOptions& settings = {});

}  // namespace lisse::limit
