// Region trees (quadtrees / octrees / bintrees) as DF-expressions with preorder skip pointers.
#include "lisse/implicit/region_tree.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lisse/core/memory.hpp"
#include "lisse/implicit/eval.hpp"

namespace lisse::implicit {
namespace {

bool isLeafSymbol(char c) { return c == 'B' || c == 'W' || c == 'X' || c == 'U'; }

void checkBox(const double* box, int dims) {
  for (int a = 0; a < dims; ++a) {
    const double lo = box[2 * a], hi = box[2 * a + 1];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi) || !std::isfinite(hi - lo))
      throw std::invalid_argument("box: axis " + std::to_string(a) +
                                  " needs finite bounds min < max");
  }
}

void checkDims(int dims) {
  if (dims < 1 || dims > 3)
    throw std::invalid_argument("dims: expected 1..3, got " + std::to_string(dims));
}

}  // namespace

int RegionTree::splits(int level, int axis) const {
  return kind_ == TreeKind::Quadtree ? level : (level + dims_ - 1 - axis) / dims_;
}

int64_t RegionTree::child(int64_t node, int c) const {
  int64_t k = node + 1;
  for (int i = 0; i < c; ++i) k = next_[k];
  return k;
}

double RegionTree::coord(int axis, int64_t index, int level) const {
  const int R = splits(depth_, axis), s = splits(level, axis);
  return lattice(box_[2 * axis], box_[2 * axis + 1], index << (R - s), int64_t(1) << R);
}

RegionTree::RegionTree(std::string_view df, TreeKind kind, int dims, const double* box)
    : df_(df), kind_(kind), dims_(dims) {
  checkDims(dims);
  checkBox(box, dims);
  std::copy(box, box + 2 * dims, box_);
  const int64_t n = static_cast<int64_t>(df.size());
  core::checkMemory(core::saturatingMul(n, 16 + 9 + 8 * dims),
                    "df: a tree of " + std::to_string(n) + " nodes");
  next_.assign(n, 0);
  leafRank_.assign(n, -1);
  struct Frame {
    int64_t node;
    int level, next;  // next: the child to open next
    int64_t index[3];
  };
  std::vector<Frame> stack;
  int64_t pos = 0;
  auto open = [&](int level, const int64_t* index) {
    if (pos >= n) throw std::invalid_argument("df: truncated DF-expression");
    const char c = df[pos];
    const int64_t node = pos++;
    if (isLeafSymbol(c)) {
      leafRank_[node] = leafCount();
      leafNode_.push_back(node);
      leafLevel_.push_back(static_cast<uint8_t>(level));
      leafIndex_.insert(leafIndex_.end(), index, index + dims_);
      next_[node] = node + 1;
      depth_ = std::max(depth_, level);
    } else if (c == 'G') {
      for (int a = 0; a < dims_; ++a)
        if (splits(level + 1, a) > kMaxAxisSplits)
          throw std::invalid_argument("df: deeper than " + std::to_string(kMaxAxisSplits) +
                                      " splits per axis at position " + std::to_string(node));
      Frame f{node, level, 0, {0, 0, 0}};
      std::copy(index, index + dims_, f.index);
      stack.push_back(f);
    } else {
      throw std::invalid_argument(std::string("df: unknown symbol '") + c + "' at position " +
                                  std::to_string(node));
    }
  };
  const int64_t zero[3] = {0, 0, 0};
  open(0, zero);
  while (!stack.empty()) {
    Frame f = stack.back();
    if (f.next == arity()) {
      next_[f.node] = pos;
      stack.pop_back();
      continue;
    }
    const int c = stack.back().next++;
    int64_t index[3] = {f.index[0], f.index[1], f.index[2]};
    if (kind_ == TreeKind::Quadtree) {
      for (int a = 0; a < dims_; ++a) index[a] = 2 * index[a] + ((c >> a) & 1);
    } else {
      const int a = f.level % dims_;
      index[a] = 2 * index[a] + c;
    }
    open(f.level + 1, index);
  }
  if (pos != n)
    throw std::invalid_argument("df: trailing symbols after position " + std::to_string(pos));
}

RegionTree RegionTree::fromImage(const uint8_t* image, int dims, int64_t n, TreeKind kind,
                                 const double* box) {
  checkDims(dims);
  if (n < 1 || (n & (n - 1)))
    throw std::invalid_argument("image: expected 2^k cells on every axis, got " +
                                std::to_string(n));
  int k = 0;
  while ((int64_t(1) << k) < n) ++k;
  if (k > kMaxAxisSplits)
    throw std::invalid_argument("image: more than 2^" + std::to_string(kMaxAxisSplits) +
                                " cells per axis");
  const int levels = kind == TreeKind::Quadtree ? k : k * dims;
  const int arity = kind == TreeKind::Quadtree ? 1 << dims : 2;
  std::string out;
  // Depth-first over the levels (depth <= 120): a node whose children all came out as the
  // same B or W leaf is rewound to that leaf.
  struct Builder {
    const uint8_t* image;
    int dims, levels, arity;
    int64_t n;
    TreeKind kind;
    std::string& out;
    char build(int level, const int64_t* index) {
      if (level == levels) {
        int64_t at = 0;
        for (int a = 0; a < dims; ++a) at = at * n + index[a];
        const char s = image[at] ? 'B' : 'W';
        out += s;
        return s;
      }
      const size_t at = out.size();
      out += 'G';
      char first = 0;
      bool same = true;
      for (int c = 0; c < arity; ++c) {
        int64_t ci[3] = {index[0], index[1], index[2]};
        if (kind == TreeKind::Quadtree) {
          for (int a = 0; a < dims; ++a) ci[a] = 2 * ci[a] + ((c >> a) & 1);
        } else {
          const int a = level % dims;
          ci[a] = 2 * ci[a] + c;
        }
        const char r = build(level + 1, ci);
        if (c == 0) first = r;
        else if (r != first) same = false;
      }
      if (same && first) {
        out.resize(at);
        out += first;
        return first;
      }
      return 0;
    }
  };
  const int64_t zero[3] = {0, 0, 0};
  Builder{image, dims, levels, arity, n, kind, out}.build(0, zero);
  return RegionTree(out, kind, dims, box);
}

void RegionTree::leaf(int64_t l, char* symbol, double* lo, double* hi, int32_t* level) const {
  if (l < 0 || l >= leafCount())
    throw std::invalid_argument("leaf: expected 0.." + std::to_string(leafCount() - 1) +
                                ", got " + std::to_string(l));
  const int lev = leafLevel_[l];
  if (symbol) *symbol = df_[leafNode_[l]];
  if (level) *level = lev;
  for (int a = 0; a < dims_; ++a) {
    const int64_t i = leafIndex_[l * dims_ + a];
    if (lo) lo[a] = coord(a, i, lev);
    if (hi) hi[a] = coord(a, i + 1, lev);
  }
}

void RegionTree::leaves(char* symbols, double* lo, double* hi, int32_t* level) const {
  for (int64_t l = 0; l < leafCount(); ++l)
    leaf(l, symbols ? symbols + l : nullptr, lo ? lo + l * dims_ : nullptr,
         hi ? hi + l * dims_ : nullptr, level ? level + l : nullptr);
}

int64_t RegionTree::locate(const double* p) const {
  for (int a = 0; a < dims_; ++a)
    if (!(p[a] >= box_[2 * a] && p[a] <= box_[2 * a + 1])) return -1;  // NaN too
  int64_t node = 0, index[3] = {0, 0, 0};
  int level = 0;
  while (leafRank_[node] < 0) {
    int c = 0;
    for (int a = 0; a < dims_; ++a) {
      if (kind_ == TreeKind::Bintree && a != level % dims_) continue;
      const int64_t upper = p[a] >= coord(a, 2 * index[a] + 1, level + 1);
      index[a] = 2 * index[a] + upper;
      c |= static_cast<int>(upper) << (kind_ == TreeKind::Quadtree ? a : 0);
    }
    node = child(node, c);
    ++level;
  }
  return leafRank_[node];
}

void RegionTree::classify(const double* points, size_t n, int8_t* out) const {
  for (size_t i = 0; i < n; ++i) {
    const int64_t l = locate(points + i * dims_);
    const char s = l < 0 ? 'U' : df_[leafNode_[l]];
    out[i] = s == 'B' ? -1 : s == 'W' ? 1 : 0;
  }
}

std::vector<int64_t> RegionTree::neighbours(int64_t leaf, int axis, int side) const {
  if (leaf < 0 || leaf >= leafCount())
    throw std::invalid_argument("leaf: expected 0.." + std::to_string(leafCount() - 1) +
                                ", got " + std::to_string(leaf));
  if (axis < 0 || axis >= dims_)
    throw std::invalid_argument("axis: expected 0.." + std::to_string(dims_ - 1));
  if (side != -1 && side != 1) throw std::invalid_argument("side: expected -1 or +1");
  const int L = leafLevel_[leaf];
  int64_t target[3];
  std::copy(&leafIndex_[leaf * dims_], &leafIndex_[leaf * dims_] + dims_, target);
  target[axis] += side;
  if (target[axis] < 0 || target[axis] >= (int64_t(1) << splits(L, axis))) return {};
  // Down from the root to the cell of the leaf's size across the face (or a larger leaf).
  int64_t node = 0;
  int level = 0;
  while (level < L && leafRank_[node] < 0) {
    int c = 0;
    for (int a = 0; a < dims_; ++a) {
      if (kind_ == TreeKind::Bintree && a != level % dims_) continue;
      const int bit = static_cast<int>((target[a] >> (splits(L, a) - splits(level, a) - 1)) & 1);
      c |= bit << (kind_ == TreeKind::Quadtree ? a : 0);
    }
    node = child(node, c);
    ++level;
  }
  if (leafRank_[node] >= 0) return {leafRank_[node]};
  // Its leaves on the face towards `leaf`, in preorder (children pushed in reverse).
  const int faceBit = side > 0 ? 0 : 1;
  std::vector<int64_t> out;
  std::vector<std::pair<int64_t, int>> stack{{node, level}};
  while (!stack.empty()) {
    auto [k, lev] = stack.back();
    stack.pop_back();
    if (leafRank_[k] >= 0) {
      out.push_back(leafRank_[k]);
      continue;
    }
    const bool splitsAxis = kind_ == TreeKind::Quadtree || lev % dims_ == axis;
    for (int c = arity() - 1; c >= 0; --c) {
      const int bit = kind_ == TreeKind::Quadtree ? (c >> axis) & 1 : c;
      if (splitsAxis && bit != faceBit) continue;
      stack.push_back({child(k, c), lev + 1});
    }
  }
  return out;
}

std::vector<uint8_t> RegionTree::toImage(int level) const {
  if (level < 0) throw std::invalid_argument("level: expected >= 0");
  const int p = kind_ == TreeKind::Quadtree ? level : level / dims_;
  if (p > kMaxAxisSplits) throw std::invalid_argument("level: the tree is finer than " +
                                                      std::to_string(level));
  int64_t total = 1;
  for (int a = 0; a < dims_; ++a) total = core::saturatingMul(total, int64_t(1) << p);
  core::checkMemory(total, "level: an image of 2^" + std::to_string(p) + " cells per axis");
  std::vector<uint8_t> img(static_cast<size_t>(total), 0);
  const int64_t n = int64_t(1) << p;
  for (int64_t l = 0; l < leafCount(); ++l) {
    const char s = df_[leafNode_[l]];
    const uint8_t v = s == 'W' ? 0 : s == 'B' ? 1 : s == 'X' ? 2 : 3;
    int64_t a0[3] = {0, 0, 0}, a1[3] = {1, 1, 1};
    for (int a = 0; a < dims_; ++a) {
      const int sp = splits(leafLevel_[l], a);
      if (sp > p) throw std::invalid_argument("level: the tree is finer than " +
                                              std::to_string(level));
      a0[a] = leafIndex_[l * dims_ + a] << (p - sp);
      a1[a] = (leafIndex_[l * dims_ + a] + 1) << (p - sp);
    }
    const int64_t n1 = dims_ > 1 ? n : 1, n2 = dims_ > 2 ? n : 1;
    for (int64_t i = a0[0]; i < a1[0]; ++i)
      for (int64_t j = a0[1]; j < a1[1]; ++j)
        std::fill(&img[(i * n1 + j) * n2 + a0[2]], &img[(i * n1 + j) * n2 + a1[2] - 1] + 1, v);
  }
  return img;
}

int RegionTree::countExponent() const {
  return kind_ == TreeKind::Quadtree ? dims_ * depth_ : depth_;
}

unsigned __int128 RegionTree::blackCount() const {
  const int E = countExponent();
  unsigned __int128 count = 0;
  for (int64_t l = 0; l < leafCount(); ++l)
    if (df_[leafNode_[l]] == 'B') {
      const int lev = leafLevel_[l];
      count += static_cast<unsigned __int128>(1)
               << (E - (kind_ == TreeKind::Quadtree ? dims_ * lev : lev));
    }
  return count;
}

double RegionTree::measure() const {
  double m = std::ldexp(static_cast<double>(blackCount()), -countExponent());
  for (int a = 0; a < dims_; ++a) m *= box_[2 * a + 1] - box_[2 * a];
  return m;
}

void RegionTree::centroid(double* out) const {
  double w = 0, c[3] = {0, 0, 0};
  for (int64_t l = 0; l < leafCount(); ++l) {
    if (df_[leafNode_[l]] != 'B') continue;
    const int lev = leafLevel_[l];
    const double wl = std::ldexp(1.0, -(kind_ == TreeKind::Quadtree ? dims_ * lev : lev));
    w += wl;
    for (int a = 0; a < dims_; ++a) {
      const int64_t i = leafIndex_[l * dims_ + a];
      c[a] += wl * 0.5 * (coord(a, i, lev) + coord(a, i + 1, lev));
    }
  }
  for (int a = 0; a < dims_; ++a) out[a] = w > 0 ? c[a] / w : std::nan("");
}

RegionTree RegionTree::combine(const RegionTree& o, bool unite) const {
  bool same = o.kind_ == kind_ && o.dims_ == dims_;
  for (int a = 0; same && a < 2 * dims_; ++a) same = o.box_[a] == box_[a];
  if (!same) throw std::invalid_argument("other: trees must be of the same kind, dimension and box");
  std::string out;
  // node -1: a leaf of symbol s repeated over the other tree's subdivision (depth bounded by
  // the deeper tree's, <= 120 levels)
  struct Merge {
    const RegionTree &A, &B;
    bool unite;
    std::string& out;
    void rec(int64_t a, char sa, int64_t b, char sb) {
      const char ca = a >= 0 ? A.df_[a] : sa, cb = b >= 0 ? B.df_[b] : sb;
      const bool la = ca != 'G', lb = cb != 'G';
      const char absorbing = unite ? 'B' : 'W';
      if (la && lb) {
        out += unite ? (ca == 'B' || cb == 'B' ? 'B' : 'W') : (ca == 'B' && cb == 'B' ? 'B' : 'W');
        return;
      }
      if ((la && ca == absorbing) || (lb && cb == absorbing)) {
        out += absorbing;
        return;
      }
      const size_t at = out.size();
      out += 'G';
      const int arity = A.arity();
      for (int c = 0; c < arity; ++c)
        rec(la ? -1 : A.child(a, c), ca, lb ? -1 : B.child(b, c), cb);
      const char first = out[at + 1];
      if (out.size() == at + 1 + arity && (first == 'B' || first == 'W') &&
          std::all_of(out.begin() + at + 1, out.end(), [&](char q) { return q == first; })) {
        out.resize(at);
        out += first;
      }
    }
  };
  Merge{*this, o, unite, out}.rec(0, 0, 0, 0);
  return RegionTree(out, kind_, dims_, box_);
}

RegionTree RegionTree::unite(const RegionTree& o) const { return combine(o, true); }
RegionTree RegionTree::intersect(const RegionTree& o) const { return combine(o, false); }

}  // namespace lisse::implicit
