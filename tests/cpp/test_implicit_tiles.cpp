// The tiled, vectorised point evaluators (evalPoints, GridEvaluator::plane and ::points, evalGrid)
// against a plain scalar interpreter of the tape written here from the operations' definitions,
// bit for bit, for every opcode, with operands of every kind a grid tile sees (registers, lines
// along x, values per row and per plane, constants) and edge values among the coordinates:
// NaN, +-inf, +-0.0, subnormals, the largest doubles, poles of tan and 1 / x (a NaN equals any
// NaN: see sameBits).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "lisse/implicit/eval.hpp"

using namespace lisse::implicit;

namespace {

// Equal bits, or both NaN: which NaN an operation on NaN operands returns (sign, payload) is left
// open by IEEE 754 (6.2.3), and a compiler may swap the operands of x + y or x * y, which picks
// the other one; no operation of the tape lets a NaN's bits change a value that is not NaN.
bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

// The definition of each operation in round-to-nearest doubles (tape.hpp): min / max return the
// second operand only when it is strictly smaller / larger or NaN (an undefined operand makes
// them undefined); a ^ n for an integer n >= 2 by
// binary powering (r *= b for each set bit of n, b squared in between), not std::pow.
double reference(const Tape& t, const double* p) {
  const auto& cl = t.clauses();
  std::vector<double> v(cl.size());
  for (size_t k = 0; k < cl.size(); ++k) {
    const Clause& c = cl[k];
    const double a = c.op == Op::Const || c.op == Op::Var ? 0.0 : v[c.a];
    const double b = isUnary(c.op) || c.op == Op::Const || c.op == Op::Var ? 0.0 : v[c.b];
    double r = 0;
    switch (c.op) {
      case Op::Const: r = t.constValue()[c.a]; break;
      case Op::Var: r = p[c.a]; break;
      case Op::Add: r = a + b; break;
      case Op::Sub: r = a - b; break;
      case Op::Mul: r = a * b; break;
      case Op::Div: r = a / b; break;
      case Op::Neg: r = -a; break;
      case Op::Square: r = a * a; break;
      case Op::Sqrt: r = std::sqrt(a); break;
      case Op::Exp: r = std::exp(a); break;
      case Op::Log: r = std::log(a); break;
      case Op::Sin: r = std::sin(a); break;
      case Op::Cos: r = std::cos(a); break;
      case Op::Tan: r = std::tan(a); break;
      case Op::Abs: r = std::fabs(a); break;
      case Op::Min: r = b < a || b != b ? b : a; break;
      case Op::Max: r = b > a || b != b ? b : a; break;
      case Op::PowInt: {
        double base = a;
        r = 1.0;
        for (int n = c.b; n; n >>= 1) {
          if (n & 1) r *= base;
          if (n > 1) base *= base;
        }
        break;
      }
      case Op::Pow: r = std::pow(a, b); break;
    }
    v[k] = r;
  }
  return v.back();
}

// Coordinates: edge values first, then ordinary ones.
std::vector<double> coordinates(size_t n, std::mt19937& rng) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v = {std::numeric_limits<double>::quiet_NaN(),
                           inf, -inf, 0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308,
                           std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                           1.0, -1.0, 0.5, 2.0, 1e-300, 1e300, 1.5707963267948966, 710.0, -745.5};
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  while (v.size() < n) v.push_back(u(rng));
  v.resize(n);
  return v;
}

// One expression per opcode and operand arrangement: a is a full (x, y, z) clause, a line along x
// (x*z), a value per row (y) or per plane (z), a constant; the hoisted xy clause too.
std::vector<std::string> expressions() {
  const char* operands[][2] = {
      {"x*y*z", "sin(x*y*z)"}, {"x*y*z", "x"}, {"y", "x*y*z"}, {"x*y", "z"}, {"z", "x*y"},
      {"x*z", "y"},           {"y*z", "x"},   {"x", "y"},     {"x*y*z", "0.5"}, {"0.5", "x*y*z"},
      {"x*y*z", "x*y*z"},  // the same register twice
  };
  std::vector<std::string> out;
  const char* binaries[] = {"+", "-", "*", "/"};
  const char* functions[] = {"min", "max", "pow"};
  for (auto& o : operands) {
    for (const char* b : binaries) out.push_back(std::string("(") + o[0] + ")" + b + "(" + o[1] + ")");
    for (const char* f : functions) out.push_back(std::string(f) + "(" + o[0] + ", " + o[1] + ")");
  }
  const char* unaries[] = {"-(@)", "sqrt(@)", "exp(@)", "log(@)", "sin(@)", "cos(@)",
                           "tan(@)", "abs(@)", "(@)^2", "(@)^3", "(@)^7", "(@)^-2", "(@)^2.5"};
  for (const char* u : unaries)
    for (const char* a : {"x*y*z", "x + y*z", "x*y - z"}) {
      std::string e = u;
      e.replace(e.find('@'), 1, a);
      out.push_back(e);
      out.push_back("(" + e + ") * z");
    }
  return out;
}

// Random trees over every operation (long tapes: registers are reused across many steps).
std::string randomTree(std::mt19937& rng, int depth) {
  const char* leaves[] = {"x", "y", "z", "0.75", "-1.25"};
  if (depth == 0 || rng() % 5 == 0) return leaves[rng() % 5];
  const std::string a = randomTree(rng, depth - 1), b = randomTree(rng, depth - 1);
  switch (rng() % 14) {
    case 0: return "(" + a + " + " + b + ")";
    case 1: return "(" + a + " - " + b + ")";
    case 2: return "(" + a + " * " + b + ")";
    case 3: return "(" + a + " / " + b + ")";
    case 4: return "min(" + a + ", " + b + ")";
    case 5: return "max(" + a + ", " + b + ")";
    case 6: return "sqrt(" + a + ")";
    case 7: return "abs(" + a + ")";
    case 8: return "(" + a + ")^2";
    case 9: return "(" + a + ")^3";
    case 10: return "-(" + a + ")";
    case 11: return "sin(" + a + ")";
    case 12: return "exp(" + a + ")";
    default: return "log(" + a + ")";
  }
}

void checkAllPaths(const std::string& e, std::mt19937& rng) {
  const TapePtr tape = compile(e, "xyz");
  // a grid whose rows need several tiles and a partial one (x) and few rows (y)
  const std::vector<double> xs = coordinates(131, rng), ys = coordinates(23, rng);
  const std::vector<double> zs = {std::numeric_limits<double>::quiet_NaN(), -0.0, 0.3,
                                  std::numeric_limits<double>::infinity(), -2.5};
  const size_t nx = xs.size(), ny = ys.size(), P = nx * ny;
  const GridEvaluator ev(*tape, xs.data(), nx, ys.data(), ny);
  ASSERT_EQ(ev.tile() % 4, 0u);
  GridEvaluator::Scratch scratch;
  std::vector<double> grid(P * zs.size());
  evalGrid(*tape, xs.data(), nx, ys.data(), ny, zs.data(), zs.size(), grid.data());
  std::vector<double> pts, plane(P);
  for (size_t k = 0; k < zs.size(); ++k) {
    ev.plane(zs[k], plane.data(), scratch);
    std::vector<int64_t> index;
    for (size_t q = 0; q < P; ++q)
      if (rng() % 4 == 0) index.push_back(static_cast<int64_t>(q));
    std::vector<double> some(index.size());
    ev.points(zs[k], index.data(), index.size(), some.data(), scratch);
    size_t t = 0;
    for (size_t j = 0; j < ny; ++j)
      for (size_t i = 0; i < nx; ++i) {
        const double p[3] = {xs[i], ys[j], zs[k]};
        const double want = reference(*tape, p);
        const size_t q = j * nx + i;
        ASSERT_TRUE(sameBits(plane[q], want))
            << e << ": plane " << plane[q] << " vs " << want << " at " << p[0] << ", " << p[1]
            << ", " << p[2];
        ASSERT_TRUE(sameBits(grid[k * P + q], want)) << e << ": evalGrid at " << q;
        if (t < index.size() && static_cast<size_t>(index[t]) == q)
          ASSERT_TRUE(sameBits(some[t++], want)) << e << ": points at " << q;
        pts.insert(pts.end(), p, p + 3);
      }
  }
  // evalPoints over all of them (the parallel path), over few (one partial tile), and the value
  // of evalGradients (one clause at a time, point by point)
  const size_t n = pts.size() / 3;
  std::vector<double> v(n), few(27), g(n), grad(3 * n);
  evalPoints(*tape, pts.data(), n, v.data());
  evalPoints(*tape, pts.data() + 3 * 1000, 27, few.data());
  evalGradients(*tape, pts.data(), 1000, g.data(), grad.data());
  for (size_t q = 0; q < n; ++q) {
    const double want = reference(*tape, &pts[3 * q]);
    ASSERT_TRUE(sameBits(v[q], want)) << e << ": evalPoints " << v[q] << " vs " << want;
    if (q >= 1000 && q < 1027) ASSERT_TRUE(sameBits(few[q - 1000], want)) << e << ": few";
    if (q < 1000)
      ASSERT_TRUE(sameBits(g[q], want)) << e << ": evalGradients " << g[q] << " vs " << want << " at "
                                       << pts[3 * q] << ", " << pts[3 * q + 1] << ", " << pts[3 * q + 2];
  }
}

}  // namespace

TEST(TiledEvaluators, EveryOpcodeSameBitsAsScalarDefinition) {
  std::mt19937 rng(17);
  for (const std::string& e : expressions()) checkAllPaths(e, rng);
}

TEST(TiledEvaluators, RandomTapesSameBitsAsScalarDefinition) {
  std::mt19937 rng(29);
  for (int r = 0; r < 40; ++r) checkAllPaths(randomTree(rng, 7), rng);
}

// The edge values are really there: a NaN, an infinity and a signed zero come out of the tiles.
TEST(TiledEvaluators, EdgeValuesReachTheTiles) {
  const TapePtr tape = compile("x*y + z", "xyz");
  std::mt19937 rng(3);
  const std::vector<double> xs = coordinates(40, rng), ys = {1.0, -1.0};
  const GridEvaluator ev(*tape, xs.data(), xs.size(), ys.data(), ys.size());
  GridEvaluator::Scratch scratch;
  std::vector<double> plane(2 * xs.size());
  ev.plane(-0.0, plane.data(), scratch);
  EXPECT_TRUE(std::isnan(plane[0]));
  EXPECT_TRUE(std::isinf(plane[1]) && plane[1] > 0);
  EXPECT_TRUE(plane[3] == 0.0 && !std::signbit(plane[3]));  // 0 * 1 + -0 = +0
  EXPECT_TRUE(plane[4] == 0.0 && std::signbit(plane[4]));   // -0 * 1 + -0 = -0
}
