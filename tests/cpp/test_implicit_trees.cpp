// Region trees, exact area sums and the 4-8 curve method of lisse::implicit against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/exact_sum.hpp"
#include "lisse/implicit/region_tree.hpp"

using namespace lisse::implicit;

namespace {

// A random 2^k x 2^k image of blocks (so that the tree has leaves of several sizes).
std::vector<uint8_t> blocks(std::mt19937& rng, int k) {
  const int n = 1 << k;
  std::vector<uint8_t> img(n * n, 0);
  for (int b = 0; b < 8; ++b) {
    const int lv = std::uniform_int_distribution<int>(0, k - 1)(rng), s = n >> lv;
    const int i0 = std::uniform_int_distribution<int>(0, (1 << lv) - 1)(rng) * s;
    const int j0 = std::uniform_int_distribution<int>(0, (1 << lv) - 1)(rng) * s;
    const uint8_t v = rng() & 1;
    for (int i = i0; i < i0 + s; ++i)
      for (int j = j0; j < j0 + s; ++j) img[i * n + j] = v;
  }
  for (auto& p : img) p ^= (rng() % 40) == 0;
  return img;
}

}  // namespace

TEST(RegionTree, QuadtreeMatchesItsImage) {
  std::mt19937 rng(3);
  const double box[4] = {0, 1, 0, 1};
  for (int trial = 0; trial < 5; ++trial) {
    const int k = 5, n = 1 << k;
    std::vector<uint8_t> img = blocks(rng, k);
    RegionTree t = RegionTree::fromImage(img.data(), 2, n, TreeKind::Quadtree, box);
    EXPECT_EQ(t.toImage(k), img);
    EXPECT_EQ(RegionTree(t.df(), TreeKind::Quadtree, 2, box).df(), t.df());
    const int64_t black = std::count(img.begin(), img.end(), 1);
    // the count at the tree's finest level, scaled to the image's: count / 2^E = black / n^2
    EXPECT_TRUE((t.blackCount() << (2 * k)) ==
                (static_cast<unsigned __int128>(black) << t.countExponent()));
    EXPECT_DOUBLE_EQ(t.measure(), double(black) / (n * n));
    // locate: the leaf holding a pixel centre has the pixel's colour
    const int64_t L = t.leafCount();
    std::vector<char> sym(L);
    std::vector<double> lo(2 * L), hi(2 * L);
    std::vector<int32_t> lev(L);
    t.leaves(sym.data(), lo.data(), hi.data(), lev.data());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double p[2] = {(i + 0.5) / n, (j + 0.5) / n};
        const int64_t l = t.locate(p);
        ASSERT_GE(l, 0);
        EXPECT_EQ(sym[l] == 'B', img[i * n + j] == 1);
      }
    // neighbours against every pair of leaves
    for (int64_t a = 0; a < L; ++a)
      for (int axis = 0; axis < 2; ++axis)
        for (int side : {-1, 1}) {
          std::vector<int64_t> want;
          const int o = 1 - axis;
          for (int64_t b = 0; b < L; ++b) {
            const bool touch = side > 0 ? lo[2 * b + axis] == hi[2 * a + axis]
                                        : hi[2 * b + axis] == lo[2 * a + axis];
            if (b != a && touch && lo[2 * b + o] < hi[2 * a + o] && hi[2 * b + o] > lo[2 * a + o])
              want.push_back(b);
          }
          EXPECT_EQ(t.neighbours(a, axis, side), want);
        }
  }
}

TEST(RegionTree, UnionIntersectionAndErrors) {
  std::mt19937 rng(4);
  const double box[4] = {-1, 2, 0, 3};
  const int k = 4, n = 1 << k;
  std::vector<uint8_t> a = blocks(rng, k), b = blocks(rng, k), u(n * n), x(n * n);
  for (int i = 0; i < n * n; ++i) u[i] = a[i] | b[i], x[i] = a[i] & b[i];
  for (TreeKind kind : {TreeKind::Quadtree, TreeKind::Bintree}) {
    RegionTree ta = RegionTree::fromImage(a.data(), 2, n, kind, box);
    RegionTree tb = RegionTree::fromImage(b.data(), 2, n, kind, box);
    const int level = kind == TreeKind::Quadtree ? k : 2 * k;
    EXPECT_EQ(ta.unite(tb).toImage(level), u);
    EXPECT_EQ(ta.intersect(tb).toImage(level), x);
    EXPECT_EQ(ta.unite(tb).df(), RegionTree::fromImage(u.data(), 2, n, kind, box).df());
  }
  EXPECT_THROW(RegionTree("GBQWW", TreeKind::Quadtree, 2, box), std::invalid_argument);
  EXPECT_THROW(RegionTree("GBW", TreeKind::Quadtree, 2, box), std::invalid_argument);
  EXPECT_THROW(RegionTree(std::string(41, 'G'), TreeKind::Quadtree, 2, box),
               std::invalid_argument);  // deeper than 40 splits per axis, refused while parsing
}

TEST(ExactSum, BoxAreasCancelExactly) {
  // areas that no double sum keeps: 1e30 + tiny - 1e30
  ExactSum s;
  const double big[4] = {0, 1e15, 0, 1e15}, tiny[4] = {0, 1e-200, 0, 1e-100};
  s.addBox(big);
  s.addBox(tiny);
  s.addProduct(-1e15, 1e15);
  // what remains is 1e-300 exactly as the product of the two doubles
  ExactSum t;
  t.addProduct(1e-200, 1e-100);
  EXPECT_EQ(s.positive().size(), t.positive().size());
  std::vector<uint64_t> diff(s.positive());
  // s = P - N with N = 1e30 exactly and P = 1e30 + tiny: compare P - N limb-wise to t
  unsigned __int128 borrow = 0;
  for (size_t i = 0; i < diff.size(); ++i) {
    const unsigned __int128 sub = static_cast<unsigned __int128>(s.negative()[i]) + borrow;
    const unsigned __int128 have = diff[i];
    diff[i] = static_cast<uint64_t>(have - sub);
    borrow = have < sub;
  }
  EXPECT_EQ(borrow, 0u);
  EXPECT_EQ(diff, t.positive());
}

TEST(FourEight, CircleIsOneClosedChainWithFewEvaluations) {
  auto tape = compile("x^2 + y^2 - 1", "xy");
  const double box[4] = {-1.5, 1.5, -1.5, 1.5};
  CurveOptions o;
  o.method = CurveMethod::FourEight;
  o.depth = 9;
  CurveResult r = enumerateCurve(*tape, box, o);
  ASSERT_EQ(r.closed.size(), 1u);
  EXPECT_TRUE(r.closed[0]);
  const size_t V = r.vertices.size() / 2;
  for (size_t v = 0; v < V; ++v)
    EXPECT_NEAR(std::hypot(r.vertices[2 * v], r.vertices[2 * v + 1]), 1.0, 3.0 / 512);
  EXPECT_LT(r.stats.pointEvals + r.stats.intervalEvals, 513 * 513 / 4);
  EXPECT_EQ(r.triangles.size(), 6 * r.cellClass.size());
}
