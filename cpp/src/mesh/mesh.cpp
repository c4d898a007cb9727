#include "lisse/mesh/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "lisse/core/errors.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/mesh/manifold.hpp"
#include "lisse/mesh/openmesh.hpp"

namespace lisse {
namespace {

void checkPoints(const std::vector<double>& points) {
  if (points.size() % 3 != 0)
    throw std::invalid_argument("points: expected shape (V, 3), got " +
                                std::to_string(points.size()) + " values");
  for (size_t i = 0; i < points.size(); ++i) {
    if ((i & 0xfffff) == 0) core::pollInterrupt();  // Ctrl-C on a mesh of millions of faces
    if (!std::isfinite(points[i]))
      throw std::invalid_argument("points: vertex " + std::to_string(i / 3) +
                                  " has a non-finite coordinate (" + std::to_string(points[i]) +
                                  ")");
  }
}

void checkSharpness(double s, const std::string& what) {
  if (!std::isfinite(s) || s < 0)
    throw std::invalid_argument(what + ": sharpness must be finite and >= 0, got " +
                                std::to_string(s));
}

void checkFaceVertices(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                       const std::vector<int32_t>& faceVertices) {
  if (static_cast<size_t>(faceOffsets.back()) != faceVertices.size())
    throw std::invalid_argument("face_vertices: length does not match the sum of face_sizes");
  const int32_t numFaces = static_cast<int32_t>(faceOffsets.size()) - 1;
  for (int32_t f = 0; f < numFaces; ++f) {
    if ((f & 0xfffff) == 0) core::pollInterrupt();
    for (int32_t c = faceOffsets[f]; c < faceOffsets[f + 1]; ++c) {
      const int32_t v = faceVertices[c];
      if (v < 0 || v >= numVertices)
        throw std::invalid_argument("face " + std::to_string(f) + " uses vertex " +
                                    std::to_string(v) + ", out of range [0, " +
                                    std::to_string(numVertices) + ")");
    }
  }
}

}  // namespace

std::vector<int32_t> faceOffsetsOf(const std::vector<int32_t>& faceSizes) {
  std::vector<int32_t> offsets(faceSizes.size() + 1, 0);
  int64_t sum = 0;
  for (size_t f = 0; f < faceSizes.size(); ++f) {
    if ((f & 0xfffff) == 0) core::pollInterrupt();
    if (faceSizes[f] < 3)
      throw std::invalid_argument("face " + std::to_string(f) + " has " +
                                  std::to_string(faceSizes[f]) + " vertices; at least 3 needed");
    sum += faceSizes[f];
    if (sum > std::numeric_limits<int32_t>::max())
      throw std::invalid_argument("face_sizes: more than 2^31-1 face corners");
    offsets[f + 1] = static_cast<int32_t>(sum);
  }
  return offsets;
}

Mesh::Mesh() : faceOffsets_{0} {}
Mesh::Mesh(const Mesh&) = default;
Mesh& Mesh::operator=(const Mesh&) = default;
Mesh::Mesh(Mesh&&) noexcept = default;
Mesh& Mesh::operator=(Mesh&&) noexcept = default;
Mesh::~Mesh() = default;

Mesh::Mesh(std::vector<double> points, std::vector<int32_t> faceSizes,
           std::vector<int32_t> faceVertices)
    : points_(std::move(points)),
      faceSizes_(std::move(faceSizes)),
      faceVertices_(std::move(faceVertices)) {
  checkPoints(points_);
  if (points_.size() / 3 > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("points: more than 2^31-1 vertices");
  faceOffsets_ = faceOffsetsOf(faceSizes_);
  checkFaceVertices(numVertices(), faceOffsets_, faceVertices_);
  // Any connectivity OpenSubdiv takes, numbered as it numbers it; the half-edges (which need a
  // manifold) are built only when asked for.
  EdgeNumbering edges = numberEdges(numVertices(), faceOffsets_, faceVertices_);
  edgeVertices_ = std::move(edges.edgeVertices);
  faceEdges_ = std::move(edges.faceEdges);
  edgeSharpness_.assign(numEdges(), 0.0);
  vertexSharpness_.assign(numVertices(), 0.0);
  holes_.assign(numFaces(), 0);
}

Mesh Mesh::fromTrusted(std::vector<double> points, std::vector<int32_t> faceSizes,
                       std::vector<int32_t> faceOffsets, std::vector<int32_t> faceVertices,
                       std::vector<int32_t> edgeVertices, std::vector<int32_t> faceEdges,
                       std::vector<double> edgeSharpness, std::vector<double> vertexSharpness,
                       std::vector<uint8_t> holes) {
  Mesh m;
  m.points_ = std::move(points);
  m.faceSizes_ = std::move(faceSizes);
  m.faceOffsets_ = std::move(faceOffsets);
  m.faceVertices_ = std::move(faceVertices);
  m.edgeVertices_ = std::move(edgeVertices);
  m.faceEdges_ = std::move(faceEdges);
  m.edgeSharpness_ = std::move(edgeSharpness);
  m.vertexSharpness_ = std::move(vertexSharpness);
  m.holes_ = std::move(holes);
  if (m.edgeSharpness_.empty()) m.edgeSharpness_.assign(m.numEdges(), 0.0);
  if (m.vertexSharpness_.empty()) m.vertexSharpness_.assign(m.numVertices(), 0.0);
  if (m.holes_.empty()) m.holes_.assign(m.numFaces(), 0);
  return m;
}

Mesh Mesh::fromData(MeshData data) {
  const std::string where = data.source.empty() ? std::string() : data.source + ": ";
  Mesh m;
  try {
    m = Mesh(std::move(data.points), std::move(data.faceSizes), std::move(data.faceVertices));
  } catch (const TopologyError& e) {
    throw TopologyError(where + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + e.what());
  }
  // A tag the mesh refuses: with its file line, as the readers' other errors (IoError); else
  // by its position in the data.
  auto refuse = [&](const char* tag, size_t i, const std::vector<size_t>& lines,
                    const std::invalid_argument& e) {
    if (i < lines.size() && !data.source.empty())
      throw IoError(data.source + ":" + std::to_string(lines[i]) + ": tag '" + tag + "': " +
                    e.what());
    throw std::invalid_argument(where + tag + " " + std::to_string(i) + ": " + e.what());
  };
  if (data.creaseVertices.size() != 2 * data.creaseSharpness.size())
    throw std::invalid_argument(where + "creases: need one sharpness per vertex pair");
  for (size_t i = 0; i < data.creaseSharpness.size(); ++i) {
    const int32_t a = data.creaseVertices[2 * i], b = data.creaseVertices[2 * i + 1];
    try {
      m.setEdgeSharpness(a, b, data.creaseSharpness[i]);
    } catch (const std::invalid_argument& e) {
      refuse("crease", i, data.creaseLines, e);
    }
  }
  if (data.cornerVertices.size() != data.cornerSharpness.size())
    throw std::invalid_argument(where + "corners: need one sharpness per vertex");
  for (size_t i = 0; i < data.cornerVertices.size(); ++i)
    try {
      m.setVertexSharpness(data.cornerVertices[i], data.cornerSharpness[i]);
    } catch (const std::invalid_argument& e) {
      refuse("corner", i, data.cornerLines, e);
    }
  for (int32_t f : data.holeFaces) try {
      m.setHole(f, true);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + "hole: " + e.what());
    }
  m.tags_ = std::move(data.tags);
  if (!data.uvIndices.empty()) {
    FaceVarying fv;
    fv.width = data.uvWidth;
    fv.values = std::move(data.uvValues);
    fv.indices = std::move(data.uvIndices);
    try {
      m.setFaceVarying(std::move(fv));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + e.what());
    }
  }
  return m;
}

MeshData Mesh::toData() const {
  MeshData d;
  d.points = points_;
  d.faceSizes = faceSizes_;
  d.faceVertices = faceVertices_;
  for (int32_t e = 0; e < numEdges(); ++e)
    if (edgeSharpness_[e] > 0) {
      d.creaseVertices.push_back(edgeVertices_[2 * e]);
      d.creaseVertices.push_back(edgeVertices_[2 * e + 1]);
      d.creaseSharpness.push_back(edgeSharpness_[e]);
    }
  for (int32_t v = 0; v < numVertices(); ++v)
    if (vertexSharpness_[v] > 0) {
      d.cornerVertices.push_back(v);
      d.cornerSharpness.push_back(vertexSharpness_[v]);
    }
  for (int32_t f = 0; f < numFaces(); ++f)
    if (holes_[f]) d.holeFaces.push_back(f);
  d.tags = tags_;
  if (faceVarying_) {
    d.uvWidth = faceVarying_->width;
    d.uvValues = faceVarying_->values;
    d.uvIndices = faceVarying_->indices;
  }
  return d;
}

void Mesh::adoptEdgeNumbering(std::vector<int32_t> edgeVertices, std::vector<int32_t> faceEdges) {
  const size_t ne = static_cast<size_t>(numEdges());
  if (edgeVertices.size() != 2 * ne)
    throw std::invalid_argument("edges: expected " + std::to_string(ne) + " edges, got " +
                                std::to_string(edgeVertices.size() / 2));
  if (faceEdges.size() != faceVertices_.size())
    throw std::invalid_argument("face_edges: expected one edge per corner (" +
                                std::to_string(faceVertices_.size()) + "), got " +
                                std::to_string(faceEdges.size()));
  // ours[e] -> theirs: defined by the corners, and one-to-one.
  std::vector<int32_t> toTheirs(ne, -1), toOurs(ne, -1);
  for (int32_t f = 0; f < numFaces(); ++f)
    for (int32_t c = faceOffsets_[f]; c < faceOffsets_[f + 1]; ++c) {
      const int32_t a = faceVertices_[c];
      const int32_t b = faceVertices_[c + 1 < faceOffsets_[f + 1] ? c + 1 : faceOffsets_[f]];
      const int32_t theirs = faceEdges[c], ours = faceEdges_[c];
      const auto bad = [&](const std::string& why) {
        return std::invalid_argument("face_edges: corner " + std::to_string(c) + " (edge " +
                                     std::to_string(theirs) + "): " + why);
      };
      if (theirs < 0 || static_cast<size_t>(theirs) >= ne) throw bad("out of range");
      const int32_t u = edgeVertices[2 * theirs], v = edgeVertices[2 * theirs + 1];
      if (!((u == a && v == b) || (u == b && v == a)))
        throw bad("does not join vertices " + std::to_string(a) + " and " + std::to_string(b));
      if ((toTheirs[ours] >= 0 && toTheirs[ours] != theirs) ||
          (toOurs[theirs] >= 0 && toOurs[theirs] != ours))
        throw bad("numbers two edges alike");
      toTheirs[ours] = theirs;
      toOurs[theirs] = ours;
    }
  std::vector<double> sharpness(ne, 0.0);
  for (size_t e = 0; e < ne; ++e)
    if (toTheirs[e] >= 0) sharpness[toTheirs[e]] = edgeSharpness_[e];
  edgeVertices_ = std::move(edgeVertices);
  faceEdges_ = std::move(faceEdges);
  edgeSharpness_ = std::move(sharpness);
  std::atomic_store(&halfEdges_, std::shared_ptr<const HalfEdges>());
  std::atomic_store(&vertexEdges_, std::shared_ptr<const VertexEdges>());
  std::atomic_store(&openMesh_, std::shared_ptr<PolyMesh>());
}

void Mesh::setPoints(std::vector<double> points) {
  checkPoints(points);
  if (points.size() != points_.size())
    throw std::invalid_argument("points: expected " + std::to_string(numVertices()) +
                                " vertices, got " + std::to_string(points.size() / 3));
  // Copy in place: numpy views of the old buffer stay valid (they see the new values).
  std::copy(points.begin(), points.end(), points_.begin());
  std::atomic_store(&openMesh_, std::shared_ptr<PolyMesh>());
}

namespace {
// Guards the first build of a mesh's lazy views: kernels run with the GIL released, so two
// threads may ask for them at once. Once built, a view is only read (atomic shared_ptr loads).
std::mutex lazyViewMutex;
}  // namespace

const HalfEdges& Mesh::halfEdges() const {
  std::shared_ptr<const HalfEdges> he = std::atomic_load(&halfEdges_);
  if (!he) {
    std::lock_guard<std::mutex> lock(lazyViewMutex);
    he = std::atomic_load(&halfEdges_);
    if (!he) {
      he = std::make_shared<HalfEdges>(buildHalfEdgesFromEdges(
          numVertices(), faceOffsets_, faceVertices_, faceEdges_, edgeVertices_));
      std::atomic_store(&halfEdges_, he);
    }
  }
  return *he;
}

const VertexEdges& Mesh::vertexEdges() const {
  std::shared_ptr<const VertexEdges> ve = std::atomic_load(&vertexEdges_);
  if (!ve) {
    std::lock_guard<std::mutex> lock(lazyViewMutex);
    ve = std::atomic_load(&vertexEdges_);
    if (!ve) {
      ve = std::make_shared<VertexEdges>(vertexEdgesOf(numVertices(), edgeVertices_));
      std::atomic_store(&vertexEdges_, ve);
    }
  }
  return *ve;
}

int32_t Mesh::findEdge(int32_t a, int32_t b) const {
  if (a < 0 || a >= numVertices() || b < 0 || b >= numVertices()) return -1;
  return findEdgeIn(vertexEdges(), edgeVertices_, a, b);
}

void Mesh::setEdgeSharpness(int32_t edge, double sharpness) {
  if (edge < 0 || edge >= numEdges())
    throw std::invalid_argument("edge " + std::to_string(edge) + " out of range [0, " +
                                std::to_string(numEdges()) + ")");
  checkSharpness(sharpness, "edge " + std::to_string(edge));
  edgeSharpness_[edge] = sharpness;
}

void Mesh::setEdgeSharpness(int32_t a, int32_t b, double sharpness) {
  const int32_t e = findEdge(a, b);
  if (e < 0)
    throw std::invalid_argument("no edge joins vertices " + std::to_string(a) + " and " +
                                std::to_string(b));
  checkSharpness(sharpness, "edge (" + std::to_string(a) + ", " + std::to_string(b) + ")");
  edgeSharpness_[e] = sharpness;
}

void Mesh::setVertexSharpness(int32_t vertex, double sharpness) {
  if (vertex < 0 || vertex >= numVertices())
    throw std::invalid_argument("vertex " + std::to_string(vertex) + " out of range [0, " +
                                std::to_string(numVertices()) + ")");
  checkSharpness(sharpness, "vertex " + std::to_string(vertex));
  vertexSharpness_[vertex] = sharpness;
}

void Mesh::setHole(int32_t face, bool hole) {
  if (face < 0 || face >= numFaces())
    throw std::invalid_argument("face " + std::to_string(face) + " out of range [0, " +
                                std::to_string(numFaces()) + ")");
  holes_[face] = hole ? 1 : 0;
}

void Mesh::setAllEdgeSharpness(std::vector<double> values) {
  if (values.size() != static_cast<size_t>(numEdges()))
    throw std::invalid_argument("edge_sharpness: expected " + std::to_string(numEdges()) +
                                " values, got " + std::to_string(values.size()));
  for (size_t e = 0; e < values.size(); ++e) checkSharpness(values[e], "edge " + std::to_string(e));
  std::copy(values.begin(), values.end(), edgeSharpness_.begin());  // in place: views stay valid
}

void Mesh::setAllVertexSharpness(std::vector<double> values) {
  if (values.size() != static_cast<size_t>(numVertices()))
    throw std::invalid_argument("vertex_sharpness: expected " + std::to_string(numVertices()) +
                                " values, got " + std::to_string(values.size()));
  for (size_t v = 0; v < values.size(); ++v)
    checkSharpness(values[v], "vertex " + std::to_string(v));
  std::copy(values.begin(), values.end(), vertexSharpness_.begin());
}

void Mesh::setAllHoles(std::vector<uint8_t> values) {
  if (values.size() != static_cast<size_t>(numFaces()))
    throw std::invalid_argument("holes: expected " + std::to_string(numFaces()) + " values, got " +
                                std::to_string(values.size()));
  // (a pickle state of 7s was held as is: the bool view of `holes` then showed bytes numpy's
  // bool does not define)
  for (size_t f = 0; f < values.size(); ++f)
    if (values[f] > 1)
      throw std::invalid_argument("holes: face " + std::to_string(f) + " has " +
                                  std::to_string(values[f]) + " (expected 0 or 1)");
  std::copy(values.begin(), values.end(), holes_.begin());
}

void Mesh::setFaceVarying(std::optional<FaceVarying> fvar) {
  if (fvar) {
    if (fvar->width < 1) throw std::invalid_argument("face-varying width must be >= 1");
    if (fvar->values.size() % fvar->width != 0)
      throw std::invalid_argument("face-varying values: size is not a multiple of the width");
    if (fvar->indices.size() != faceVertices_.size())
      throw std::invalid_argument("face-varying indices: expected one per face corner (" +
                                  std::to_string(faceVertices_.size()) + "), got " +
                                  std::to_string(fvar->indices.size()));
    const int64_t count = static_cast<int64_t>(fvar->values.size() / fvar->width);
    for (size_t c = 0; c < fvar->indices.size(); ++c)
      if (fvar->indices[c] < 0 || fvar->indices[c] >= count)
        throw std::invalid_argument("face-varying index " + std::to_string(fvar->indices[c]) +
                                    " at corner " + std::to_string(c) + " out of range [0, " +
                                    std::to_string(count) + ")");
    for (double x : fvar->values)
      if (!std::isfinite(x)) throw std::invalid_argument("face-varying values: non-finite value");
  }
  faceVarying_ = std::move(fvar);
}

bool Mesh::hasSharpness() const {
  auto positive = [](double s) { return s > 0; };
  return std::any_of(edgeSharpness_.begin(), edgeSharpness_.end(), positive) ||
         std::any_of(vertexSharpness_.begin(), vertexSharpness_.end(), positive);
}

bool Mesh::hasHoles() const {
  return std::any_of(holes_.begin(), holes_.end(), [](uint8_t h) { return h != 0; });
}

std::vector<int32_t> Mesh::valences() const {
  std::vector<int32_t> valence(numVertices(), 0);
  for (int32_t v : edgeVertices_) ++valence[v];
  return valence;
}

std::vector<std::vector<int32_t>> Mesh::boundaryLoops() const {
  const HalfEdges& he = halfEdges();
  std::vector<std::vector<int32_t>> loops;
  std::vector<uint8_t> seen(he.numHalfedges(), 0);
  for (int32_t h0 = 0; h0 < he.numHalfedges(); ++h0) {
    if (!he.isBoundary(h0) || seen[h0]) continue;
    std::vector<int32_t> loop;
    for (int32_t h = h0; !seen[h]; h = he.next[h]) {
      seen[h] = 1;
      loop.push_back(he.origin[h]);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<int32_t> Mesh::faceAdjacency() const {
  const HalfEdges& he = halfEdges();
  std::vector<int32_t> adjacent(faceVertices_.size());
  for (size_t c = 0; c < adjacent.size(); ++c)
    adjacent[c] = he.face[HalfEdges::twin(he.cornerHalfedge[c])];
  return adjacent;
}

int64_t Mesh::eulerCharacteristic() const {
  std::vector<uint8_t> used(numVertices(), 0);
  for (int32_t v : faceVertices_) used[v] = 1;
  const int64_t v = std::count(used.begin(), used.end(), 1);
  return v - numEdges() + numFaces();
}

bool Mesh::isClosed() const {
  // No edge in exactly one face (for a manifold: no boundary half-edge).
  std::vector<uint8_t> uses(numEdges(), 0);
  for (int32_t e : faceEdges_)
    if (uses[e] < 2) ++uses[e];
  return std::none_of(uses.begin(), uses.end(), [](uint8_t n) { return n == 1; });
}

bool Mesh::isManifold() const {
  return nonManifoldEdges(*this).empty() && nonManifoldVertices(*this).empty();
}

bool Mesh::isTriangleMesh() const {
  return std::all_of(faceSizes_.begin(), faceSizes_.end(), [](int32_t k) { return k == 3; });
}

bool Mesh::isQuadMesh() const {
  return std::all_of(faceSizes_.begin(), faceSizes_.end(), [](int32_t k) { return k == 4; });
}

int32_t Mesh::numConnectedComponents() const {
  // Union-find over vertices joined by edges, counting roots of vertices used by faces.
  std::vector<int32_t> parent(numVertices());
  for (int32_t v = 0; v < numVertices(); ++v) parent[v] = v;
  auto find = [&](int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (int32_t e = 0; e < numEdges(); ++e) {
    const int32_t a = find(edgeVertices_[2 * e]), b = find(edgeVertices_[2 * e + 1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<uint8_t> root(numVertices(), 0);
  for (int32_t v : faceVertices_) root[find(v)] = 1;
  return static_cast<int32_t>(std::count(root.begin(), root.end(), 1));
}

int64_t Mesh::genus() const {
  const int64_t loops = static_cast<int64_t>(boundaryLoops().size());
  return (2 * numConnectedComponents() - eulerCharacteristic() - loops) / 2;
}

const PolyMesh& Mesh::openMesh() const {
  std::shared_ptr<PolyMesh> om = std::atomic_load(&openMesh_);
  if (!om) {
    const HalfEdges& he = halfEdges();  // outside the lock: it takes the lock itself
    (void)he;
    std::lock_guard<std::mutex> lock(lazyViewMutex);
    om = std::atomic_load(&openMesh_);
    if (!om) {
      om = std::make_shared<PolyMesh>();
      fillOpenMesh(*this, *om);
      std::atomic_store(&openMesh_, om);
    }
  }
  return *om;
}

}  // namespace lisse
