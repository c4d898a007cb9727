#pragma once
// Outward-rounded interval primitives shared by the interval, affine and derivative evaluators
// (private to cpp/src/implicit). Every translation unit that includes this header must be
// compiled with -frounding-math -ffp-contract=off (sources.cmake) and call the evaluators inside
// an UpwardScope: upper bounds are plain operations in the upward rounding mode, lower bounds
// come by negation (-((-a) - b) rounds a + b down), the Boost `rounded_arith_opp` scheme. libm
// results are widened by a few ulps. R = false gives the same operations without rounding (the
// mutation / cost baseline).
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/tape.hpp"

namespace lisse::implicit::detail {
constexpr double kInf = std::numeric_limits<double>::infinity();

struct UpwardScope {
  int old;
  bool on;
  explicit UpwardScope(bool enable) : old(std::fegetround()), on(enable) {
    if (on) std::fesetround(FE_UPWARD);
  }
  ~UpwardScope() {
    if (on) std::fesetround(old);
  }
};

inline double nextUp(double x) {
  if (x != x || x == kInf) return x;
  if (x == 0) return std::numeric_limits<double>::denorm_min();
  uint64_t b;
  std::memcpy(&b, &x, 8);
  b = x > 0 ? b + 1 : b - 1;
  std::memcpy(&x, &b, 8);
  return x;
}
inline double nextDown(double x) { return -nextUp(-x); }
// x moved `ulps` representable numbers up (down): the same as that many nextUp (nextDown) calls,
// in one step when no zero, subnormal or infinity is near.
template <bool R>
inline double widenUp(double x, int ulps) {
  if constexpr (R) {
    const double ax = std::fabs(x);
    if (ax > 1e-300 && ax < 1e300) {
      uint64_t b;
      std::memcpy(&b, &x, 8);
      b = x > 0 ? b + static_cast<uint64_t>(ulps) : b - static_cast<uint64_t>(ulps);
      std::memcpy(&x, &b, 8);
      return x;
    }
    for (int i = 0; i < ulps; ++i) x = nextUp(x);
  }
  return x;
}
template <bool R>
inline double widenDown(double x, int ulps) {
  if constexpr (R) return -widenUp<R>(-x, ulps);
  return x;
}

// Lower-bound arithmetic under upward rounding (R) or plain (not R). Upper bounds: plain ops.
template <bool R> inline double addD(double a, double b) {
  if constexpr (R) return -((-a) - b); else return a + b;
}
template <bool R> inline double subD(double a, double b) {
  if constexpr (R) return -(b - a); else return a - b;
}
inline double mulU(double a, double b) {
  double p = a * b;
  return p != p ? 0.0 : p;  // 0 * inf = 0 for interval bounds
}
template <bool R> inline double mulD(double a, double b) {
  double p;
  if constexpr (R) p = -((-a) * b); else p = a * b;
  return p != p ? 0.0 : p;
}
template <bool R> inline double divD(double a, double b) {
  if constexpr (R) return -((-a) / b); else return a / b;
}
template <bool R> inline double sqrtD(double a) {
  double s = std::sqrt(a);  // correctly rounded in the current (upward) mode
  if constexpr (R) {
    return std::max(nextDown(s), 0.0);  // s >= sqrt(a), so one ulp below is <= sqrt(a)
  }
  return s;
}

struct Iv {
  double lo, hi;
};

constexpr int kUlps = 4;  // libm error allowance (glibc documents <= 2-3 ulps in all modes)

template <bool R>
Iv ivMul(Iv a, Iv b) {
  double h = std::max(std::max(mulU(a.lo, b.lo), mulU(a.lo, b.hi)),
                      std::max(mulU(a.hi, b.lo), mulU(a.hi, b.hi)));
  double l = std::min(std::min(mulD<R>(a.lo, b.lo), mulD<R>(a.lo, b.hi)),
                      std::min(mulD<R>(a.hi, b.lo), mulD<R>(a.hi, b.hi)));
  return {l, h};
}

// NaN of overflow. The point evaluator makes NaN of operands that are not NaN where a value
// overflowed to an infinity: inf - inf, 0 * inf, inf / inf, sin / cos / tan of inf. The
// enclosures hold the rounded point values, infinities included (an infinite point value has an
// infinite bound), so these tests on the bounds flag every such point; the bounds themselves say
// nothing of the NaN (an overflowing quotient is [0, inf]). Flagged, a min / max keeps both
// operands (definedChoice): the shortened tape is NaN where the whole one is.
inline bool mayBeInfinite(Iv a) { return (a.lo == -kInf) | (a.hi == kInf); }
inline uint8_t flagIf(bool undefined) { return undefined ? static_cast<uint8_t>(kUndefined) : 0; }

// kUndefined when a product can be 0 * inf: its bound is 0, but the point evaluator gives NaN
// there (exp overflowing beside a zero factor), so the box is not one where f is defined.
inline uint8_t zeroTimesInfinity(Iv a, Iv b) {
  return flagIf((a.lo <= 0 && a.hi >= 0 && mayBeInfinite(b)) ||
                (b.lo <= 0 && b.hi >= 0 && mayBeInfinite(a)));
}
// kUndefined when a sum a + b can be inf + (-inf) (a difference: a + (-b)), i.e. when a sum of
// opposite bounds is NaN. Two additions and one unordered compare: it runs in the interval
// evaluator's vectorised loops of every sum (four compares cost 10-20% there).
inline uint8_t oppositeInfinities(Iv a, Iv b) {
  return flagIf(std::isunordered(a.hi + b.lo, a.lo + b.hi));
}
inline Iv negated(Iv a) { return {-a.hi, -a.lo}; }

// Defined nowhere in the box (kNowhere, which implies kUndefined): the operation's argument is
// outside its domain throughout. A NaN operand makes every operation NaN, min / max included
// (point_ops.hpp), so the callers pass kNowhere on by or-ing the operands' flags; pow alone
// has exceptions (powOperandFlags).
constexpr uint8_t kNowhereFlags = kUndefined | kNowhere;
inline uint8_t nowhereIf(bool nowhere) { return nowhere ? kNowhereFlags : 0; }

// The operand flags of pow(a, b): pow(NaN, 0) = 1 and pow(1, NaN) = 1, so a nowhere-defined
// operand makes the power nowhere defined only if the other cannot be that value (its defined
// values lie in its interval; at its NaN points the power is NaN too).
inline uint8_t powOperandFlags(Iv a, uint8_t fa, Iv b, uint8_t fb) {
  const uint8_t f = fa | fb;
  if (!(f & kNowhere)) return f;
  const bool an = fa & kNowhere, bn = fb & kNowhere;
  const bool nowhere = (an && (bn || b.lo > 0 || b.hi < 0)) || (bn && (a.lo > 1 || a.hi < 1));
  return nowhere ? f : static_cast<uint8_t>(f & ~kNowhere);
}

template <bool R>
Iv ivSquare(Iv a) {
  double mig = a.lo > 0 ? a.lo : (a.hi < 0 ? -a.hi : 0.0);
  double mag = std::max(-a.lo, a.hi);
  return {mulD<R>(mig, mig), mulU(mag, mag)};
}

template <bool R>
Iv ivDiv(Iv a, Iv b, uint8_t& flag) {
  if (b.lo <= 0 && b.hi >= 0) {
    flag |= kUndefined;
    return {-kInf, kInf};
  }
  flag |= flagIf(mayBeInfinite(a) && mayBeInfinite(b));  // inf / inf at a point: NaN there
  // inf / inf is NaN, which std::min / std::max may silently drop (found by fuzz_expression:
  // [1e8, inf] / [-inf, -1] lost its -inf). Such a corner stands for quotients of any size with
  // the sign of the product of its operands' signs.
  const double as[2] = {a.lo, a.hi}, bs[2] = {b.lo, b.hi};
  double h = -kInf, l = kInf;
  for (double x : as)
    for (double y : bs) {
      const double up = x / y, down = divD<R>(x, y);
      if (up != up || down != down) {  // any quotient of that sign: (-inf, 0] or [0, inf)
        if ((x < 0) != (y < 0)) l = -kInf, h = std::max(h, 0.0);
        else h = kInf, l = std::min(l, 0.0);
        continue;
      }
      h = std::max(h, up);
      l = std::min(l, down);
    }
  return {l, h};
}

template <bool R>
Iv ivPowInt(Iv a, int n) {
  auto powU = [](double x, int k) {  // x >= 0, rounded up
    double r = 1.0, b = x;
    while (k) {
      if (k & 1) r = mulU(r, b);
      k >>= 1;
      if (k) b = mulU(b, b);
    }
    return r;
  };
  auto powD = [](double x, int k) {  // x >= 0, rounded down
    double r = 1.0, b = x;
    while (k) {
      if (k & 1) r = mulD<R>(r, b);
      k >>= 1;
      if (k) b = mulD<R>(b, b);
    }
    return r;
  };
  if (n % 2 == 0) {
    double mig = a.lo > 0 ? a.lo : (a.hi < 0 ? -a.hi : 0.0);
    double mag = std::max(-a.lo, a.hi);
    return {powD(mig, n), powU(mag, n)};
  }
  double l = a.lo >= 0 ? powD(a.lo, n) : -powU(-a.lo, n);
  double h = a.hi >= 0 ? powU(a.hi, n) : -powD(-a.hi, n);
  return {l, h};
}

template <bool R>
Iv ivExp(Iv a) {
  double l = std::max(0.0, widenDown<R>(std::exp(a.lo), kUlps));
  double h = a.hi == kInf ? kInf : widenUp<R>(std::exp(a.hi), kUlps);
  return {l, h};
}

template <bool R>
Iv ivLog(Iv a, uint8_t& flag) {
  if (a.lo <= 0) flag |= kUndefined;
  flag |= nowhereIf(a.hi < 0);  // (log(-0) = log(0) = -inf: defined)
  if (a.hi <= 0) return {-kInf, kInf};  // no information
  double l = a.lo <= 0 ? -kInf : widenDown<R>(std::log(a.lo), kUlps);
  double h = a.hi == kInf ? kInf : widenUp<R>(std::log(a.hi), kUlps);
  return {l, h};
}

template <bool R>
Iv ivSqrt(Iv a, uint8_t& flag) {
  if (a.lo < 0) flag |= kUndefined;
  if (a.hi < 0) {  // (sqrt(-0) = -0: defined)
    flag |= kNowhereFlags;
    return {-kInf, kInf};
  }
  double l = a.lo <= 0 ? 0.0 : sqrtD<R>(a.lo);
  return {l, std::sqrt(a.hi)};
}

// Whether some t in [ta, tb] is an integer, decided conservatively (may say yes when no).
template <bool R>
bool hitsInteger(double ta, double tb) {
  double m = R ? 1e-9 * (1.0 + std::max(std::fabs(ta), std::fabs(tb))) : 0.0;
  return std::floor(tb + m) >= std::ceil(ta - m);
}

// sin or cos: extrema located by the phase t = (x - phase) / (2 pi); the maximum at phase
// pMax, the minimum at pMin.
template <bool R>
Iv ivTrig(Iv a, bool cosine, uint8_t& flag) {
  const double twoPi = 2 * M_PI;
  flag |= flagIf(mayBeInfinite(a));  // sin / cos of an infinity: NaN
  if (!(std::fabs(a.lo) < 1e15 && std::fabs(a.hi) < 1e15) || a.hi - a.lo >= 6.2)
    return {-1.0, 1.0};
  double pMax = cosine ? 0.0 : M_PI / 2, pMin = cosine ? M_PI : -M_PI / 2;
  double fa = cosine ? std::cos(a.lo) : std::sin(a.lo);
  double fb = cosine ? std::cos(a.hi) : std::sin(a.hi);
  bool hasMax = hitsInteger<R>((a.lo - pMax) / twoPi, (a.hi - pMax) / twoPi);
  bool hasMin = hitsInteger<R>((a.lo - pMin) / twoPi, (a.hi - pMin) / twoPi);
  double h = hasMax ? 1.0 : std::min(1.0, widenUp<R>(std::max(fa, fb), kUlps));
  double l = hasMin ? -1.0 : std::max(-1.0, widenDown<R>(std::min(fa, fb), kUlps));
  return {l, h};
}

template <bool R>
Iv ivTan(Iv a, uint8_t& flag) {
  if (!(std::fabs(a.lo) < 1e15 && std::fabs(a.hi) < 1e15) || a.hi - a.lo >= 3.1 ||
      hitsInteger<R>((a.lo - M_PI / 2) / M_PI, (a.hi - M_PI / 2) / M_PI)) {
    flag |= kUndefined;
    return {-kInf, kInf};
  }
  return {widenDown<R>(std::tan(a.lo), 2 * kUlps), widenUp<R>(std::tan(a.hi), 2 * kUlps)};
}

// x^y for x in a >= 0: exp(y log x) for x > 0; 0^y = 0 for y > 0; undefined at 0^(y <= 0).
template <bool R>
Iv ivPowNonNegative(Iv a, Iv b, uint8_t& flag) {
  if (a.hi == 0) {
    if (b.lo > 0) return {0.0, 0.0};
    flag |= kUndefined;
    return {-kInf, kInf};
  }
  if (a.lo == 0 && b.lo <= 0) flag |= kUndefined;
  uint8_t ignored = 0;
  Iv r = ivExp<R>(ivMul<R>(b, ivLog<R>(a, ignored)));
  if (a.lo == 0) r.lo = 0.0;
  return r;
}

template <bool R>
Iv ivPow(Iv a, Iv b, uint8_t& flag) {
  if (a.lo >= 0) return ivPowNonNegative<R>(a, b, flag);
  // A negative base: undefined (NaN) for non-integer y, but pow(x, n) = +-|x|^n for an integer n,
  // which the point evaluator returns. When b holds an integer, +-(the bound of |x|^y over the
  // negative part) encloses those values.
  flag |= kUndefined;
  Iv r{kInf, -kInf};  // empty
  if (a.hi >= 0) r = ivPowNonNegative<R>({0.0, a.hi}, b, flag);
  if (!hitsInteger<R>(b.lo, b.hi)) {
    // a negative base throughout and no integer exponent: NaN everywhere, unless the base may
    // be -inf (pow(-inf, 0.5) = inf; an infinite exponent holds integers, pow(-2, inf) = inf)
    flag |= nowhereIf(a.hi < 0 && a.lo > -kInf);
    return a.hi < 0 ? Iv{-kInf, kInf} : r;
  }
  const Iv magnitude{a.hi < 0 ? -a.hi : 0.0, -a.lo};
  uint8_t ignored = 0;
  const double m = ivPowNonNegative<R>(magnitude, b, ignored).hi;
  return {std::min(r.lo, -m), std::max(r.hi, m)};
}

/// A min / max choice (1: the first operand, 2: the second, throughout the box) kept only when
/// the operand it drops is defined throughout: where that one is undefined, min / max is too
/// (point_ops.hpp), and the shortened tape would answer the kept operand there.
inline uint8_t definedChoice(uint8_t choice, uint8_t flagA, uint8_t flagB) {
  return (choice == 1 && flagB) || (choice == 2 && flagA) ? 0 : choice;
}

template <bool R>
Iv apply(const Clause& c, Iv a, Iv b, uint8_t& flag, uint8_t& choice) {
  switch (c.op) {
    case Op::Add:
      flag |= oppositeInfinities(a, b);
      return {addD<R>(a.lo, b.lo), a.hi + b.hi};
    case Op::Sub:
      flag |= oppositeInfinities(a, negated(b));
      return {subD<R>(a.lo, b.hi), a.hi - b.lo};
    case Op::Mul:
      flag |= zeroTimesInfinity(a, b);
      return ivMul<R>(a, b);
    case Op::Div: return ivDiv<R>(a, b, flag);
    case Op::Neg: return negated(a);
    case Op::Square: return ivSquare<R>(a);
    case Op::Sqrt: return ivSqrt<R>(a, flag);
    case Op::Exp: return ivExp<R>(a);
    case Op::Log: return ivLog<R>(a, flag);
    case Op::Sin: return ivTrig<R>(a, false, flag);
    case Op::Cos: return ivTrig<R>(a, true, flag);
    case Op::Tan: return ivTan<R>(a, flag);
    case Op::Abs:
      if (a.lo >= 0) return a;
      if (a.hi <= 0) return {-a.hi, -a.lo};
      return {0.0, std::max(-a.lo, a.hi)};
    case Op::Min:
      choice = a.hi < b.lo ? 1 : (b.hi < a.lo ? 2 : 0);
      return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
    case Op::Max:
      choice = a.lo > b.hi ? 1 : (b.lo > a.hi ? 2 : 0);
      return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
    case Op::PowInt: return ivPowInt<R>(a, c.b);
    case Op::Pow: return ivPow<R>(a, b, flag);
    default: return a;
  }
}

}  // namespace lisse::implicit::detail
