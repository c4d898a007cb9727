// Closest points on the limit surface: candidates from a tessellation (held in a BVH), then
// Newton's method on the squared distance inside each candidate cell's (sub-)face domain.
#include "lisse/limit/closest_point.hpp"

#include <glm/glm.hpp>
#include <tbb/parallel_for.h>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "closest_point_crowded.hpp"
#include "domain_crossing.hpp"
#include "patch_bounds.hpp"
#include "masks.hpp"
#include "regular_patches.hpp"
#include "triangle_bvh.hpp"
#include "unit_frame.hpp"

namespace lisse::limit {
namespace {

using glm::dvec2;
using glm::dvec3;

template <class Rows>
dvec3 row3(const Rows& b, size_t i) { return {b[3 * i], b[3 * i + 1], b[3 * i + 2]}; }

void checkSettings(const ClosestPointOptions& s) {
  if (s.rate < 1 || s.rate > 256)
    throw std::invalid_argument("rate: expected 1..256, got " + std::to_string(s.rate));
  if (s.iterations < 0 || s.iterations > 1000)
    throw std::invalid_argument("iterations: expected 0..1000, got " + std::to_string(s.iterations));
  if (s.candidates < 1 || s.candidates > 64)
    throw std::invalid_argument("candidates: expected 1..64, got " + std::to_string(s.candidates));
}

// One Newton run: a query, its (sub-)face domain box and the current (u, v).
struct Run {
  int32_t query, face;
  dvec2 uv, lo, hi;
  bool done = false;
  // A corner of the domain at a vertex of high valence, where Newton works in polar
  // coordinates about it: uv = pole + axes * rho (cos theta, sin theta). (Near such a vertex the
  // limit is about rho^a (cos, sin)(2 pi theta / (valence pi / 2)): the valley of the distance
  // is a circle about the pole in (u, v), along which (u, v) Newton crawled, 1e-3 short after 20
  // iterations at valence 1,000; in (rho, theta) it is straight.)
  bool polar = false;
  dvec2 pole{0.0}, axes{1.0};
  // The pole's valence is at least kMinSearchedValence: such runs get more Newton steps (and up
  // to kMaxSearchedValence, their queries more candidates).
  bool searched = false;
  // The pole's valence is above kMaxSearchedValence (the pole scan's vertices).
  bool crowded = false;
  // The run started 1e-6 off this corner of its domain (startAt); the corner is its answer
  // if it is nearer than where the run ends (Newton creeps into a corner minimum).
  bool offCorner = false;
  dvec2 corner{0.0};
};

// Valence from which Newton runs in polar coordinates about a domain corner.
constexpr int32_t kPolarValence = 8;
// Beside a vertex of high valence the sectors are slivers: the answer's cell may rank below
// the nearest K (an open fan of 600 quads: 38 of 300 queries 0.01 off the limit ended in a
// neighbouring sector's local minimum, 2e-4 farther), and the distance's valley is almost flat
// across them (Loop: Newton took up to 200 steps there; 224 of those 300 were short after 20).
// From kMinSearchedValence up to kMaxSearchedValence a query near the pole takes kSearchFactor
// times the candidates, and its runs up to kStepFactor times the steps (within twice the
// evaluations of the plain budget). Below, the sectors are wide enough for the plain search
// (and the extra runs cost: 2,000 queries beside loop_xord_interior's vertices of valence 8
// to 12 took 6.6 s CPU instead of 0.5 s); beyond (an open fan of 6,000) the limit ripples from
// sector to sector and holds local minima a few candidates more do not escape: the pole scan
// below adds runs there instead (its answers are not certified; the Python layer warns), and
// the runs keep the longer steps (with a larger budget, see descend).
constexpr int32_t kMinSearchedValence = 64, kMaxSearchedValence = kMaxCertifiedValence;
constexpr int kSearchFactor = 4, kStepFactor = 40;

// uv clamped into the run's domain: its box, and for Loop the triangle u + v <= 1.
dvec2 intoDomain(dvec2 uv, const Run& run, bool loop) {
  uv = glm::clamp(uv, run.lo, run.hi);
  if (loop && uv.x + uv.y > 1.0) {
    uv /= uv.x + uv.y;
    uv.y = std::min(uv.y, std::nextafter(1.0 - uv.x, 0.0));
  }
  return uv;
}

// The sides of the run's domain its point is on while f falls outward (gradient g): the sides
// Newton holds, and those a finished run crosses into the neighbouring domain.
int heldSides(const Run& run, dvec2 g, bool loop, detail::Side sides[3]) {
  using detail::Side;
  int held = 0;
  const dvec2& uv = run.uv;
  if (uv.x <= run.lo.x && g.x > 0) sides[held++] = Side::UMin;
  else if (uv.x >= run.hi.x && g.x < 0) sides[held++] = Side::UMax;
  if (uv.y <= run.lo.y && g.y > 0) sides[held++] = Side::VMin;
  else if (uv.y >= run.hi.y && g.y < 0) sides[held++] = Side::VMax;
  if (loop && uv.x + uv.y >= 1 - 1e-15 && g.x + g.y < 0) sides[held++] = Side::Hypotenuse;
  return held;
}

// The sides of the run's domain that uv is on, whichever way f falls.
int touchedSides(const Run& run, dvec2 uv, bool loop, detail::Side sides[4]) {
  using detail::Side;
  int n = 0;
  if (uv.x <= run.lo.x) sides[n++] = Side::UMin;
  else if (uv.x >= run.hi.x) sides[n++] = Side::UMax;
  if (uv.y <= run.lo.y) sides[n++] = Side::VMin;
  else if (uv.y >= run.hi.y) sides[n++] = Side::VMax;
  if (loop && uv.x + uv.y >= 1 - 1e-15 && n < 2) sides[n++] = Side::Hypotenuse;
  return n;
}

// A run's start: uv in its domain, and off the domain's corners by 1e-6 of its size towards
// its centre. (At a corner that is an irregular cage vertex, a sharp corner say, the
// derivatives are one-sided limits that need not hold inside the domain: there they can point
// out of both sides at once, leaving Newton no free direction, while f falls inward.) Not at
// the pole of a polar run: from 1e-6 off the pole, rho grew too slowly (an open fan of 9: not
// converged in 20 iterations), and at the pole the (u, v) step leaves it.
void startAt(Run& run, dvec2 uv, bool loop) {
  run.uv = intoDomain(uv, run, loop);
  detail::Side sides[4];
  if (touchedSides(run, run.uv, loop, sides) < 2 || (run.polar && run.uv == run.pole)) return;
  const dvec2 centre = loop ? dvec2(1.0 / 3.0) : (run.lo + run.hi) / 2.0;
  run.offCorner = true, run.corner = run.uv;
  run.uv = intoDomain(run.uv + 2e-6 * (centre - run.uv), run, loop);
}

// The direction along a side.
dvec2 along(detail::Side side) {
  using detail::Side;
  if (side == Side::UMin || side == Side::UMax) return {0, 1};
  if (side == Side::VMin || side == Side::VMax) return {-1, 0};
  return {-1, 1};
}

// Rounds of crossings into a neighbouring domain, at most, per query, and Newton's steps in
// each (a crossing run starts where its predecessor stopped, beside the answer). Each round
// costs its steps' evaluation calls, and beside a vertex of thousands of faces a call costs
// the vertex's region whatever its number of points: an open fan of 6,000 quads took 3.3 s
// for 300 queries without crossings, 20.8 s with 8 rounds of 20 steps, 5.6 s with these.
constexpr int kCrossings = 2, kCrossingIterations = 8;

// Beyond kMaxSearchedValence the sectors at the vertex near a query (kScanSectors) are scanned
// as well: a polar grid of limit points in each one's domain about the vertex, kScanOctaves
// octaves of rho (kScanPerOctave rings of cells each, from the domain's far side in) by
// kScanAngles cells of theta, then a fan of cells to the pole. A query's cells are those nearer than its answer plus their ring's
// deviation from the limit (measured at each cell's centre, doubled, as eps below; the largest
// of the ring over all sectors); Newton runs from the nearest cell of each of the kScanRuns
// sectors nearest. This is no certificate: the deviations (1e-2 near the query's ring) exceed
// the gaps between the ripples' minima (1e-3): 279 to 300 of 300 queries had such cells in
// more than 32 sectors, and refining them all until they were not would take millions of
// evaluations (an estimate from their number). Measured on open fans of 6,000 faces, 300 queries 0.01 off the limit near the centre: from 22 to 279 answers up to
// 1.4e-3 farther than 0.01 (Loop: 9.6e-3) to 0 to 9 up to 9e-8 farther, for 1.2 to 3.1 times
// the CPU time (a sector's grid: 85 points and 63 cell centres, evaluated once a call; with
// 8 cells of theta instead of 2 the deviations were a fifth, for twice the time). With the
// larger step budget there (descend), none farther under Loop, 4 of 300 (3.3e-8) for quads.
constexpr int kScanOctaves = 10, kScanPerOctave = 2, kScanAngles = 3, kScanRuns = 6;
constexpr int kScanRings = kScanOctaves * kScanPerOctave;  // rings of quad cells; then the fan
// A query scans at most kScanSectors sectors, those of its nearest seed cells (see the scan's
// use in searchSeeds): the scan's cost follows the queries, not the valence.
constexpr size_t kScanSectors = 1024;
constexpr int64_t kScanChunk = int64_t(1) << 18;
constexpr int64_t kScanBytesPerSector = 24 << 10;

// The polar grids of sectors at crowded vertices (valence above kMaxSearchedValence), their
// limit points and cells (as triangles).
struct PoleScan {
  struct Sector {
    int32_t face;
    dvec2 lo, hi;  // its (sub-)face domain
  };
  std::vector<Sector> sectors;
  std::vector<dvec2> uv;             // the grid, sector by sector
  std::vector<double> points;        // its limit points, #uv by 3
  std::vector<int32_t> tri, triCell; // the cells' triangles (3 grid points each), their cell
  std::vector<int32_t> cellSector, cellRing;
  std::vector<double> ringEps;       // per ring of cells (the pole's fan last)
  double maxEps = 0;
};

// Limit points at (faces, uv), kScanChunk a call (the evaluator's memory grows with a call's
// points: 100 queries off an open fan of 20,000 quads peaked at 1.96 GB with the pole scan's 3e6
// in two calls, 1.81 GB so; 1.39 GB without the scan).
template <class EvaluateAt>
std::vector<double> positionsInChunks(EvaluateAt&& evaluateAt, const int32_t* faces,
                                      const double* uv, int64_t count) {
  std::vector<double> out(3 * count);
  for (int64_t at = 0; at < count; at += kScanChunk) {
    const int64_t m = std::min<int64_t>(kScanChunk, count - at);
    const Evaluation e = evaluateAt(faces + at, uv + 2 * at, m, 0);
    std::copy(e.positions.begin(), e.positions.end(), out.begin() + 3 * at);
  }
  return out;
}

// A sector: a face and its corner at a crowded vertex (an n-gon's sub-face of that corner).
using SectorKey = std::pair<int32_t, int32_t>;

template <class EvaluateAt>
PoleScan poleScan(const Mesh& cage, bool loop, const std::vector<SectorKey>& keys,
                  EvaluateAt&& evaluateAt) {
  PoleScan scan;
  std::vector<int32_t> gridFaces, cellFaces;
  std::vector<double> cellUv;
  const int nt = kScanAngles + 1, nr = kScanRings + 1;  // grid lines of theta, of rho
  // (about 21 KB a sector with the evaluations' own: 20,000 sectors of an open fan of quads
  // added 0.42 GB to the peak)
  const int64_t numSectors = static_cast<int64_t>(keys.size());
  core::checkMemory(core::saturatingMul(numSectors, kScanBytesPerSector),
                    "closest points: the polar scan of " + std::to_string(numSectors) +
                        " sectors at vertices of more than " +
                        std::to_string(kMaxSearchedValence) + " faces");
  auto ringS = [](double i) { return std::exp2(-i / kScanPerOctave); };  // rho / the far side's
  for (const SectorKey& key : keys) {
    const int32_t f = key.first;
    // the sector's domain, its pole and axes (as setPole's), its range of theta
    const detail::SectorFrame frame(cage, loop, f, key.second);
    const dvec2 lo = frame.lo, hi = frame.hi;
    // the point at fraction s of the way from the pole to the domain's side, angle th
    auto at = [&](double s, double th) { return frame.at(s, th, loop); };
    auto angle = [&](double j) { return frame.angle(j / kScanAngles); };
    const int32_t sector = static_cast<int32_t>(scan.sectors.size());
    scan.sectors.push_back({f, lo, hi});
    const int32_t first = static_cast<int32_t>(scan.uv.size());
    for (int i = 0; i < nr; ++i)
      for (int j = 0; j < nt; ++j) scan.uv.push_back(at(ringS(i), angle(j)));
    scan.uv.push_back(frame.pole);
    gridFaces.insert(gridFaces.end(), nr * nt + 1, f);
    auto cell = [&](int ring, dvec2 centre, std::initializer_list<int32_t> corners) {
      const int32_t id = static_cast<int32_t>(scan.cellRing.size());
      scan.cellRing.push_back(ring), scan.cellSector.push_back(sector);
      cellFaces.push_back(f), cellUv.push_back(centre.x), cellUv.push_back(centre.y);
      const int32_t* k = corners.begin();
      for (size_t t = 0; t + 2 < corners.size(); ++t)
        scan.tri.insert(scan.tri.end(), {k[0], k[t + 1], k[t + 2]}), scan.triCell.push_back(id);
    };
    auto g = [&](int i, int j) { return first + i * nt + j; };
    for (int i = 0; i < kScanRings; ++i)
      for (int j = 0; j < kScanAngles; ++j)
        cell(i, at(ringS(i + 0.5), angle(j + 0.5)), {g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)});
    for (int j = 0; j < kScanAngles; ++j)
      cell(kScanRings, at(ringS(kScanRings + 1), angle(j + 0.5)),
           {g(kScanRings, j), first + nr * nt, g(kScanRings, j + 1)});
  }
  if (scan.sectors.empty()) return scan;
  auto positions = [&](const std::vector<int32_t>& f, const std::vector<double>& uv) {
    return positionsInChunks(evaluateAt, f.data(), uv.data(), static_cast<int64_t>(f.size()));
  };
  const int64_t np = static_cast<int64_t>(scan.uv.size());
  std::vector<double> gridUv(2 * np);
  for (int64_t k = 0; k < np; ++k) gridUv[2 * k] = scan.uv[k].x, gridUv[2 * k + 1] = scan.uv[k].y;
  scan.points = positions(gridFaces, gridUv);
  const int64_t nc = static_cast<int64_t>(scan.cellRing.size());
  const std::vector<double> centres = positions(cellFaces, cellUv);
  // each cell's deviation: its centre's limit point against the mean of its corners' points
  // (a quad cell's second triangle adds its last corner)
  std::vector<dvec3> cornerSum(nc, dvec3(0.0));
  std::vector<int> cornerCount(nc, 0);
  for (size_t t = 0; t < scan.triCell.size(); ++t) {
    const int32_t id = scan.triCell[t];
    for (int k = (cornerCount[id] == 0 ? 0 : 2); k < 3; ++k)
      cornerSum[id] += row3(scan.points, scan.tri[3 * t + k]), ++cornerCount[id];
  }
  scan.ringEps.assign(kScanRings + 1, 0.0);
  for (int64_t id = 0; id < nc; ++id) {
    const double e = glm::length(row3(centres, id) - cornerSum[id] / double(cornerCount[id]));
    double& ring = scan.ringEps[scan.cellRing[id]];
    ring = std::max(ring, 2 * e);
  }
  scan.maxEps = *std::max_element(scan.ringEps.begin(), scan.ringEps.end());
  return scan;
}

}  // namespace

namespace {

// evaluate() at (faces, uv): ours on the base level (base), else the backend's.
auto evaluatorOn(const Mesh& cage, const subdiv::Options& options, Backend backend,
                 const EvaluationBase* base) {
  return [&cage, &options, backend, base](const int32_t* faces, const double* uv, int64_t count,
                                          int derivatives) {
    return base ? evaluate(*base, cage, options, faces, uv, count, derivatives)
                : evaluateWith(backend, cage, options, faces, uv, count, derivatives);
  };
}

// The search on the seed points of `pat` (a tessellation of the faces that may hold the
// answers): candidates, Newton, crossings. base: our evaluator's base level (null for another
// backend).
ClosestPoints searchSeeds(const Mesh& cage, const subdiv::Options& options, const double* points,
                          int64_t n, const ClosestPointOptions& settings,
                          const EvaluationBase* base, const TessellationPattern& pat) {
  const bool loop = options.scheme == subdiv::Scheme::Loop;
  const int64_t np = static_cast<int64_t>(pat.faces.size());
  const auto evaluateAt = evaluatorOn(cage, options, settings.backend, base);
  // (in chunks: one query beside an open fan of 30,000 Loop triangles peaked at 1.17 GB with
  // the seeds' points in one call)
  std::vector<double> pts = positionsInChunks(evaluateAt, pat.faces.data(), pat.uv.data(), np);
  const size_t npoly = pat.polySizes.size();
  std::vector<int64_t> polyStart(npoly + 1, 0), triStart(npoly + 1, 0);
  for (size_t p = 0; p < npoly; ++p) {
    polyStart[p + 1] = polyStart[p] + pat.polySizes[p];
    triStart[p + 1] = triStart[p] + pat.polySizes[p] - 2;
  }
  const int64_t nt = triStart[npoly];
  std::vector<int32_t> tri(3 * nt), triPoly(nt);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, npoly, 4096), [&](const auto& r) {
    for (size_t p = r.begin(); p < r.end(); ++p) {
      const int64_t c0 = polyStart[p];
      for (int64_t k = 0; k + 2 < pat.polySizes[p]; ++k) {
        const int64_t t = triStart[p] + k;
        const int64_t c[3] = {c0, c0 + k + 1, c0 + k + 2};
        for (int j = 0; j < 3; ++j) tri[3 * t + j] = pat.polyVertices[c[j]];
        triPoly[t] = static_cast<int32_t>(p);
      }
    }
  });

  // the uv of triangle t's corner j (held by its polygon: a copy per triangle took 92 MB of
  // an open fan of 30,000 Loop triangles' 1 GB)
  auto triUv = [&](int64_t t, int j) {
    const int32_t p = triPoly[t];
    const int64_t c = polyStart[p] + (j == 0 ? 0 : t - triStart[p] + j);
    return dvec2(pat.polyUv[2 * c], pat.polyUv[2 * c + 1]);
  };
  auto triCentre = [&](int64_t t) { return (triUv(t, 0) + triUv(t, 1) + triUv(t, 2)) / 3.0; };
  // eps: how far the tessellation strays from the limit, measured at each polygon's centre
  // (the centroid of its corners' uv against the centroid of its corners' points), doubled.
  double eps = 0;
  {
    // (the centres kScanChunk a call: see positionsInChunks)
    std::vector<int32_t> cf;
    std::vector<double> cuv;
    for (size_t p0 = 0; p0 < npoly; p0 += kScanChunk) {
      const size_t p1 = std::min<size_t>(npoly, p0 + kScanChunk);
      cf.resize(p1 - p0), cuv.resize(2 * (p1 - p0));
      for (size_t p = p0; p < p1; ++p) {
        dvec2 s(0.0);
        for (int64_t c = polyStart[p]; c < polyStart[p + 1]; ++c)
          s += dvec2(pat.polyUv[2 * c], pat.polyUv[2 * c + 1]);
        s /= static_cast<double>(pat.polySizes[p]);
        cf[p - p0] = pat.polyFaces[p], cuv[2 * (p - p0)] = s.x, cuv[2 * (p - p0) + 1] = s.y;
      }
      const Evaluation ce = evaluateAt(cf.data(), cuv.data(), static_cast<int64_t>(p1 - p0), 0);
      for (size_t p = p0; p < p1; ++p) {
        dvec3 m(0.0);
        for (int64_t c = polyStart[p]; c < polyStart[p + 1]; ++c)
          m += row3(pts, pat.polyVertices[c]);
        m /= static_cast<double>(pat.polySizes[p]);
        eps = std::max(eps, glm::length(row3(ce.positions, p - p0) - m));
      }
    }
    eps *= 2;
  }
  detail::TriangleBvh bvh(pts.data(), tri.data(), static_cast<int32_t>(nt));

  // Candidates: the nearest cells within (distance + 2 eps), at most settings.candidates each.
  // The pole of a run's domain: its corner at the vertex of highest valence, when that is at
  // least kPolarValence (an n-gon's sub-face i has its corner lo at vertex i; a quad's corners
  // (0,0), (1,0), (1,1), (0,1) and a Loop triangle's (0,0), (1,0), (0,1) are its vertices 0..)
  const auto& sizes = cage.faceSizes();
  const std::vector<int32_t> valence = cage.valences();
  const auto& offsets = cage.faceOffsets();
  const auto& faceVerts = cage.faceVertices();
  auto setPole = [&](Run& run) {
    const int32_t* fv = &faceVerts[offsets[run.face]];
    const int32_t size = sizes[run.face];
    int32_t best = 0;
    if (loop || size == 4) {
      static const dvec2 quad[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      static const dvec2 quadAxes[4] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
      for (int c = 0; c < (loop ? 3 : 4); ++c)
        if (valence[fv[c]] > best) best = valence[fv[c]], run.pole = quad[c], run.axes = quadAxes[c];
    } else {
      const int32_t i = detail::subFaceAt(size, run.lo);
      if (i >= 0 && i < size) best = valence[fv[i]], run.pole = run.lo, run.axes = dvec2(1.0);
    }
    run.polar = best >= kPolarValence;
    run.searched = best >= kMinSearchedValence;
    run.crowded = best > kMaxSearchedValence;
  };
  const bool anySearched = std::any_of(valence.begin(), valence.end(), [](int32_t k) {
    return k >= kMinSearchedValence && k <= kMaxSearchedValence;
  });
  const int K = settings.candidates, KPolar = anySearched ? std::min(64, kSearchFactor * K) : K;
  std::vector<int32_t> runCount(n, 0);
  std::vector<Run> runs(static_cast<size_t>(n) * KPolar);
  // Queries in Morton order of their position: each starts its nearest search bounded by the
  // triangle its predecessor found (a bound only prunes: the distances found are the same).
  std::vector<int64_t> byPlace(n);
  {
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (int64_t i = 0; i < n; ++i) {
      const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    const dvec3 ext = glm::max(hi - lo, dvec3(1e-300));
    std::vector<uint64_t> code(n);
    for (int64_t i = 0; i < n; ++i) {
      const dvec3 t = (dvec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]) - lo) / ext;
      uint64_t c = 0;
      const uint32_t x = static_cast<uint32_t>(t.x * 1023.0), y = static_cast<uint32_t>(t.y * 1023.0),
                     z = static_cast<uint32_t>(t.z * 1023.0);
      for (int b = 9; b >= 0; --b) c = (c << 3) | (((x >> b) & 1) << 2) | (((y >> b) & 1) << 1) | ((z >> b) & 1);
      code[i] = c;
      byPlace[i] = i;
    }
    std::sort(byPlace.begin(), byPlace.end(), [&](int64_t a, int64_t b) {
      return code[a] < code[b] || (code[a] == code[b] && a < b);
    });
  }
  core::Progress* progress = core::currentProgress();  // progress=: queries searched
  if (progress) progress->addTotal(n);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 256), [&](const auto& r) {
    core::pollInterrupt();
    if (progress) progress->advance(static_cast<int64_t>(r.size()));
    std::vector<std::pair<int32_t, double>> near;
    int32_t previous = -1;
    for (int64_t k = r.begin(); k < r.end(); ++k) {
      const int64_t i = byPlace[k];
      const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const double bound = previous >= 0 ? bvh.squaredTo(previous, q) : INFINITY;
      bvh.nearestAndWithin(q, 2 * eps, bound, near);
      // nearest first; ties by triangle number (a deterministic order)
      std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) {
        return a.second < b.second || (a.second == b.second && a.first < b.first);
      });
      if (!near.empty()) previous = near.front().first;

      // the K nearest cells; the runs from their seeds, a seed another run of this query
      // already starts from dropped (the cells around a nearest tessellation vertex, within one
      // face, all give that vertex)
      int cells = 0, count = 0, limit = K;
      int32_t lastPolys[64];
      Run* mine = &runs[static_cast<size_t>(i) * KPolar];
      for (const auto& [t, d2] : near) {
        if (cells == limit) break;
        const int32_t p = triPoly[t];
        if (std::find(lastPolys, lastPolys + cells, p) != lastPolys + cells) continue;
        lastPolys[cells++] = p;
        double wb, wc;
        detail::closestOnTriangle(q, bvh.corner(t, 0), bvh.corner(t, 1), bvh.corner(t, 2), wb, wc);
        Run run;
        run.query = static_cast<int32_t>(i);
        run.face = pat.polyFaces[p];
        run.uv = (1 - wb - wc) * triUv(t, 0) + wb * triUv(t, 1) + wc * triUv(t, 2);
        // the domain: a quad's [0,1]^2, an n-gon sub-face's tile, Loop's triangle (box [0,1]^2)
        if (loop || sizes[run.face] == 4) {
          run.lo = dvec2(0.0), run.hi = dvec2(1.0);
        } else {
          run.lo = glm::floor(triCentre(t)), run.hi = run.lo + 0.5;
        }
        setPole(run);
        if (cells == 1 && run.searched && !run.crowded) limit = KPolar;
        startAt(run, run.uv, loop);
        if (std::none_of(mine, mine + count, [&](const Run& o) {
              return o.face == run.face && o.lo == run.lo && glm::length(o.uv - run.uv) <= 1e-12;
            }))
          mine[count++] = run;
      }
      runCount[i] = count;
    }
  });
  // compact the runs (query order, nearest candidate first)
  {
    size_t w = 0;
    for (int64_t i = 0; i < n; ++i)
      for (int k = 0; k < runCount[i]; ++k) runs[w++] = runs[static_cast<size_t>(i) * KPolar + k];
    runs.resize(w);
  }

  // Damped Newton (Levenberg-Marquardt) on f = |S(u,v) - q|^2 / 2, every active run evaluated
  // together per iteration, each step projected into the run's domain and kept only when it
  // lowers f (so no run ends farther than it started): near a vertex of high valence the
  // sub-faces are slivers whose du and dv are almost parallel, and plain Newton steps, clipped to
  // the sliver, ran to the vertex (0.1 off at valence 4,000). The plain Newton step comes first;
  // a refused step raises the damping (0.5, then x4: from 1e-3 by x10, runs at valence 1,000
  // spent most of their 20 iterations refused), an accepted one lowers it (/4, to 0 below 1e-3).
  struct State {
    bool has = false;      // f, g, H below hold the last accepted point
    double f = 0, mu = 0;  // its value; the damping (relative to the Hessian's diagonal)
    dvec2 g{0.0};
    double huu = 0, huv = 0, hvv = 0;
    bool gaussNewton = false;  // huu, huv, hvv are the Gram matrix (the Hessian was not definite)
    double fuu = 0, fuv = 0, fvv = 0;  // the Hessian itself
    double gram[3] = {0, 0, 0};        // and the Gram matrix (du.du, du.dv, dv.dv)
    dvec2 trialUv{0.0};
    bool newton = false;  // trialUv is an undamped step of the full (positive definite) Hessian
  };
  std::vector<State> state(runs.size());
  // Newton in (rho, theta) about the run's pole (see Run): the gradient and Hessian through
  // the chain rule, or Gauss-Newton's in (rho, theta) where that Hessian is not definite (the
  // (u, v) Gram matrix's steps crawled along the circular valley, at valence 1,000 for more
  // than 50 iterations); false (nothing proposed) at the pole
  auto polarStep = [&](Run& run, State& st) {
    const dvec2 ab = run.axes * (run.uv - run.pole);
    const double rho = glm::length(ab);
    if (!(rho > 1e-12)) return false;
    const double c = ab.x / rho, sn = ab.y / rho, th = std::atan2(ab.y, ab.x);
    const double sx = run.axes.x, sy = run.axes.y;
    // J = d(u, v) / d(rho, theta)
    const double ju_r = sx * c, ju_t = -sx * rho * sn, jv_r = sy * sn, jv_t = sy * rho * c;
    const dvec2 g(ju_r * st.g.x + jv_r * st.g.y, ju_t * st.g.x + jv_t * st.g.y);
    auto quad = [](const double* m, double au, double av, double bu, double bv) {
      return au * (m[0] * bu + m[1] * bv) + av * (m[1] * bu + m[2] * bv);
    };
    const double hessian[3] = {st.fuu, st.fuv, st.fvv};
    double hrr = quad(hessian, ju_r, jv_r, ju_r, jv_r);
    double hrt = quad(hessian, ju_r, jv_r, ju_t, jv_t) + st.g.x * (-sx * sn) + st.g.y * (sy * c);
    double htt = quad(hessian, ju_t, jv_t, ju_t, jv_t) + st.g.x * (-sx * rho * c) +
                 st.g.y * (-sy * rho * sn);
    const bool gaussNewton = !(hrr > 0 && hrr * htt - hrt * hrt > 0);
    if (gaussNewton) {
      hrr = quad(st.gram, ju_r, jv_r, ju_r, jv_r);
      hrt = quad(st.gram, ju_r, jv_r, ju_t, jv_t);
      htt = quad(st.gram, ju_t, jv_t, ju_t, jv_t);
    }
    hrr *= 1 + st.mu, htt *= 1 + st.mu;
    const double det = hrr * htt - hrt * hrt;
    if (!(det > 0 && hrr > 0 && std::isfinite(det))) return false;
    // (rho shrinks at most fourfold a step: a step onto the pole left the polar chart)
    const double r2 = std::max(0.25 * rho, rho - (htt * g.x - hrt * g.y) / det);
    const double t2 = th - (hrr * g.y - hrt * g.x) / det;
    st.trialUv = intoDomain(run.pole + run.axes * (r2 * dvec2(std::cos(t2), std::sin(t2))), run, loop);
    st.newton = st.mu == 0 && !gaussNewton;
    return true;
  };
  auto propose = [&](Run& run, State& st) {
    // the step from the accepted point under the current damping: the full Hessian when it
    // is positive definite, else Gauss-Newton's (du, dv Gram matrix, never indefinite)
    const double huu = st.huu * (1 + st.mu), hvv = st.hvv * (1 + st.mu), huv = st.huv;
    // Sides of the domain the point is on while f falls outward are held (an active set):
    // the step is Newton's along the one side left free, none at a corner. (Clipping the 2D
    // step instead slid along the side a damped fraction at a time: 20 iterations.)
    detail::Side sides[3];
    const int held = heldSides(run, st.g, loop, sides);
    const dvec2& uv = run.uv;
    dvec2 step(0.0);
    st.newton = false;
    if (held == 0 && run.polar && polarStep(run, st)) return;
    if (held == 1) {
      const dvec2 t = along(sides[0]);
      const double tht = t.x * t.x * huu + 2 * t.x * t.y * huv + t.y * t.y * hvv;
      if (tht > 0 && std::isfinite(tht)) {
        step = t * (glm::dot(st.g, t) / tht);
        st.newton = st.mu == 0 && !st.gaussNewton;
      }
    } else if (held == 0) {
      const double det = huu * hvv - huv * huv;
      if (det > 0 && huu > 0 && std::isfinite(det)) {
        step = dvec2(hvv * st.g.x - huv * st.g.y, huu * st.g.y - huv * st.g.x) / det;
        st.newton = st.mu == 0 && !st.gaussNewton;
      } else if (huu + hvv > 0) {
        step = st.g / (huu + hvv);
      }
    }
    st.trialUv = intoDomain(uv - step, run, loop);
  };
  std::vector<int32_t> af;
  std::vector<double> auv;
  // Newton on runs [first, end), at most `iterations` steps
  auto descend = [&](size_t first, int iterations) {
    state.resize(runs.size());
    std::vector<size_t> active(runs.size() - first);
    for (size_t j = first; j < runs.size(); ++j) active[j - first] = j;
    const bool anyLonger = std::any_of(runs.begin() + first, runs.end(),
                                       [](const Run& r) { return r.searched; });
    const int longest = anyLonger ? kStepFactor * iterations : iterations;
    // the longer runs' extra steps evaluate at most as many points again as the first
    // `iterations` could (slow runs are few: most converge in a few steps); beside a crowded
    // vertex 7 times as many again (Loop there, 300 queries 0.01 off an open fan of 6,000 at uv
    // in [0, 0.02]^2 of random faces: with 2 times, 9 ended up to 9e-8 farther than 0.01 and
    // cosines to a tangent reached 3e-3, in 7.9 s CPU; 4 times: 5, 1e-8, 15 s; 8 times: none,
    // 1e-11, 26 s. Each step is an evaluation call, which costs the vertex's region)
    const bool anyCrowded = std::any_of(runs.begin() + first, runs.end(),
                                        [](const Run& r) { return r.crowded; });
    const int64_t budget = (anyCrowded ? 8 : 2) * static_cast<int64_t>(active.size()) * (iterations + 1);
    int64_t spent = 0;
    for (int it = 0; it <= longest && !active.empty(); ++it) {
      spent += static_cast<int64_t>(active.size());
      const bool overBudget = it >= iterations && spent >= budget;
      af.resize(active.size()), auv.resize(2 * active.size());
      for (size_t j = 0; j < active.size(); ++j) {
        const Run& run = runs[active[j]];
        const State& st = state[active[j]];
        const dvec2 at = st.has ? st.trialUv : run.uv;
        af[j] = run.face, auv[2 * j] = at.x, auv[2 * j + 1] = at.y;
      }
      const Evaluation ev = evaluateAt(af.data(), auv.data(), static_cast<int64_t>(af.size()), 2);
      tbb::parallel_for(tbb::blocked_range<size_t>(0, active.size(), 1024), [&](const auto& r) {
        core::pollInterrupt();
        for (size_t j = r.begin(); j < r.end(); ++j) {
          Run& run = runs[active[j]];
          State& st = state[active[j]];
          const bool last = it == (run.searched ? longest : iterations) || overBudget;
          const dvec3 q(points[3 * run.query], points[3 * run.query + 1], points[3 * run.query + 2]);
          const dvec3 e = row3(ev.positions, j) - q;
          const double f = 0.5 * glm::dot(e, e);
          // (a rise within f's rounding, near convergence, is no reason to refuse)
          const double noise = 1e-14 * (st.f + glm::dot(q, q));
          if (st.has && !(f <= st.f + noise)) {  // refused: more damping, the same accepted point
            st.mu = st.mu == 0 ? 0.5 : st.mu * 4;
            run.done = last || st.mu > 1e12;
            if (!run.done) propose(run, st);
            continue;
          }
          const dvec2 moved = st.has ? st.trialUv - run.uv : dvec2(1.0);
          if (st.has) run.uv = st.trialUv, st.mu = st.mu < 1e-3 ? 0 : st.mu * 0.25;
          const dvec3 du = row3(ev.du, j), dv = row3(ev.dv, j);
          st.has = true;
          st.f = f;
          st.g = dvec2(glm::dot(e, du), glm::dot(e, dv));
          const double guu = glm::dot(du, du), guv = glm::dot(du, dv), gvv = glm::dot(dv, dv);
          st.huu = guu + glm::dot(e, row3(ev.duu, j));
          st.huv = guv + glm::dot(e, row3(ev.duv, j));
          st.hvv = gvv + glm::dot(e, row3(ev.dvv, j));
          st.fuu = st.huu, st.fuv = st.huv, st.fvv = st.hvv;
          st.gram[0] = guu, st.gram[1] = guv, st.gram[2] = gvv;
          st.gaussNewton = !(st.huu > 0 && st.huu * st.hvv - st.huv * st.huv > 0);
          if (st.gaussNewton) st.huu = guu, st.huv = guv, st.hvv = gvv;
          run.done = last || glm::length(moved) <= 1e-15;
          if (!run.done) {
            propose(run, st);
            const double step = glm::length(st.trialUv - run.uv);
            run.done = step <= 1e-15;
            // an undamped Newton step this short is in the quadratic regime: taken, it leaves an
            // error of the order of its square (below rounding), so it is taken unevaluated (the
            // final evaluation below places the point) and the run ends
            if (!run.done && st.newton && step <= 1e-8) run.uv = st.trialUv, run.done = true;
          }
        }
      });
      active.erase(std::remove_if(active.begin(), active.end(), [&](size_t j) { return runs[j].done; }),
                   active.end());
    }

  };
  descend(0, settings.iterations);

  // Where each run ended: distance, point, and the gradient of f there (runs [first, end));
  // a run started off a corner ends at the corner when that is nearer.
  std::vector<double> reach, at;
  std::vector<dvec2> slope;
  auto settle = [&](size_t first) {
    std::vector<size_t> which;  // the evaluations' runs: every run's end, then the corners
    for (size_t j = first; j < runs.size(); ++j) which.push_back(j);
    for (size_t j = first; j < runs.size(); ++j)
      if (runs[j].offCorner) which.push_back(j);
    const size_t ends = runs.size() - first;
    af.resize(which.size()), auv.resize(2 * which.size());
    for (size_t w = 0; w < which.size(); ++w) {
      const Run& run = runs[which[w]];
      const dvec2 uv = w < ends ? run.uv : run.corner;
      af[w] = run.face, auv[2 * w] = uv.x, auv[2 * w + 1] = uv.y;
    }
    const Evaluation ev = evaluateAt(af.data(), auv.data(), static_cast<int64_t>(af.size()), 1);
    reach.resize(runs.size()), at.resize(3 * runs.size()), slope.resize(runs.size());
    for (size_t w = 0; w < which.size(); ++w) {
      const size_t j = which[w];
      Run& run = runs[j];
      const dvec3 q(points[3 * run.query], points[3 * run.query + 1], points[3 * run.query + 2]);
      const dvec3 p = row3(ev.positions, w), e = p - q;
      const double d = glm::length(e);
      if (w >= ends) {
        if (!(d < reach[j])) continue;
        run.uv = run.corner;
      }
      reach[j] = d;
      for (int k = 0; k < 3; ++k) at[3 * j + k] = p[k];
      slope[j] = dvec2(glm::dot(e, row3(ev.du, w)), glm::dot(e, row3(ev.dv, w)));
    }
  };
  settle(0);
  // The nearest run of each query (the first of equals).
  std::vector<size_t> nearest(n, SIZE_MAX);
  auto pickBest = [&](size_t first) {
    for (size_t j = first; j < runs.size(); ++j) {
      size_t& b = nearest[runs[j].query];
      if (b == SIZE_MAX || reach[j] < reach[b]) b = j;
    }
  };
  pickBest(0);

  // The pole scan (kScanOctaves): more runs for each query, from the nearest cells of the grids
  // at crowded vertices that may hold a limit point nearer than its answer.
  if (std::any_of(valence.begin(), valence.end(), [](int32_t k) { return k > kMaxSearchedValence; })) {
    // The sectors each query scans: those whose seed cells come within its answer plus the
    // seeds' deviation (eps), at most kScanSectors of them, nearest first (ties by sector); the
    // grids of their union only (scanning every sector of the seed faces cost the valence
    // whatever the queries: one query beside an open fan of 30,000 Loop triangles took 51 s
    // and 1.9 GB, 10 queries at a 30,000-gon of 3 repeated vertices 4.1 s and 1.26 GB).
    auto crowdedAt = [&](int32_t f, int32_t c) {
      return valence[faceVerts[offsets[f] + c]] > kMaxSearchedValence;
    };
    // (marked per face corner: a list per query took up to 8 KB a query)
    std::vector<std::atomic<uint8_t>> wanted(faceVerts.size());
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 16), [&](const auto& r) {
      core::pollInterrupt();
      std::vector<std::pair<int32_t, double>> near;
      std::vector<std::pair<double, SectorKey>> ranked;  // (seed distance, sector)
      for (int64_t i = r.begin(); i < r.end(); ++i) {
        const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
        const double found = nearest[i] == SIZE_MAX ? INFINITY : reach[nearest[i]];
        const double d0 = std::sqrt(bvh.nearestAndWithin(q, 0.0, INFINITY, near));
        bvh.nearestAndWithin(q, std::max(0.0, found + eps - d0), INFINITY, near);
        ranked.clear();
        for (const auto& [t, d2] : near) {
          const double dt = std::sqrt(d2);
          if (dt - eps > found) continue;
          const int32_t p = triPoly[t], f = pat.polyFaces[p];
          if (loop || sizes[f] == 4) {
            for (int32_t c = 0; c < (loop ? 3 : 4); ++c)
              if (crowdedAt(f, c)) ranked.push_back({dt, {f, c}});
          } else {
            const int32_t c = detail::subFaceAt(sizes[f], glm::floor(triCentre(t)));
            if (c >= 0 && c < sizes[f] && crowdedAt(f, c)) ranked.push_back({dt, {f, c}});
          }
        }
        // each sector at its nearest seed cell, then the nearest sectors
        std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
          return a.second < b.second || (a.second == b.second && a.first < b.first);
        });
        ranked.erase(std::unique(ranked.begin(), ranked.end(),
                                 [](const auto& a, const auto& b) { return a.second == b.second; }),
                     ranked.end());
        std::sort(ranked.begin(), ranked.end());
        const size_t keep = std::min<size_t>(ranked.size(), kScanSectors);
        for (size_t k = 0; k < keep; ++k) {
          const auto& [f, c] = ranked[k].second;
          wanted[offsets[f] + c].store(1, std::memory_order_relaxed);
        }
      }
    });
    std::vector<SectorKey> keys;  // (in order of face and corner)
    for (int32_t f = 0; f < static_cast<int32_t>(sizes.size()); ++f)
      for (int32_t c = 0; c < sizes[f]; ++c)
        if (wanted[offsets[f] + c].load(std::memory_order_relaxed)) keys.push_back({f, c});
    const PoleScan scan = poleScan(cage, loop, keys, evaluateAt);
    std::vector<std::vector<Run>> more(scan.sectors.empty() ? 0 : n);
    if (!scan.sectors.empty()) {
      const detail::TriangleBvh grid(scan.points.data(), scan.tri.data(),
                                     static_cast<int32_t>(scan.triCell.size()));
      tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 64), [&](const auto& r) {
        core::pollInterrupt();
        std::vector<std::pair<int32_t, double>> near;
        std::vector<std::pair<double, int32_t>> cells;  // (distance, triangle)
        std::vector<int32_t> taken;                     // sectors
        for (int64_t i = r.begin(); i < r.end(); ++i) {
          const dvec3 q(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
          const double found = nearest[i] == SIZE_MAX ? INFINITY : reach[nearest[i]];
          // the cells within the answer found (within 2 maxEps of the nearest cell at most)
          const double d0 = std::sqrt(grid.nearestAndWithin(q, 0.0, INFINITY, near));
          grid.nearestAndWithin(q, std::max(0.0, std::min(found, d0 + 2 * scan.maxEps) - d0), INFINITY, near);
          cells.clear(), taken.clear();
          for (const auto& [t, d2] : near) {
            const double dt = std::sqrt(d2);
            if (dt - scan.ringEps[scan.cellRing[scan.triCell[t]]] <= found) cells.push_back({dt, t});
          }
          std::sort(cells.begin(), cells.end());
          for (const auto& [dt, t] : cells) {
            const int32_t sector = scan.cellSector[scan.triCell[t]];
            if (std::find(taken.begin(), taken.end(), sector) != taken.end()) continue;
            if (static_cast<int>(taken.size()) == kScanRuns) break;
            taken.push_back(sector);
            double wb, wc;
            detail::closestOnTriangle(q, grid.corner(t, 0), grid.corner(t, 1), grid.corner(t, 2), wb, wc);
            const int32_t* k = &scan.tri[3 * t];
            Run run;
            run.query = static_cast<int32_t>(i);
            run.face = scan.sectors[sector].face;
            run.lo = scan.sectors[sector].lo, run.hi = scan.sectors[sector].hi;
            setPole(run);
            startAt(run, (1 - wb - wc) * scan.uv[k[0]] + wb * scan.uv[k[1]] + wc * scan.uv[k[2]], loop);
            more[i].push_back(run);
          }
        }
      });
    }
    const size_t first = runs.size();
    for (const auto& m : more) runs.insert(runs.end(), m.begin(), m.end());
    if (runs.size() > first) {
      descend(first, settings.iterations);
      settle(first);
      pickBest(first);
    }
  }

  // A query's nearest run that ends on a side of its domain, f falling outward, continues in
  // the domain across that side (the next sub-face of an n-gon, or the face across the cage
  // edge): the candidate cells need not hold the answer's (sub-)face when it lies just beyond
  // them, as near a vertex of high valence, whose sectors are slivers. Each crossing only goes
  // downhill; a query crosses at most kCrossings times.
  std::optional<detail::DomainCrossing> crossing;
  std::vector<uint8_t> skip;
  size_t from = 0;
  for (int round = 0; round < kCrossings; ++round) {
    const size_t first = runs.size();
    for (int64_t i = 0; i < n; ++i) {
      const size_t j = nearest[i];
      if (j == SIZE_MAX || j < from) continue;  // crossed, or checked before
      // the sides held; at a corner of the domain, both sides there (the answer may lie in
      // any face around a cage vertex, whatever f's slope says in this face's parameters)
      detail::Side sides[7];
      int count = heldSides(runs[j], slope[j], loop, sides);
      if (count == 0) continue;
      detail::Side touched[4];
      if (touchedSides(runs[j], runs[j].uv, loop, touched) == 2)
        for (int k = 0; k < 2; ++k)
          if (std::find(sides, sides + count, touched[k]) == sides + count) sides[count++] = touched[k];
      if (!crossing) skip = unevaluableFaces(cage, options), crossing.emplace(cage, loop, skip);
      const detail::DomainPoint here{runs[j].face, runs[j].lo, runs[j].hi, runs[j].uv};
      for (int k = 0; k < count; ++k) {
        detail::DomainPoint there;
        if (!crossing->cross(here, sides[k], there)) continue;
        Run run;
        run.query = static_cast<int32_t>(i);
        run.face = there.face, run.lo = there.lo, run.hi = there.hi;
        setPole(run);
        startAt(run, there.uv, loop);
        runs.push_back(run);
      }
    }
    if (runs.size() == first) break;
    descend(first, std::min(settings.iterations, kCrossingIterations));
    settle(first);
    pickBest(first);
    from = first;
  }

  ClosestPoints out;
  out.faces.resize(n), out.uv.resize(2 * n), out.positions.resize(3 * n), out.distances.resize(n);
  for (int64_t i = 0; i < n; ++i) {
    const size_t b = nearest[i];
    out.faces[i] = runs[b].face;
    out.uv[2 * i] = runs[b].uv.x, out.uv[2 * i + 1] = runs[b].uv.y;
    for (int k = 0; k < 3; ++k) out.positions[3 * i + k] = at[3 * b + k];
    out.distances[i] = reach[b];
  }
  return out;
}

// Seed points of the given faces, each face on its own (points on a shared edge repeated):
// quads rate x rate cells, an n-gon's sub-faces ceil(rate / 2)^2 each, Loop triangles rate^2.
TessellationPattern seedPattern(const Mesh& cage, bool loop, const std::vector<int32_t>& faces,
                                int rate) {
  TessellationPattern pat;
  const auto& sizes = cage.faceSizes();
  auto point = [&](int32_t f, double u, double v) {
    pat.faces.push_back(f), pat.uv.push_back(u), pat.uv.push_back(v);
    return static_cast<int32_t>(pat.faces.size() - 1);
  };
  auto poly = [&](int32_t f, std::initializer_list<int32_t> corners) {
    pat.polySizes.push_back(static_cast<int32_t>(corners.size()));
    pat.polyFaces.push_back(f);
    for (int32_t c : corners)
      pat.polyVertices.push_back(c), pat.polyUv.push_back(pat.uv[2 * c]), pat.polyUv.push_back(pat.uv[2 * c + 1]);
  };
  auto grid = [&](int32_t f, double u0, double v0, double w, int m) {
    const int32_t first = static_cast<int32_t>(pat.faces.size());
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= m; ++i) point(f, u0 + w * i / m, v0 + w * j / m);
    auto at = [&](int i, int j) { return first + i + (m + 1) * j; };
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) poly(f, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
  };
  for (int32_t f : faces) {
    if (loop) {
      const int32_t first = static_cast<int32_t>(pat.faces.size());
      std::vector<int32_t> row(rate + 2);  // row[j]: the index of point (0, j)
      for (int j = 0; j <= rate; ++j) {
        row[j] = static_cast<int32_t>(pat.faces.size()) - first;
        for (int i = 0; i + j <= rate; ++i)
          point(f, static_cast<double>(i) / rate, static_cast<double>(j) / rate);
      }
      auto at = [&](int i, int j) { return first + row[j] + i; };
      for (int j = 0; j < rate; ++j)
        for (int i = 0; i + j < rate; ++i) {
          poly(f, {at(i, j), at(i + 1, j), at(i, j + 1)});
          if (i + j + 2 <= rate) poly(f, {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    } else if (sizes[f] == 4) {
      grid(f, 0, 0, 1, rate);
    } else {
      for (int k = 0; k < sizes[f]; ++k) {
        const dvec2 lo = detail::tileOf(sizes[f], k);
        grid(f, lo.x, lo.y, 0.5, std::max(1, (rate + 1) / 2));
      }
    }
  }
  return pat;
}

// The queries of `which`, searched on the seeds of `faces` (everyFace: on the tessellation of
// the whole surface, `faces` unused); into out where nearer than found.
void searchSome(const Mesh& cage, const subdiv::Options& options, const double* points,
                const std::vector<int64_t>& which, const ClosestPointOptions& settings,
                const EvaluationBase* base, const std::vector<int32_t>& faces, ClosestPoints& out,
                bool everyFace = false) {
  std::vector<double> q(3 * which.size());
  for (size_t k = 0; k < which.size(); ++k)
    for (int c = 0; c < 3; ++c) q[3 * k + c] = points[3 * which[k] + c];
  const TessellationPattern pat =
      everyFace ? tessellationPattern(cage, options, nullptr, settings.rate)
                : seedPattern(cage, options.scheme == subdiv::Scheme::Loop, faces, settings.rate);
  const ClosestPoints r = searchSeeds(cage, options, q.data(), static_cast<int64_t>(which.size()),
                                      settings, base, pat);
  for (size_t k = 0; k < which.size(); ++k) {
    const int64_t i = which[k];
    if (!(r.distances[k] < out.distances[i])) continue;
    out.faces[i] = r.faces[k], out.distances[i] = r.distances[k];
    for (int c = 0; c < 2; ++c) out.uv[2 * i + c] = r.uv[2 * k + c];
    for (int c = 0; c < 3; ++c) out.positions[3 * i + c] = r.positions[3 * k + c];
  }
}

// Faces a query's search starts on (those of smallest lower bound), and the number of faces
// per query below which the search tessellates only the faces near the queries.
constexpr int64_t kFirstFaces = 4, kFacesPerQuery = 32;

// Queries in the search's frame stay below 2^kQueryExponent: their squares (and sums of three)
// far below double's largest, 2^1024.
constexpr int kQueryExponent = 500;

}  // namespace

namespace {
ClosestPoints closestPointsInFrame(const Mesh& cage, const subdiv::Options& options,
                                   const double* points, int64_t n,
                                   const ClosestPointOptions& settings);
}  // namespace

ClosestPoints closestPoints(const Mesh& cage, const subdiv::Options& options, const double* points,
                            int64_t n, const ClosestPointOptions& settings) {
  checkSettings(settings);
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(points[3 * i + k]))
        throw std::invalid_argument("points: row " + std::to_string(i) +
                                    " is not finite (NaN or infinite coordinate)");
  // Cage and queries far from unit size are searched scaled by a power of two (unit_frame.hpp:
  // the limit surface scales with its cage): a cube of side 1e100 queried at its centre crashed
  // (SIGSEGV: squared sizes beyond doubles in the search), one of side 1e-300 answered
  // distance 0 (squares below the denormals). The frame is the cage's, shifted further while
  // a query's square would overflow in it (the cage then shrinks, far from the denormals): so
  // queries up to 1e150 times the cage's largest coordinate are answered, wherever the cage
  // lies (an absolute bound of 1e150 refused a query beside a cage near 1e200).
  const double cageMax = core::largestMagnitude(cage.points().data(), cage.points().size());
  double queryMax = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double r = core::largestMagnitude(points + 3 * i, 3);
    if (cageMax > 0 && r / 1e150 > cageMax)  // (divided: 1e150 * cageMax may overflow)
      throw std::invalid_argument(
          "points: row " + std::to_string(i) +
          " lies beyond 1e150 times the cage's largest coordinate (its squared distance to the "
          "surface, in the cage's units, cannot be represented)");
    queryMax = std::max(queryMax, r);
  }
  int e = core::frameExponent(cageMax, core::kLimitWindow);
  if (queryMax > 0) e = std::max(e, std::ilogb(queryMax) - kQueryExponent);
  if (e != 0) {
    std::vector<double> q(points, points + 3 * n);
    core::scaleByPowerOfTwo(q, -e);
    ClosestPoints out = closestPointsInFrame(core::scaledMesh(cage, e), options, q.data(), n, settings);
    core::scaleByPowerOfTwo(out.positions, e);
    core::scaleByPowerOfTwo(out.distances, e);
    return out;
  }
  return closestPointsInFrame(cage, options, points, n, settings);
}

namespace {

ClosestPoints closestPointsInFrame(const Mesh& cage, const subdiv::Options& options,
                                   const double* points, int64_t n,
                                   const ClosestPointOptions& settings) {
  // our evaluate() on a base level built once (at each of Newton's iterations it was built
  // again: 30 ms a call beside a vertex of 6,000 faces)
  const EvaluationBasePtr base = settings.backend == Backend::Lisse
                                     ? prepareEvaluationBase(cage, options, true)
                                     : nullptr;
  auto onEveryFace = [&] {
    const TessellationPattern pat = tessellationPattern(cage, options, nullptr, settings.rate);
    return searchSeeds(cage, options, points, n, settings, base.get(), pat);
  };
  const std::vector<uint8_t> skip = unevaluableFaces(cage, options);
  const int64_t live = std::count(skip.begin(), skip.end(), 0);
  if (n == 0 || n * kFacesPerQuery >= live || !detail::PatchBounds::applies(cage, options))
    return onEveryFace();
  // Few queries on many faces: a face whose patch is surely farther from a query than a limit
  // point already found cannot hold its answer. Each query searches the faces in increasing
  // order of their lower bound, in rounds of doubling size (4, then 8 more, ...), until the
  // bound of the next face exceeds the distance it has found: its answer's face is then among
  // those searched (the bound is a lower one). (One round with every face within the distance
  // found by a first round took 2,000 faces for a query whose first four faces were loose
  // bounds of 0: hulls the query is inside.)
  // Faces at vertices of more than kMaxSearchedValence edges (crowded: their bound is the
  // vertex's whole fan, see closest_point_crowded.hpp) are not ranked by bound: each query
  // takes those of its nearest sectors there (CrowdedSearch) in its first round.
  const std::vector<int32_t> valence = cage.valences();
  const auto& sizes = cage.faceSizes();
  const auto& offsets = cage.faceOffsets();
  const auto& faceVerts = cage.faceVertices();
  std::vector<uint8_t> crowded(sizes.size(), 0), plain = skip;
  for (size_t f = 0; f < sizes.size(); ++f)
    for (int32_t c = 0; c < sizes[f] && !skip[f]; ++c)
      if (valence[faceVerts[offsets[f] + c]] > kMaxSearchedValence) crowded[f] = plain[f] = 1;
  const int64_t livePlain = std::count(plain.begin(), plain.end(), 0);
  const detail::PatchBounds bounds(cage, options, plain);
  // (most faces at vertices of high valence, where a face's bound is its sector's box, all of
  // the fan: rounds would reach half the surface before they end; 10 queries off an open fan
  // of 6,000 triangles took 6.3 s so, 3 s on every face)
  if (4 * static_cast<int64_t>(bounds.numBoxOnly()) > livePlain) return onEveryFace();
  std::vector<std::vector<int32_t>> crowdedFaces;
  if (livePlain < live) {
    const auto evaluateAt = evaluatorOn(cage, options, settings.backend, base.get());
    detail::CrowdedSearch search(cage, options.scheme == subdiv::Scheme::Loop, crowded, valence);
    crowdedFaces = search.faces(points, n, [&](const int32_t* f, const double* uv, int64_t m) {
      return positionsInChunks(evaluateAt, f, uv, m);
    });
  }
  auto query = [&](int64_t i) { return glm::dvec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]); };
  ClosestPoints out;
  out.faces.assign(n, -1), out.uv.assign(2 * n, 0.0), out.positions.assign(3 * n, 0.0);
  out.distances.assign(n, INFINITY);
  std::vector<int64_t> active(n);
  std::iota(active.begin(), active.end(), 0);
  std::vector<std::vector<int32_t>> fresh(n);
  int64_t tessellated = 0;
  for (int64_t searched = 0, k = kFirstFaces; !active.empty(); searched = k, k *= 2) {
    // each active query's faces of rank [searched, k) by bound; it stays active while the
    // last of them is within the distance it will have found
    std::vector<double> last(n, INFINITY);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, active.size(), 16), [&](const auto& r) {
      std::vector<int32_t> ranked;
      for (size_t a = r.begin(); a < r.end(); ++a) {
        const int64_t i = active[a];
        ranked.clear();
        bounds.nearest(query(i), static_cast<int>(std::min<int64_t>(k, livePlain)), ranked);
        std::reverse(ranked.begin(), ranked.end());  // (nearest gives the largest first)
        fresh[i].assign(ranked.begin() + std::min<int64_t>(searched, ranked.size()), ranked.end());
        if (searched == 0 && !crowdedFaces.empty())
          fresh[i].insert(fresh[i].end(), crowdedFaces[i].begin(), crowdedFaces[i].end());
        if (static_cast<int64_t>(ranked.size()) == k)
          last[i] = bounds.lowerBound(ranked.back(), query(i));
      }
    });
    std::vector<int32_t> faces;
    for (int64_t i : active) faces.insert(faces.end(), fresh[i].begin(), fresh[i].end());
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    if (faces.empty()) break;
    // (rounds that would have tessellated more than half of the surface in all: the rest of
    // the queries on every face, at most 1.5 times the cost of that alone. On the creased
    // torus of 65,536 faces, random queries in twice its box: 10 in 0.4 s CPU, 100 in 0.8 s,
    // 1,000 in 4.9 s; every face at rate 8 takes 10 s)
    tessellated += static_cast<int64_t>(faces.size());
    if (tessellated > live / 2) {
      searchSome(cage, options, points, active, settings, base.get(), {}, out, true);
      break;
    }
    searchSome(cage, options, points, active, settings, base.get(), faces, out);
    active.erase(std::remove_if(active.begin(), active.end(),
                                [&](int64_t i) { return !(last[i] <= out.distances[i]); }),
                 active.end());
  }
  // (a query left without an answer, none of its faces evaluable: every face; none known)
  std::vector<int64_t> unanswered;
  for (int64_t i = 0; i < n; ++i)
    if (!(out.distances[i] < INFINITY)) unanswered.push_back(i);
  if (!unanswered.empty()) searchSome(cage, options, points, unanswered, settings, base.get(), {}, out, true);
  return out;
}

}  // namespace

}  // namespace lisse::limit
