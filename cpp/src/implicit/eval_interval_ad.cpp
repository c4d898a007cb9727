// Interval automatic differentiation: forward mode on (value, gradient, Hessian) whose entries
// are outward-rounded intervals (the primitives of interval_ops.hpp). Every elementary function
// phi contributes phi(x), phi'(x), phi''(x) enclosed over the argument's value interval x; the
// chain rule is then evaluated in interval arithmetic:
//   (phi o a)'  = phi'(x) a',   (phi o a)'' = phi'(x) a'' + phi''(x) a' a'^T,
//   (a b)'      = a b' + b a',  (a b)''     = a b'' + b a'' + a' b'^T + b' a'^T.
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "interval_ops.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"


namespace lisse::implicit {
namespace {

using namespace detail;

constexpr Iv kEntire{-kInf, kInf};
constexpr Iv kZero{0.0, 0.0};

inline Iv clean(Iv a) {  // NaN bounds (inf - inf) mean "no information"
  if (a.lo != a.lo) a.lo = -kInf;
  if (a.hi != a.hi) a.hi = kInf;
  return a;
}
template <bool R> inline Iv add(Iv a, Iv b) { return clean({addD<R>(a.lo, b.lo), a.hi + b.hi}); }
template <bool R> inline Iv sub(Iv a, Iv b) { return clean({subD<R>(a.lo, b.hi), a.hi - b.lo}); }
template <bool R> inline Iv mul(Iv a, Iv b) { return ivMul<R>(a, b); }
inline Iv hull(Iv a, Iv b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }
inline Iv point(double v) { return {v, v}; }
// 1 / p for p >= 0 (p.lo = 0 gives +inf)
template <bool R> inline Iv recipNonNeg(Iv p) {
  return {divD<R>(1.0, p.hi), p.lo > 0 ? 1.0 / p.lo : kInf};
}

// Value, gradient and Hessian (symmetric, packed upper triangle) of one clause over a box.
struct Jet {
  Iv v;
  Iv g[3];
  Iv h[6];
};
// packed index of (i, j), i <= j, for dims d
inline int hix(int i, int j, int d) {
  if (i > j) std::swap(i, j);
  return i * d - i * (i - 1) / 2 + (j - i);
}

template <bool R, int Order>
struct JetOps {
  int d, nh;
  // phi o a given phi(x) = y, phi'(x) = d1, phi''(x) = d2
  Jet chain(const Jet& a, Iv y, Iv d1, Iv d2) const {
    Jet r;
    r.v = y;
    for (int i = 0; i < d; ++i) r.g[i] = mul<R>(d1, a.g[i]);
    if constexpr (Order >= 2)
      for (int i = 0; i < d; ++i)
        for (int j = i; j < d; ++j) {
          const int k = hix(i, j, d);
          const Iv gg = i == j ? ivSquare<R>(a.g[i]) : mul<R>(a.g[i], a.g[j]);
          r.h[k] = add<R>(mul<R>(d1, a.h[k]), mul<R>(d2, gg));
        }
    return r;
  }
  Jet sum(const Jet& a, const Jet& b, bool minus) const {
    Jet r;
    r.v = minus ? sub<R>(a.v, b.v) : add<R>(a.v, b.v);
    for (int i = 0; i < d; ++i) r.g[i] = minus ? sub<R>(a.g[i], b.g[i]) : add<R>(a.g[i], b.g[i]);
    if constexpr (Order >= 2)
      for (int k = 0; k < nh; ++k) r.h[k] = minus ? sub<R>(a.h[k], b.h[k]) : add<R>(a.h[k], b.h[k]);
    return r;
  }
  Jet product(const Jet& a, const Jet& b) const {
    Jet r;
    r.v = mul<R>(a.v, b.v);
    for (int i = 0; i < d; ++i) r.g[i] = add<R>(mul<R>(a.v, b.g[i]), mul<R>(b.v, a.g[i]));
    if constexpr (Order >= 2)
      for (int i = 0; i < d; ++i)
        for (int j = i; j < d; ++j) {
          const int k = hix(i, j, d);
          Iv t = add<R>(mul<R>(a.v, b.h[k]), mul<R>(b.v, a.h[k]));
          t = add<R>(t, add<R>(mul<R>(a.g[i], b.g[j]), mul<R>(a.g[j], b.g[i])));
          r.h[k] = t;
        }
    return r;
  }
  // min / max of two jets: a decided branch is copied; otherwise the gradient is the hull of
  // both (a kink may lie in the box) and the Hessian unbounded.
  Jet select(const Jet& a, const Jet& b, Iv value, uint8_t choice) const {
    if (choice == 1) return a;
    if (choice == 2) return b;
    Jet r;
    r.v = value;
    for (int i = 0; i < d; ++i) r.g[i] = hull(a.g[i], b.g[i]);
    for (int k = 0; k < nh; ++k) r.h[k] = kEntire;
    return r;
  }
  Jet absolute(const Jet& a) const {
    if (a.v.lo >= 0) return a;
    if (a.v.hi <= 0) return chain(a, negated(a.v), point(-1.0), kZero);
    Jet r = chain(a, {0.0, std::max(-a.v.lo, a.v.hi)}, {-1.0, 1.0}, kZero);
    for (int k = 0; k < nh; ++k) r.h[k] = kEntire;
    return r;
  }
  Jet unary(const Clause& c, const Jet& a, uint8_t& flag) const {
    const Iv x = a.v;
    uint8_t ignored = 0;
    switch (c.op) {
      case Op::Neg: return chain(a, negated(x), point(-1.0), kZero);
      case Op::Square: return chain(a, ivSquare<R>(x), {mulD<R>(2.0, x.lo), 2.0 * x.hi}, point(2.0));
      case Op::PowInt: {
        const int n = c.b;
        const Iv d1 = mul<R>(point(n), ivPowInt<R>(x, n - 1));
        const Iv d2 = n == 2 ? point(2.0)
                             : mul<R>(point(static_cast<double>(n) * (n - 1)), ivPowInt<R>(x, n - 2));
        return chain(a, ivPowInt<R>(x, n), d1, d2);
      }
      case Op::Sqrt: {
        const Iv y = ivSqrt<R>(x, flag);
        // 1 / (2 sqrt x) and -1 / (4 sqrt(x)^3)
        const Iv d1 = mul<R>(point(0.5), recipNonNeg<R>(y));
        const Iv d2 = negated(mul<R>(point(0.25), recipNonNeg<R>(ivPowInt<R>(y, 3))));
        return chain(a, y, d1, d2);
      }
      case Op::Exp: {
        const Iv y = ivExp<R>(x);
        return chain(a, y, y, y);
      }
      case Op::Log: {
        const Iv y = ivLog<R>(x, flag);
        const Iv xp{std::max(x.lo, 0.0), std::max(x.hi, 0.0)};
        const Iv d1 = recipNonNeg<R>(xp);
        const Iv d2 = negated(recipNonNeg<R>(ivSquare<R>(xp)));
        return chain(a, y, d1, d2);
      }
      case Op::Sin: {
        const Iv y = ivTrig<R>(x, false, flag);
        return chain(a, y, ivTrig<R>(x, true, ignored), negated(y));
      }
      case Op::Cos: {
        const Iv y = ivTrig<R>(x, true, flag);
        return chain(a, y, negated(ivTrig<R>(x, false, ignored)), negated(y));
      }
      case Op::Tan: {
        const Iv y = ivTan<R>(x, flag);
        const Iv d1 = add<R>(point(1.0), ivSquare<R>(y));  // 1 + tan^2
        return chain(a, y, d1, mul<R>(mul<R>(point(2.0), y), d1));
      }
      case Op::Abs: return absolute(a);
      default: return a;
    }
  }
  // 1 / b as a jet: -1 / b^2 and 2 / b^3
  Jet reciprocal(const Jet& b, uint8_t& flag) const {
    const Iv x = b.v;
    const Iv y = ivDiv<R>(point(1.0), x, flag);
    if (x.lo <= 0 && x.hi >= 0) return chain(b, y, kEntire, kEntire);
    const Iv d1 = negated(recipNonNeg<R>(ivSquare<R>(x)));
    uint8_t ignored = 0;
    const Iv d2 = ivDiv<R>(point(2.0), ivPowInt<R>(x, 3), ignored);
    return chain(b, y, d1, d2);
  }
};

template <bool R, int Order>
void derivativesImpl(const Tape& tape, const double* lo, const double* hi, size_t n,
                     double* value, double* grad, double* hess, uint8_t* flags,
                     uint8_t* choices) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size();
  const int d = tape.dims();
  const JetOps<R, Order> ops{d, Order >= 2 ? d * (d + 1) / 2 : 0};
  thread_local std::vector<Jet> regs;
  thread_local std::vector<uint8_t> fl;
  regs.resize(m), fl.resize(m);
  for (size_t p = 0; p < n; ++p) {
    if ((p & 63) == 0) core::pollInterrupt();  // Ctrl-C (a long expression on many boxes)
    for (size_t k = 0; k < m; ++k) {
      const Clause& c = cl[k];
      Jet& r = regs[k];
      uint8_t flag = 0;
      switch (c.op) {
        case Op::Const:
          r = Jet{};
          r.v = {tape.constLo()[c.a], tape.constHi()[c.a]};
          break;
        case Op::Var:
          r = Jet{};
          r.v = {lo[p * d + c.a], hi[p * d + c.a]};
          r.g[c.a] = point(1.0);
          break;
        case Op::Add:
        case Op::Sub: {
          // NaN of overflow as the interval evaluator flags it (interval_ops.hpp)
          const Iv a = regs[c.a].v, b = regs[c.b].v;
          flag = fl[c.a] | fl[c.b] | oppositeInfinities(a, c.op == Op::Sub ? negated(b) : b);
          r = ops.sum(regs[c.a], regs[c.b], c.op == Op::Sub);
          break;
        }
        case Op::Mul:
          flag = fl[c.a] | fl[c.b] | zeroTimesInfinity(regs[c.a].v, regs[c.b].v);
          r = ops.product(regs[c.a], regs[c.b]);
          break;
        case Op::Div: {
          flag = fl[c.a] | fl[c.b];
          Jet q = ops.product(regs[c.a], ops.reciprocal(regs[c.b], flag));
          q.v = ivDiv<R>(regs[c.a].v, regs[c.b].v, flag);  // tighter than a * (1 / b)
          r = q;
          break;
        }
        case Op::Min:
        case Op::Max: {
          flag = fl[c.a] | fl[c.b];
          uint8_t choice = 0;
          const Iv v = apply<R>(c, regs[c.a].v, regs[c.b].v, flag, choice);
          choice = definedChoice(choice, fl[c.a], fl[c.b]);
          if (choices) choices[p * m + k] = choice;
          r = ops.select(regs[c.a], regs[c.b], v, choice);
          break;
        }
        case Op::Pow: {  // exp(b log a); the value by ivPow (which knows 0^b)
          flag = powOperandFlags(regs[c.a].v, fl[c.a], regs[c.b].v, fl[c.b]);
          const Clause logC{Op::Log, 0, 0}, expC{Op::Exp, 0, 0};
          uint8_t ignored = 0;
          Jet e = ops.unary(expC, ops.product(regs[c.b], ops.unary(logC, regs[c.a], ignored)),
                            ignored);
          e.v = ivPow<R>(regs[c.a].v, regs[c.b].v, flag);
          r = e;
          break;
        }
        default:
          flag = fl[c.a];
          r = ops.unary(c, regs[c.a], flag);
      }
      fl[k] = flag;
    }
    const Jet& out = regs[m - 1];
    value[2 * p] = out.v.lo, value[2 * p + 1] = out.v.hi;
    for (int i = 0; i < d; ++i) {
      grad[2 * (p * d + i)] = out.g[i].lo;
      grad[2 * (p * d + i) + 1] = out.g[i].hi;
    }
    if (Order >= 2 && hess)
      for (int i = 0; i < d; ++i)
        for (int j = 0; j < d; ++j) {
          const Iv h = out.h[hix(i, j, d)];
          hess[2 * ((p * d + i) * d + j)] = h.lo;
          hess[2 * ((p * d + i) * d + j) + 1] = h.hi;
        }
    if (flags) flags[p] = fl[m - 1];
  }
}

}  // namespace

void evalIntervalDerivatives(const Tape& tape, const double* lo, const double* hi, size_t n,
                             int order, double* value, double* grad, double* hess,
                             uint8_t* flags, uint8_t* choices, bool rounded) {
  if (order != 1 && order != 2)
    throw std::invalid_argument("order: expected 1 (gradient) or 2 (Hessian)");
  UpwardScope scope(rounded);
  if (rounded) {
    if (order == 1) derivativesImpl<true, 1>(tape, lo, hi, n, value, grad, hess, flags, choices);
    else derivativesImpl<true, 2>(tape, lo, hi, n, value, grad, hess, flags, choices);
  } else {
    if (order == 1) derivativesImpl<false, 1>(tape, lo, hi, n, value, grad, hess, flags, choices);
    else derivativesImpl<false, 2>(tape, lo, hi, n, value, grad, hess, flags, choices);
  }
}

}  // namespace lisse::implicit
