// Plan: levels kept after refining the topology once. refine() reruns the interpolation kernels;
// matrix() composes one sparse matrix per level, built from the same masks.
#include "lisse/subdiv/plan.hpp"

#include <memory>
#include <mutex>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/progress.hpp"
#include "subdiv/interpolate.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/rules.hpp"

namespace lisse::subdiv {

struct Plan::Kernel {
  std::vector<Level> levels;  // parents: levels 0 .. L-1
  Level last;  // the last level, reduced to what interpolate() reads: its parentCrease flags
  // Intermediate levels' values, kept between refine() calls: fresh pages for them cost as much
  // as the interpolation (the kernel zero-fills them). A concurrent caller that finds them in
  // use allocates its own.
  std::mutex scratchMutex;
  std::vector<double> scratchA, scratchB;
};

namespace {
// The vertices of the intermediate levels (1 .. L-1): with the last level's, the rows refine()
// and matrix() make (progress=).
int64_t refinedRows(const std::vector<Level>& parents) {
  int64_t rows = 0;
  for (size_t l = 1; l < parents.size(); ++l) rows += parents[l].numVertices;
  return rows;
}
}  // namespace

Plan::~Plan() = default;
Plan::Plan(Plan&&) noexcept = default;
Plan& Plan::operator=(Plan&&) noexcept = default;
int Plan::levels() const { return static_cast<int>(kernel_->levels.size()); }

Plan::Plan(const Mesh& cage, const Options& options, int levels, int64_t maxBytes)
    : options_(options), numBase_(cage.numVertices()), kernel_(std::make_unique<Kernel>()) {
  checkRequest(cage, options, levels, maxBytes, Footprint::AllLevels);
  Level base = buildBaseLevel(cage, options);
  if (levels == 0) {
    mesh_ = cage;
    return;
  }
  Refined r = refineLevels(std::move(base), cage.points(), options, levels, &kernel_->levels);
  kernel_->last.parentCrease = r.last.parentCrease;
  mesh_ = toMesh(std::move(r.last), std::move(r.points));
  mesh_.tags() = cage.tags();
}

void Plan::refine(const double* in, int64_t width, double* out) const {
  if (width <= 0) throw std::invalid_argument("refine: width must be positive");
  if (kernel_->levels.empty()) {
    std::copy(in, in + numBase_ * width, out);
    return;
  }
  std::unique_lock<std::mutex> lock(kernel_->scratchMutex, std::try_to_lock);
  std::vector<double> ownA, ownB;
  std::vector<double>& a = lock.owns_lock() ? kernel_->scratchA : ownA;
  std::vector<double>& b = lock.owns_lock() ? kernel_->scratchB : ownB;
  const double* src = in;
  // progress=: rows refined, level by level
  core::progressAddTotal(numVertices() + refinedRows(kernel_->levels));
  for (size_t l = 0; l < kernel_->levels.size(); ++l) {
    const bool isLast = l + 1 == kernel_->levels.size();
    const Level& child = isLast ? kernel_->last : kernel_->levels[l + 1];
    const int64_t n = isLast ? numVertices() : kernel_->levels[l + 1].numVertices;
    double* dst;
    if (isLast) {
      dst = out;
    } else {
      if (b.size() < static_cast<size_t>(n * width)) b.resize(static_cast<size_t>(n * width));
      dst = b.data();
    }
    interpolate(kernel_->levels[l], child, options_, src, dst, static_cast<int>(width));
    core::progressAdvance(n);
    if (!isLast) {
      a.swap(b);
      src = a.data();
    }
  }
}

std::vector<double> Plan::refine(const std::vector<double>& in, int64_t width) const {
  if (width <= 0 || static_cast<int64_t>(in.size()) != numBase_ * width)
    throw std::invalid_argument("refine: expected " + std::to_string(numBase_) + " rows of " +
                                std::to_string(width) + " values");
  std::vector<double> out(static_cast<size_t>(numVertices() * width));
  refine(in.data(), width, out.data());
  return out;
}

namespace {

using Row = std::vector<std::pair<int32_t, double>>;

void merge(Row& r) {
  std::sort(r.begin(), r.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  size_t k = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    if (k > 0 && r[k - 1].first == r[i].first) {
      r[k - 1].second += r[i].second;
    } else {
      r[k++] = r[i];
    }
  }
  r.resize(k);
}

// Rows of (column, weight) pairs, in order, as a CSR matrix with `cols` columns.
SparseMatrix packRows(const std::vector<Row>& rows, int64_t cols) {
  SparseMatrix m;
  m.rows = static_cast<int64_t>(rows.size()), m.cols = cols;
  m.rowOffsets.assign(rows.size() + 1, 0);
  for (size_t i = 0; i < rows.size(); ++i) m.rowOffsets[i + 1] = m.rowOffsets[i] + rows[i].size();
  m.columns.resize(m.rowOffsets.back());
  m.weights.resize(m.rowOffsets.back());
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t k = 0; k < rows[i].size(); ++k) {
      m.columns[m.rowOffsets[i] + k] = rows[i][k].first;
      m.weights[m.rowOffsets[i] + k] = rows[i][k].second;
    }
  return m;
}

// One level's matrix (child vertices by parent vertices), face points expanded into their
// vertices. Same masks as interpolate().
SparseMatrix buildLevelMatrix(const Level& P, const std::vector<uint8_t>& parentCrease, const Options& o) {
  const bool loop = o.scheme == Scheme::Loop, bilinear = o.scheme == Scheme::Bilinear;
  const int32_t fBase = P.numVertices, eBase = firstChildOfEdges(P, o.scheme);
  const int32_t nChild = eBase + P.numEdges;
  std::vector<uint8_t> crease(P.numEdges, 0);
  for (size_t i = 0; i < P.sharpEdges.size(); ++i) crease[P.sharpEdges[i]] = parentCrease[i];
  std::vector<Row> rows(nChild);
  auto addFace = [&](Row& r, int32_t f, double w) {
    const int32_t b = P.faceBegin(f), n = P.faceLength(f);
    for (int32_t i = 0; i < n; ++i) r.emplace_back(P.cornerVert[b + i], w / n);
  };
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nChild, 256),
                    [&](const tbb::blocked_range<int32_t>& range) {
    VertexStencil st;
    for (int32_t i = range.begin(); i < range.end(); ++i) {
      Row& r = rows[i];
      if (i >= eBase) {  // edge point
        const int32_t e = i - eBase;
        const int32_t a = P.edgeVerts[2 * e], b = P.edgeVerts[2 * e + 1];
        if (bilinear) {
          r = {{a, 0.5}, {b, 0.5}};
        } else {
          const int32_t c = P.edgeCorner[e], t = P.cornerTwin[c];
          const float s = P.edgeSharpness[e];
          const bool childCrease = s > 0.0f && crease[e];
          const int32_t f0 = P.faceOf(c), f1 = t < 0 ? -1 : P.faceOf(t);
          const rules::EdgeMask m =
              rules::edgeMask(o, s, childCrease, t < 0 ? 1 : 2, P.faceLength(f0),
                              f1 < 0 ? 0 : P.faceLength(f1));
          r = {{a, m.v0}, {b, m.v1}};
          if (m.numFaces >= 1) {
            if (loop) r.emplace_back(P.cornerVert[P.prev(c)], m.f0);
            else addFace(r, f0, m.f0);
          }
          if (m.numFaces >= 2) {
            if (loop) r.emplace_back(P.cornerVert[P.prev(t)], m.f1);
            else addFace(r, f1, m.f1);
          }
        }
      } else if (i >= fBase) {  // face point
        addFace(r, i - fBase, 1.0);
      } else {  // vertex point
        const int32_t v = i;
        const rules::Rule pRule = static_cast<rules::Rule>(P.vertRule[v]);
        if (bilinear || (pRule == rules::kRuleCorner && rules::decrement(P.vertSharpness[v]) > 0.0f)) {
          r = {{v, 1.0}};
        } else {
          vertexStencil(P, o, v, st);
          const rules::VertexMaskOut& m = st.mask;
          r.emplace_back(v, m.v);
          if (m.hasEdges)
            for (size_t k = 0; k < st.edges.size(); ++k) {
              const int32_t a = P.edgeVerts[2 * st.edges[k]];
              r.emplace_back(a == v ? P.edgeVerts[2 * st.edges[k] + 1] : a, st.edgeWeights[k]);
            }
          if (m.hasFaces && !loop)
            for (size_t k = 0; k < st.corners.size(); ++k)
              addFace(r, P.faceOf(st.corners[k]), st.faceWeights[k]);
        }
      }
      merge(r);
    }
  });
  return packRows(rows, P.numVertices);
}

}  // namespace

SparseMatrix Plan::levelMatrix(int level) const {
  if (level < 0 || level >= static_cast<int>(kernel_->levels.size()))
    throw std::invalid_argument("level: expected 0.." + std::to_string(kernel_->levels.size() - 1) +
                                ", got " + std::to_string(level));
  const size_t l = static_cast<size_t>(level);
  const std::vector<uint8_t>& crease =
      l + 1 == kernel_->levels.size() ? kernel_->last.parentCrease : kernel_->levels[l + 1].parentCrease;
  return buildLevelMatrix(kernel_->levels[l], crease, options_);
}

SparseMatrix Plan::matrix() const {
  // Start from the identity and multiply by each level's matrix.
  SparseMatrix acc;
  acc.rows = acc.cols = numBase_;
  acc.rowOffsets.resize(numBase_ + 1);
  acc.columns.resize(numBase_);
  acc.weights.assign(numBase_, 1.0);
  for (int64_t i = 0; i <= numBase_; ++i) acc.rowOffsets[i] = i;
  for (int64_t i = 0; i < numBase_; ++i) acc.columns[i] = static_cast<int32_t>(i);
  // progress=: rows built, level by level
  core::progressAddTotal(numVertices() + refinedRows(kernel_->levels));
  for (size_t l = 0; l < kernel_->levels.size(); ++l) {
    core::pollInterrupt();
    const SparseMatrix m = levelMatrix(static_cast<int>(l));
    const int64_t rows = m.rows;
    std::vector<Row> out(rows);
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows, 256),
                      [&](const tbb::blocked_range<int64_t>& range) {
      core::pollInterrupt();  // Ctrl-C: per block
      for (int64_t i = range.begin(); i < range.end(); ++i) {
        Row& r = out[i];
        for (int64_t k = m.rowOffsets[i]; k < m.rowOffsets[i + 1]; ++k) {
          const int32_t j = m.columns[k];
          for (int64_t q = acc.rowOffsets[j]; q < acc.rowOffsets[j + 1]; ++q)
            r.emplace_back(acc.columns[q], m.weights[k] * acc.weights[q]);
        }
        merge(r);
      }
    });
    acc = packRows(out, numBase_);
    core::progressAdvance(rows);
  }
  return acc;
}

}  // namespace lisse::subdiv
