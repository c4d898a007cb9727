#include "lattice_mesh.hpp"

#include <glm/gtc/type_ptr.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <new>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#ifdef __linux__
#endif

namespace lisse::surfaces::detail {

// ---------------------------------------------------------------------------------- KeyIndex

namespace {
constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();
constexpr int64_t kKeyOffset = 16;  // keys >= -16 are stored as key + 16
}  // namespace

KeyIndex::KeyIndex(size_t expected) {
  size_t cap = 16;
  shift_ = 60;
  while (cap < 2 * expected) {
    cap *= 2;
    --shift_;
  }
  slots_.assign(cap, Slot{kEmpty, -1});
}

int32_t KeyIndex::find(int64_t key) const {
  const uint64_t k = static_cast<uint64_t>(key + kKeyOffset);
  const size_t mask = slots_.size() - 1;
  for (size_t s = slot(k);; s = (s + 1) & mask) {
    if (slots_[s].key == k) return slots_[s].value;
    if (slots_[s].key == kEmpty) return -1;
  }
}

int32_t KeyIndex::insert(int64_t key, int32_t value) {
  if (2 * (size_ + 1) > slots_.size()) grow();
  const uint64_t k = static_cast<uint64_t>(key + kKeyOffset);
  const size_t mask = slots_.size() - 1;
  for (size_t s = slot(k);; s = (s + 1) & mask) {
    if (slots_[s].key == k) return slots_[s].value;
    if (slots_[s].key == kEmpty) {
      slots_[s] = Slot{k, value};
      ++size_;
      return value;
    }
  }
}

void KeyIndex::grow() {
  std::vector<Slot> old(slots_.size() * 2, Slot{kEmpty, -1});
  old.swap(slots_);
  --shift_;
  const size_t mask = slots_.size() - 1;
  for (const Slot& o : old) {
    if (o.key == kEmpty) continue;
    size_t s = slot(o.key);
    while (slots_[s].key != kEmpty) s = (s + 1) & mask;
    slots_[s] = o;
  }
}

// -------------------------------------------------------------------------------- LatticeMap

LatticeMap::LatticeMap(int64_t Ru, int64_t Rv) : Rv_(Rv) {
  if ((Ru + 1) <= (int64_t(1) << 26) / (Rv + 1)) {
    void* p = std::calloc(static_cast<size_t>((Ru + 1) * (Rv + 1)), sizeof(int32_t));
    if (!p) throw std::bad_alloc();
    dense_.reset(static_cast<int32_t*>(p));
  }
}

void LatticeMap::Free::operator()(int32_t* p) const { std::free(p); }

// ----------------------------------------------------------------------------- LatticePoints

LatticePoints::LatticePoints(const Surface& s, int64_t Ru, int64_t Rv)
    : surface_(s), eval_(s.lattice(Ru, Rv)), Ru_(Ru), Rv_(Rv) {}

void LatticePoints::reserve(size_t n) {
  points_.reserve(n);
  ij_.reserve(2 * n);
  preferHugePages(points_.data(), points_.capacity() * sizeof(glm::dvec3));
  preferHugePages(ij_.data(), ij_.capacity() * sizeof(int32_t));
}

void LatticePoints::ensure(const int64_t* ij, size_t n, int32_t* rows) {
  // New points get the next rows; duplicates inside the batch resolve to the first.
  if (!index_) index_ = std::make_unique<LatticeMap>(Ru_, Rv_);
  const size_t first = points_.size();
  pending_.clear();
  for (size_t k = 0; k < n; ++k) {
    const int64_t i = ij[2 * k], j = ij[2 * k + 1];
    const size_t next = first + pending_.size() / 2;
    if (next > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
      throw std::length_error("tessellation: more than 2^31 evaluated points");
    const int32_t row = index_->insert(i, j, static_cast<int32_t>(next));
    if (static_cast<size_t>(row) == next) {
      pending_.push_back(i);
      pending_.push_back(j);
    }
    rows[k] = row;
  }
  append(pending_.data(), pending_.size() / 2);
}

void LatticePoints::evaluateNew(const int64_t* ij, size_t n) {
  if (points_.size() + n > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw std::length_error("tessellation: more than 2^31 evaluated points");
  append(ij, n);
}

// Evaluates m points and appends them (and their lattice points) as the next rows.
void LatticePoints::append(const int64_t* ij, size_t m) {
  if (m == 0) return;
  const int d = surface_.dimension();
  const size_t first = points_.size();
  points_.resize(first + m);
  if (d == 3) {  // straight into the store: a dvec3 is three packed doubles
    static_assert(sizeof(glm::dvec3) == 3 * sizeof(double), "glm::dvec3 is not packed");
    eval_->evaluate(ij, m, glm::value_ptr(points_[first]));
  } else {
    scratch_.resize(m * d);
    eval_->evaluate(ij, m, scratch_.data());
    for (size_t k = 0; k < m; ++k) {
      const double* p = &scratch_[k * d];
      points_[first + k] = glm::dvec3(p[0], p[1], 0.0);  // 2-D surfaces: z = 0
    }
  }
  ij_.insert(ij_.end(), ij, ij + 2 * m);  // lattice sides fit int32
}

// ---------------------------------------------------------------------------------- SeamRows

SeamRows::SeamRows(LatticePoints& points, const Domain& d)
    : points_(points), d_(d), R_(points.Ru()) {
  if (points.Ru() != points.Rv())
    throw std::logic_error("SeamRows: a square lattice expected");
  if (!d.closedU && !d.closedV) return;
  for (size_t r = 0; r < points.evaluations(); ++r) {
    const int32_t row = static_cast<int32_t>(r);
    const int64_t i = points.i(row), j = points.j(row);
    if ((d.closedU && i == 0) || (d.closedV && j == 0)) index_.insert(i * (R_ + 1) + j, row);
  }
}

bool SeamRows::onFarSeam(int32_t row, int64_t& i, int64_t& j) const {
  if (!d_.closedU && !d_.closedV) return false;
  i = points_.i(row), j = points_.j(row);
  const bool farU = d_.closedU && i == R_, farV = d_.closedV && j == R_;
  if (farU) i = 0;
  if (farV) j = 0;
  return farU || farV;
}

int32_t SeamRows::canonical(int32_t row) {
  int64_t i, j;
  if (!onFarSeam(row, i, j)) return row;
  const int32_t marker = static_cast<int32_t>(-2 - static_cast<int64_t>(pending_.size() / 2));
  const int32_t r = index_.insert(i * (R_ + 1) + j, marker);
  if (r == marker) pending_.push_back(i), pending_.push_back(j);
  return r;
}

int32_t SeamRows::known(int32_t row) const {
  int64_t i, j;
  if (!onFarSeam(row, i, j)) return row;
  const int32_t r = index_.find(i * (R_ + 1) + j);
  return r >= 0 ? r : ~row;
}

void SeamRows::resolve(std::vector<int32_t>& rows) {
  if (pending_.empty()) return;
  const int32_t first = static_cast<int32_t>(points_.evaluations());
  points_.evaluateNew(pending_.data(), pending_.size() / 2);
  for (int32_t& r : rows)
    if (r <= -2) r = first + (-2 - r);
}

// -------------------------------------------------------------------------------- CornerRows

std::vector<int32_t> CornerRows::resolve(LatticePoints& points) && {
  const Domain& dom = points.surface().domain();
  for (size_t k = 0; k < at_.size(); ++k) {
    if (dom.closedU && ij_[2 * k] == points.Ru()) ij_[2 * k] = 0;
    if (dom.closedV && ij_[2 * k + 1] == points.Rv()) ij_[2 * k + 1] = 0;
  }
  std::vector<int32_t> found(at_.size());
  points.ensure(ij_.data(), at_.size(), found.data());  // one batch for the points not known yet
  for (size_t k = 0; k < at_.size(); ++k) rows_[at_[k]] = found[k];
  return std::move(rows_);
}

// ---------------------------------------------------------------------------------- assemble

namespace {

// Union of adjacent pole sides (they share a corner, so they are one point).
std::array<int, 4> poleGroups(const std::vector<bool>& poles, const Domain& d) {
  std::array<int, 4> g{0, 1, 2, 3};
  auto join = [&](int a, int b) {
    if (!poles[a] || !poles[b]) return;
    const int lo = std::min(g[a], g[b]), hi = std::max(g[a], g[b]);
    for (int& x : g)
      if (x == hi) x = lo;
  };
  join(0, 2), join(0, 3), join(1, 2), join(1, 3);
  if (d.closedU) join(0, 1);
  if (d.closedV) join(2, 3);
  return g;
}

}  // namespace

Tessellation assemble(const LatticePoints& points, const std::vector<bool>& poles,
                      const std::vector<int32_t>& faceSizes, std::vector<int32_t> cornerRow) {
  const Domain& dom = points.surface().domain();
  const int64_t Ru = points.Ru(), Rv = points.Rv();
  const std::array<int, 4> group = poleGroups(poles, dom);
  const bool anyPole = poles[0] || poles[1] || poles[2] || poles[3];
  // A corner's vertex: the pole's when its point lies on a pole side, else its point's (one
  // vertex per point).
  auto poleOf = [&](int32_t row) -> int {
    if (!anyPole) return -1;
    const int64_t x = points.i(row), y = points.j(row);
    if (poles[0] && x == 0) return group[0];
    if (poles[1] && x == Ru) return group[1];
    if (poles[2] && y == 0) return group[2];
    if (poles[3] && y == Rv) return group[3];
    return -1;
  };
  const size_t nIn = cornerRow.size();
  std::vector<int32_t> vertexOfRow, vertexRow;
  assignLarge(vertexOfRow, points.evaluations(), -1);
  int32_t poleVertex[4] = {-1, -1, -1, -1};
  vertexRow.reserve(points.evaluations() + 4);  // at most one vertex per point, one per pole
  auto vertex = [&](size_t k) -> int32_t {
    const int32_t row = cornerRow[k];
    const int p = poleOf(row);
    int32_t& v = p >= 0 ? poleVertex[p] : vertexOfRow[row];
    if (v < 0) {  // a pole takes its first corner's point and parameters
      v = static_cast<int32_t>(vertexRow.size());
      vertexRow.push_back(row);
    }
    return v;
  };

  // Edges: numbered in order of first appearance in the corners (the edge from a corner to the
  // next in its face), by a pass over the cleaned faces: each vertex keeps the edges it is the
  // smaller end of, the first three inline (the average in these meshes is below three) and the
  // rest, rare, in a chain. An entry is one aligned 32-byte block, its count inside (one cache
  // line per lookup), set to 0 when the pass first meets a vertex at or beyond those it has
  // met (vertices are numbered in order of appearance, so only the entries used are written).
  struct alignas(32) Inline {
    int32_t other[3], edge[3], more;  // more: first chained entry, once all three are used
    uint8_t n;                        // entries set
  };
  struct Chained {
    int32_t other, edge, next;
  };
  const size_t maxVertices = points.evaluations() + 4;
  std::unique_ptr<Inline[]> known(new Inline[maxVertices]);  // not zero-filled: see above
  preferHugePages(known.get(), maxVertices * sizeof(Inline));
  size_t initialised = 0;  // entries [0, initialised) have their count set
  std::vector<Chained> chain;
  std::vector<int32_t> edgeVertices, faceEdges;
  edgeVertices.reserve(nIn + 16);  // E <= corners (each edge has a corner)
  faceEdges.reserve(nIn);
  preferHugePages(edgeVertices.data(), edgeVertices.capacity() * sizeof(int32_t));
  preferHugePages(faceEdges.data(), faceEdges.capacity() * sizeof(int32_t));
  auto edgeOf = [&](int32_t a, int32_t b) {
    const int32_t lo = std::min(a, b), hi = std::max(a, b);
    for (; initialised <= static_cast<size_t>(lo); ++initialised) known[initialised].n = 0;
    Inline& s = known[lo];
    uint8_t& n = s.n;
    for (int q = 0; q < n; ++q)
      if (s.other[q] == hi) return s.edge[q];
    if (n == 3)
      for (int32_t c = s.more; c >= 0; c = chain[c].next)
        if (chain[c].other == hi) return chain[c].edge;
    const int32_t e = static_cast<int32_t>(edgeVertices.size() / 2);
    edgeVertices.push_back(lo), edgeVertices.push_back(hi);
    if (n < 3) {
      s.other[n] = hi, s.edge[n] = e;
      if (++n == 3) s.more = -1;
    } else {
      chain.push_back({hi, e, s.more});
      s.more = static_cast<int32_t>(chain.size() - 1);
    }
    return e;
  };

  // Faces cleaned: consecutive repeats merged (also around the end), kept only with >= 3
  // distinct vertices. Written over the corner rows: a face never grows, so corner c is read
  // before it is written.
  std::vector<int32_t>& corners = cornerRow;
  const size_t nFaces = faceSizes.size();
  std::vector<int32_t> sizes(nFaces), offsets(nFaces + 1, 0);
  constexpr size_t kAheadFaces = 8;
  size_t ready = 0;  // faces [0, ready) are published to the numbering (read by it only)
  auto numberEdgesOf = [&](size_t f) {  // kept face f
    const int32_t b = offsets[f], e = offsets[f + 1];
    // Each edge's entry is that of its smaller end: the entries of a face a few ahead, when it
    // is published (ready), are fetched while this one is numbered.
    if (f + kAheadFaces < ready)
      for (int32_t k = offsets[f + kAheadFaces]; k < offsets[f + kAheadFaces + 1]; ++k)
        prefetch(&known[corners[k]]);
    for (int32_t k = b; k + 1 < e; ++k) faceEdges.push_back(edgeOf(corners[k], corners[k + 1]));
    faceEdges.push_back(edgeOf(corners[e - 1], corners[b]));
  };
  // On a large mesh the edges are numbered on a second thread, one batch of kept faces behind
  // the cleaning (the two passes are serial, and together they take about as long as the
  // longer one). It reads only faces published to it, which the cleaning no longer writes, and
  // numbers them in face order: the same numbers as one pass, whatever the threads.
  const bool pipelined = nIn >= (size_t(1) << 16) && tbb::this_task_arena::max_concurrency() >= 2;
  std::atomic<size_t> published{0};
  std::atomic<bool> allPublished{false};
  std::exception_ptr edgeError;
  std::thread edgeThread;
  if (pipelined)
    edgeThread = std::thread([&] {
      try {
        for (size_t f = 0;;) {
          const bool last = allPublished.load(std::memory_order_acquire);
          ready = published.load(std::memory_order_acquire);
          for (; f < ready; ++f) numberEdgesOf(f);
          if (last) return;
          std::this_thread::yield();
        }
      } catch (...) {
        edgeError = std::current_exception();
      }
    });
  struct Join {  // also when the cleaning throws: the thread reads its arrays
    std::thread& t;
    std::atomic<bool>& last;
    void operator()() {
      if (!t.joinable()) return;
      last.store(true, std::memory_order_release);
      t.join();
    }
    ~Join() { (*this)(); }
  } join{edgeThread, allPublished};
  // A corner's vertex is looked up by its row: the lookups of the corners a few ahead are
  // fetched (they are read before the cleaning writes over them).
  constexpr size_t kAheadCorners = 16;
  size_t c = 0, w = 0, kept = 0;
  bool dropped = false;
  for (const int32_t n : faceSizes) {
    const size_t first = w;
    for (int32_t k = 0; k < n; ++k, ++c) {
      if (c + kAheadCorners < nIn) prefetch(&vertexOfRow[cornerRow[c + kAheadCorners]]);
      const int32_t v = vertex(c);
      if (w > first && corners[w - 1] == v) continue;
      corners[w++] = v;
    }
    while (w > first + 1 && corners[first] == corners[w - 1]) --w;
    bool keep = w >= first + 3;
    for (size_t a = first; keep && a < w; ++a)
      for (size_t b = a + 1; keep && b < w; ++b) keep = corners[a] != corners[b];
    if (!keep) {
      w = first;
      dropped = true;
      continue;
    }
    sizes[kept] = static_cast<int32_t>(w - first);
    offsets[kept + 1] = static_cast<int32_t>(w);
    ++kept;
    if (!pipelined)
      numberEdgesOf(kept - 1);
    else if (kept % 2048 == 0)
      published.store(kept, std::memory_order_release);
  }
  published.store(kept, std::memory_order_release);
  allPublished.store(true, std::memory_order_release);
  // The vertices' points and parameters and the mesh's zero vertex sharpness and holes, while
  // the edge thread finishes (when no vertex is dropped below: their numbers are final).
  std::vector<double> xyz, uv, vertexSharpness;
  std::vector<uint8_t> holes;
  auto fillVertices = [&] {
    const size_t nv = vertexRow.size();
    assignLarge(xyz, 3 * nv, 0.0);
    assignLarge(uv, 2 * nv, 0.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 8192), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t v = r.begin(); v < r.end(); ++v) {
        const glm::dvec3& p = points.point(vertexRow[v]);
        xyz[3 * v] = p.x, xyz[3 * v + 1] = p.y, xyz[3 * v + 2] = p.z;
        uv[2 * v] = Surface::latticeParameter(dom.u0, dom.u1, points.i(vertexRow[v]), Ru);
        uv[2 * v + 1] = Surface::latticeParameter(dom.v0, dom.v1, points.j(vertexRow[v]), Rv);
      }
    });
    assignLarge(vertexSharpness, nv, 0.0);
    assignLarge(holes, kept, uint8_t(0));
  };
  if (!dropped) fillVertices();
  join();
  if (edgeError) std::rethrow_exception(edgeError);
  sizes.resize(kept);
  offsets.resize(kept + 1);
  corners.resize(w);
  if (sizes.empty()) throw std::invalid_argument("tessellation produced no faces");
  // Vertices met only in dropped faces (collapsed at a pole) are removed.
  if (dropped) {
    std::vector<int32_t> renumber(vertexRow.size(), -1);
    for (const int32_t v : corners) renumber[v] = 0;
    int32_t used = 0;
    for (int32_t& r : renumber)
      if (r == 0) r = used++;
    if (static_cast<size_t>(used) < vertexRow.size()) {
      for (int32_t& v : corners) v = renumber[v];
      // Renumbering keeps the order, so an edge's smaller end stays its smaller end.
      for (int32_t& v : edgeVertices) v = renumber[v];
      for (size_t v = 0; v < renumber.size(); ++v)
        if (renumber[v] >= 0) vertexRow[renumber[v]] = vertexRow[v];
      vertexRow.resize(used);
    }
    fillVertices();
  }
  std::vector<double> edgeSharpness;
  assignLarge(edgeSharpness, edgeVertices.size() / 2, 0.0);
  Mesh mesh = Mesh::fromTrusted(std::move(xyz), std::move(sizes), std::move(offsets),
                                std::move(corners), std::move(edgeVertices), std::move(faceEdges),
                                std::move(edgeSharpness), std::move(vertexSharpness),
                                std::move(holes));
  return Tessellation{std::move(mesh), std::move(uv)};
}

void requirePlanarOrSpatial(const Surface& s, const char* what) {
  if (s.dimension() != 2 && s.dimension() != 3)
    throw std::invalid_argument(std::string(what) + ": the surface must have 2 or 3 coordinates, "
                                "got " + std::to_string(s.dimension()));
}

}  // namespace lisse::surfaces::detail
