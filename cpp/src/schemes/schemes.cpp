// lisse::schemes::subdivide: validation, the level loop (topology -> step -> points), sparse
// products for SubdivisionPlan, and the refined lisse::Mesh.
#include "lisse/schemes/schemes.hpp"

#include <cstdint>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "lisse/core/errors.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/mesh/manifold.hpp"
#include "topo.hpp"

namespace lisse::schemes {

using namespace detail;

Scheme schemeFromString(const std::string& word) {
  if (word == "doo-sabin") return Scheme::DooSabin;
  if (word == "sqrt3") return Scheme::Sqrt3;
  if (word == "four-eight") return Scheme::FourEight;
  if (word == "butterfly") return Scheme::Butterfly;
  if (word == "midpoint") return Scheme::Midpoint;
  if (word == "loop-warren") return Scheme::LoopWarren;
  throw std::invalid_argument("scheme: expected one of 'doo-sabin', 'sqrt3', 'four-eight', "
                              "'butterfly', 'midpoint', 'loop-warren', got '" + word + "'");
}

std::string toString(Scheme s) {
  switch (s) {
    case Scheme::DooSabin: return "doo-sabin";
    case Scheme::Sqrt3: return "sqrt3";
    case Scheme::FourEight: return "four-eight";
    case Scheme::Butterfly: return "butterfly";
    case Scheme::Midpoint: return "midpoint";
    case Scheme::LoopWarren: return "loop-warren";
  }
  return "?";
}

SparseMatrix multiply(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.cols != b.rows)
    throw std::invalid_argument("multiply: shapes (" + std::to_string(a.rows) + ", " +
                                std::to_string(a.cols) + ") and (" + std::to_string(b.rows) +
                                ", " + std::to_string(b.cols) + ") do not match");
  // Rows are built in a padded buffer (bound: the sum of the B rows a row of A picks), sorted
  // by column (stable: insertion sort, the rows are short) and merged; then compacted.
  return buildMatrix(
      a.rows, b.cols,
      [&](int32_t r) {
        int64_t n = 0;
        for (int64_t i = a.rowOffsets[r]; i < a.rowOffsets[r + 1]; ++i)
          n += b.rowOffsets[a.columns[i] + 1] - b.rowOffsets[a.columns[i]];
        return static_cast<int32_t>(n);
      },
      [&](int32_t r, int32_t* cols, double* ws) {
        int32_t n = 0;
        for (int64_t i = a.rowOffsets[r]; i < a.rowOffsets[r + 1]; ++i) {
          const int32_t k = a.columns[i];
          const double w = a.weights[i];
          for (int64_t j = b.rowOffsets[k]; j < b.rowOffsets[k + 1]; ++j) {
            // Insert keeping columns sorted; equal columns are summed in order of appearance.
            const int32_t c = b.columns[j];
            const double x = w * b.weights[j];
            int32_t p = n;
            while (p > 0 && cols[p - 1] > c) --p;
            if (p > 0 && cols[p - 1] == c) {
              ws[p - 1] += x;
              continue;
            }
            for (int32_t q = n; q > p; --q) cols[q] = cols[q - 1], ws[q] = ws[q - 1];
            cols[p] = c, ws[p] = x;
            ++n;
          }
        }
        return n;
      });
}

std::vector<double> apply(const SparseMatrix& s, const std::vector<double>& values, int width) {
  if (width < 1 || values.size() != static_cast<size_t>(s.cols) * width)
    throw std::invalid_argument("apply: expected " + std::to_string(s.cols) + " rows of " +
                                std::to_string(width) + " values");
  std::vector<double> out(static_cast<size_t>(s.rows) * width, 0.0);
  parallelFor(s.rows, [&](int64_t r) {
    double* o = out.data() + r * width;
    for (int64_t i = s.rowOffsets[r]; i < s.rowOffsets[r + 1]; ++i) {
      const double w = s.weights[i];
      const double* v = values.data() + static_cast<int64_t>(s.columns[i]) * width;
      for (int k = 0; k < width; ++k) o[k] += w * v[k];
    }
  });
  return out;
}

namespace {

constexpr double kInfinitelySharp = 10.0;

SparseMatrix identity(int32_t n) {
  SparseMatrix s;
  s.rows = s.cols = n;
  s.rowOffsets.resize(static_cast<size_t>(n) + 1);
  for (int32_t i = 0; i <= n; ++i) s.rowOffsets[i] = i;
  s.columns.resize(n);
  for (int32_t i = 0; i < n; ++i) s.columns[i] = i;
  s.weights.assign(n, 1.0);
  return s;
}

bool needsTriangles(Scheme s) {
  return s == Scheme::Sqrt3 || s == Scheme::Butterfly || s == Scheme::Midpoint ||
         s == Scheme::LoopWarren;
}

bool hasCreaseRule(Scheme s) { return s == Scheme::LoopWarren || s == Scheme::Butterfly; }

std::string edgeName(const Mesh& mesh, int32_t e) {
  return "edge " + std::to_string(e) + " (" + std::to_string(mesh.edgeVertices()[2 * e]) + "-" +
         std::to_string(mesh.edgeVertices()[2 * e + 1]) + ")";
}

// These schemes' rules are written for manifold meshes (two faces per interior edge, one fan
// per vertex): a non-manifold edge or a face visiting a vertex twice is refused by name (the
// vertices with several fans are named by the topology builder).
void requireManifoldEdges(const Mesh& mesh, const std::string& name) {
  const std::string advice = ": scheme '" + name +
                             "' needs a manifold mesh; use mesh.split_non_manifold() first, or "
                             "catmull-clark / loop / bilinear, which take any connectivity";
  const std::vector<int32_t> bad = nonManifoldEdges(mesh);
  if (!bad.empty()) {
    const int32_t e = bad[0];
    const auto& ev = mesh.edgeVertices();
    int32_t faces = 0, along = 0;
    for (size_t c = 0; c < mesh.faceEdges().size(); ++c)
      if (mesh.faceEdges()[c] == e) ++faces, along += mesh.faceVertices()[c] == ev[2 * e];
    const std::string why = ev[2 * e] == ev[2 * e + 1] ? "joins a vertex to itself"
                            : faces > 2 ? "is in " + std::to_string(faces) + " faces"
                            : faces == 2 && along != 1 ? "two faces run along it the same way"
                                                       : "a face runs along its vertices twice";
    throw TopologyError(edgeName(mesh, e) + " is non-manifold (" + why + ")" + advice);
  }
  const auto& off = mesh.faceOffsets();
  const auto& fv = mesh.faceVertices();
  std::vector<int32_t> lastFace(mesh.numVertices(), -1);
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      if (lastFace[fv[c]] == f)
        throw TopologyError("face " + std::to_string(f) + " visits vertex " +
                            std::to_string(fv[c]) + " twice" + advice);
      lastFace[fv[c]] = f;
    }
}

void validate(const Mesh& mesh, Scheme scheme, int levels) {
  const std::string name = toString(scheme);
  if (levels < 0 || levels > 15)
    throw std::invalid_argument("levels: expected 0..15, got " + std::to_string(levels));
  const auto& es = mesh.edgeSharpness();
  const auto& vs = mesh.vertexSharpness();
  if (hasCreaseRule(scheme)) {
    // Infinitely sharp creases and corners only: the scheme's boundary rules along them.
    for (int32_t e = 0; e < mesh.numEdges(); ++e)
      if (es[e] > 0 && es[e] < kInfinitelySharp)
        throw std::invalid_argument(
            "scheme '" + name + "' has a crease rule only for infinitely sharp edges (sharpness "
            ">= 10), but " + edgeName(mesh, e) + " has semi-sharp sharpness " +
            std::to_string(es[e]) +
            ": set it to 10 (a crease) or 0, or use catmull-clark / loop for semi-sharp creases");
    for (int32_t v = 0; v < mesh.numVertices(); ++v)
      if (vs[v] > 0 && vs[v] < kInfinitelySharp)
        throw std::invalid_argument(
            "scheme '" + name + "' has a corner rule only for infinitely sharp vertices "
            "(sharpness >= 10), but vertex " + std::to_string(v) + " has semi-sharp sharpness " +
            std::to_string(vs[v]) + ": set it to 10 (a corner) or 0, or use catmull-clark / loop");
  } else {
    for (int32_t e = 0; e < mesh.numEdges(); ++e)
      if (es[e] > 0)
        throw std::invalid_argument(
            "scheme '" + name + "' has no crease rule, but " + edgeName(mesh, e) +
            " has sharpness " + std::to_string(es[e]) +
            ": clear the sharpness (mesh.edge_sharpness = 0) or use catmull-clark / loop "
            "(or loop-warren / butterfly for infinitely sharp creases)");
    for (int32_t v = 0; v < mesh.numVertices(); ++v)
      if (vs[v] > 0)
        throw std::invalid_argument("scheme '" + name + "' has no corner rule, but vertex " +
                                    std::to_string(v) + " has sharpness " + std::to_string(vs[v]) +
                                    ": clear it or use catmull-clark / loop");
  }
  requireManifoldEdges(mesh, name);
  const auto& holes = mesh.holes();
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    if (holes[f])
      throw std::invalid_argument("scheme '" + name + "' does not support holes, but face " +
                                  std::to_string(f) + " is one");
  if (needsTriangles(scheme)) {
    const auto& sizes = mesh.faceSizes();
    for (int32_t f = 0; f < mesh.numFaces(); ++f)
      if (sizes[f] != 3)
        throw TopologyError("face " + std::to_string(f) + " has " + std::to_string(sizes[f]) +
                            " vertices: scheme '" + name + "' needs a triangle mesh");
  }
}

}  // namespace

SparseMatrix Result::total() const {
  if (levels.empty()) return identity(mesh.numVertices());
  SparseMatrix t = levels[0];
  for (size_t i = 1; i < levels.size(); ++i) t = multiply(levels[i], t);
  return t;
}

int64_t estimateBytes(const Mesh& mesh, Scheme scheme, int levels, bool matrices) {
  double corners = static_cast<double>(mesh.numCorners());
  for (int l = 0; l < levels; ++l) corners *= scheme == Scheme::Sqrt3 ? 3.0 : 4.0;
  if (scheme == Scheme::DooSabin && levels > 0) corners *= 1.5;  // E- and V-faces of level 1
  // Topology (~12 ints per corner), points and matrix rows (~10 entries of 12 bytes per vertex).
  double bytes = corners * 48 + (corners / 3) * (24 + 120) + mesh.numCorners() * 64.0;
  if (scheme == Scheme::DooSabin && matrices) {
    // An n-gon's rows hold n^2 entries (its dense mask), level after level (the face stays):
    // one 20,000-gon's plan asked 4.8 GB per level past this estimate.
    double dense = 0;
    for (const int32_t n : mesh.faceSizes()) dense += n > 10 ? double(n) * n : 0.0;
    bytes += dense * 12 * levels;
  }
  return bytes < 9e18 ? static_cast<int64_t>(bytes) : INT64_MAX;  // no overflow for absurd levels
}

Result subdivide(const Mesh& mesh, Scheme scheme, int levels, const SchemeOptions& options) {
  validate(mesh, scheme, levels);
  core::checkMemory(estimateBytes(mesh, scheme, levels, options.buildMatrices),
                    toString(scheme) + ": " + std::to_string(levels) + " levels of this mesh",
                    "; ask for fewer levels or raise the memory limit", options.maxBytes);
  Topo topo = buildTopo(mesh, true, /*ringExtras=*/scheme != Scheme::Sqrt3);
  if (hasCreaseRule(scheme) && mesh.hasSharpness()) {
    // Sharpness in our edge numbering (corner by corner: each writes its edge's value).
    const auto& es = mesh.edgeSharpness();
    const auto& fe = mesh.faceEdges();
    topo.esharp.assign(topo.numEdges(), 0.0);
    parallelFor(topo.numCorners(), [&](int64_t c) { topo.esharp[topo.cedge[c]] = es[fe[c]]; });
    topo.vsharp = mesh.vertexSharpness();
    bool any = false;
    for (const double x : topo.vsharp) any |= x > 0;
    if (!any) topo.vsharp.clear();
  }
  std::vector<double> points;  // the current level's (level 0 reads the mesh's own)
  Result result;
  int sqrt3Count = options.sqrt3FirstStep;
  for (int level = 0; level < levels; ++level) {
    StepIn in;
    in.points = level == 0 ? &mesh.points() : &points;
    in.matrix = options.buildMatrices;
    in.childRings = level + 1 < levels;
    StepOut step;
    switch (scheme) {
      case Scheme::DooSabin: step = dooSabinStep(topo, in); break;
      case Scheme::Sqrt3: step = sqrt3Step(topo, (sqrt3Count++ % 2) == 1, in); break;
      case Scheme::Butterfly:
      case Scheme::Midpoint:
      case Scheme::LoopWarren: step = triangleSplitStep(topo, scheme, in); break;
      case Scheme::FourEight: {
        // Two bisection steps (the first of level 1 is the centre step), points moved through
        // both, and the level's matrix their product.
        StepIn firstIn = in;
        firstIn.childRings = true;
        StepOut first = level == 0 ? fourEightCenterStep(topo, firstIn) : fourEightBisectStep(topo, firstIn);
        in.points = &first.points;
        step = fourEightBisectStep(first.child, in);
        if (options.buildMatrices) step.s = multiply(step.s, first.s);
        break;
      }
    }
    points = std::move(step.points);
    if (options.buildMatrices) result.levels.push_back(std::move(step.s));
    topo = std::move(step.child);
  }
  if (levels == 0) points = mesh.points();
  // The refined mesh with our edge numbering (crease sharpness carried to the children; zero
  // sharpness and hole flags made here, their pages faulted in by both cores).
  const int32_t nf = topo.nf;
  std::vector<int32_t> sizes = freshVector<int32_t>(nf);
  parallelFor(nf, [&](int64_t f) { sizes[f] = topo.size(static_cast<int32_t>(f)); });
  const int32_t ne = static_cast<int32_t>(topo.edgeV.size() / 2);
  if (topo.esharp.empty()) topo.esharp = freshVector<double>(ne);
  if (topo.vsharp.empty()) topo.vsharp = freshVector<double>(topo.nv);
  std::vector<uint8_t> holes = freshVector<uint8_t>(nf);
  result.mesh = Mesh::fromTrusted(std::move(points), std::move(sizes), std::move(topo.off),
                                  std::move(topo.fv), std::move(topo.edgeV), std::move(topo.cedge),
                                  std::move(topo.esharp), std::move(topo.vsharp), std::move(holes));
  return result;
}

}  // namespace lisse::schemes
