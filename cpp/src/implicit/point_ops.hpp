#pragma once
// The one scalar definition of every tape operation in round-to-nearest doubles, shared by all
// point evaluators (clause by clause over strided rows, the tile programs of the grids), so that
// every path gives the same bits. Compile the users with -ffp-contract=off (no FMA) and
// -fno-math-errno (sqrt without the errno branch, so its loops vectorise; same results).
#include <cmath>

#include "lisse/implicit/tape.hpp"

namespace lisse::implicit::ops {

inline double powInt(double x, int n) {
  double r = 1.0, b = x;
  while (n) {
    if (n & 1) r *= b;
    n >>= 1;
    if (n) b *= b;
  }
  return r;
}

struct Add { double operator()(double x, double y) const { return x + y; } };
struct Sub { double operator()(double x, double y) const { return x - y; } };
struct Mul { double operator()(double x, double y) const { return x * y; } };
struct Div { double operator()(double x, double y) const { return x / y; } };
// (the first operand unless the second is strictly smaller / larger, so a tie of zeros returns
// the first; a NaN operand, an undefined value such as log(-1), returns NaN either side: dropped,
// min(-2, log(x)) at x < 0 was -2, outside the interval enclosure, which covers only the points
// where every operand is defined; the interval evaluator flags a box where an operand may be
// NaN, undefined or overflowed, and then never drops that operand: interval_ops.hpp; its
// kNowhere relies on it too: a min / max with an operand NaN throughout a box is NaN there)
struct Min { double operator()(double x, double y) const { return y < x || y != y ? y : x; } };
struct Max { double operator()(double x, double y) const { return y > x || y != y ? y : x; } };
struct Pow { double operator()(double x, double y) const { return std::pow(x, y); } };
struct Neg { double operator()(double x, double) const { return -x; } };
struct Square { double operator()(double x, double) const { return x * x; } };
struct Sqrt { double operator()(double x, double) const { return std::sqrt(x); } };
struct Exp { double operator()(double x, double) const { return std::exp(x); } };
struct Log { double operator()(double x, double) const { return std::log(x); } };
struct Sin { double operator()(double x, double) const { return std::sin(x); } };
struct Cos { double operator()(double x, double) const { return std::cos(x); } };
struct Tan { double operator()(double x, double) const { return std::tan(x); } };
struct Abs { double operator()(double x, double) const { return std::fabs(x); } };
struct PowInt {
  int n;
  double operator()(double x, double) const { return powInt(x, n); }
};

/// Calls visit(functor) with the functor of `op` (unary functors ignore their second argument;
/// `n` is PowInt's exponent). Const and Var have none: nothing is called.
/// Always inlined: its loops must be compiled for the caller's target (an AVX2 clone).
template <class V>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void withOp(Op op, int n, V&& visit) {
  switch (op) {
    case Op::Add: visit(Add{}); break;
    case Op::Sub: visit(Sub{}); break;
    case Op::Mul: visit(Mul{}); break;
    case Op::Div: visit(Div{}); break;
    case Op::Min: visit(Min{}); break;
    case Op::Max: visit(Max{}); break;
    case Op::Pow: visit(Pow{}); break;
    case Op::Neg: visit(Neg{}); break;
    case Op::Square: visit(Square{}); break;
    case Op::Sqrt: visit(Sqrt{}); break;
    case Op::Exp: visit(Exp{}); break;
    case Op::Log: visit(Log{}); break;
    case Op::Sin: visit(Sin{}); break;
    case Op::Cos: visit(Cos{}); break;
    case Op::Tan: visit(Tan{}); break;
    case Op::Abs: visit(Abs{}); break;
    case Op::PowInt: visit(PowInt{n}); break;
    case Op::Const: case Op::Var: break;
  }
}

}  // namespace lisse::implicit::ops
