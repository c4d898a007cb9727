// Rigorous interval and affine evaluation. Compiled with -frounding-math: the upward rounding
// mode is set once per call (and restored), upper bounds are computed directly and lower bounds
// by negation (-((-a) - b) rounds a + b down), the Boost `rounded_arith_opp` scheme. libm
// results are widened by a few ulps. The template flag R = false gives the same evaluator
// without rounding (the mutation / cost baseline).
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "lisse/implicit/eval.hpp"

#pragma STDC FENV_ACCESS ON

namespace lisse::implicit {
namespace {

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

// kUndefined when a product can be 0 * inf: its bound is 0, but the point evaluator gives NaN
// there (exp overflowing beside a zero factor), so the box is not one where f is defined.
inline uint8_t zeroTimesInfinity(Iv a, Iv b) {
  const bool r = (a.lo <= 0 && a.hi >= 0 && (b.lo == -kInf || b.hi == kInf)) ||
                 (b.lo <= 0 && b.hi >= 0 && (a.lo == -kInf || a.hi == kInf));
  return r ? static_cast<uint8_t>(kUndefined) : static_cast<uint8_t>(0);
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
  if (a.hi <= 0) return {-kInf, kInf};  // undefined everywhere: no information
  double l = a.lo <= 0 ? -kInf : widenDown<R>(std::log(a.lo), kUlps);
  double h = a.hi == kInf ? kInf : widenUp<R>(std::log(a.hi), kUlps);
  return {l, h};
}

template <bool R>
Iv ivSqrt(Iv a, uint8_t& flag) {
  if (a.lo < 0) flag |= kUndefined;
  if (a.hi < 0) return {-kInf, kInf};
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
Iv ivTrig(Iv a, bool cosine) {
  const double twoPi = 2 * M_PI;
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
  if (!hitsInteger<R>(b.lo, b.hi)) return a.hi < 0 ? Iv{-kInf, kInf} : r;
  const Iv magnitude{a.hi < 0 ? -a.hi : 0.0, -a.lo};
  uint8_t ignored = 0;
  const double m = ivPowNonNegative<R>(magnitude, b, ignored).hi;
  return {std::min(r.lo, -m), std::max(r.hi, m)};
}

template <bool R>
Iv apply(const Clause& c, Iv a, Iv b, uint8_t& flag, uint8_t& choice) {
  switch (c.op) {
    case Op::Add: return {addD<R>(a.lo, b.lo), a.hi + b.hi};
    case Op::Sub: return {subD<R>(a.lo, b.hi), a.hi - b.lo};
    case Op::Mul:
      flag |= zeroTimesInfinity(a, b);
      return ivMul<R>(a, b);
    case Op::Div: return ivDiv<R>(a, b, flag);
    case Op::Neg: return {-a.hi, -a.lo};
    case Op::Square: return ivSquare<R>(a);
    case Op::Sqrt: return ivSqrt<R>(a, flag);
    case Op::Exp: return ivExp<R>(a);
    case Op::Log: return ivLog<R>(a, flag);
    case Op::Sin: return ivTrig<R>(a, false);
    case Op::Cos: return ivTrig<R>(a, true);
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

constexpr size_t kLanes = 32;

// Boxes of a lattice (IntervalLattice): a clause over the one variable a is not computed but
// read, with its flag, from row keys[box * d + a] of that axis's table (#ranges by m).
struct AxisTables {
  const double* values[3] = {};  // lo, hi pairs
  const uint8_t* flags[3] = {};
  const int32_t* keys = nullptr;
};

// The one axis variable a clause depends on, or -1 (none, or several).
inline int soleAxis(uint8_t mask) { return mask == 1 ? 0 : mask == 2 ? 1 : mask == 4 ? 2 : -1; }

// tables: read one-axis clauses from them (lo, hi unused then); clauseOut (n by m lo, hi
// pairs) / clauseFlags (n by m), optional: every clause's interval and flag, to build them.
template <bool R>
void intervalsImpl(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                   double* outHi, uint8_t* flags, uint8_t* choices,
                   const AxisTables* tables = nullptr, double* clauseOut = nullptr,
                   uint8_t* clauseFlags = nullptr) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size(), d = static_cast<size_t>(tape.dims());
  thread_local std::vector<Iv> regs;
  thread_local std::vector<uint8_t> fl;
  regs.resize(m * kLanes);
  fl.resize(m * kLanes);
  for (size_t base = 0; base < n; base += kLanes) {
    const size_t L = std::min(kLanes, n - base);
    for (size_t k = 0; k < m; ++k) {
      const Clause& c = cl[k];
      Iv* r = &regs[k * kLanes];
      uint8_t* f = &fl[k * kLanes];
      if (const int a = tables ? soleAxis(tape.masks()[k]) : -1; a >= 0) {
        for (size_t l = 0; l < L; ++l) {
          const size_t row = static_cast<size_t>(tables->keys[(base + l) * d + a]) * m + k;
          r[l] = {tables->values[a][2 * row], tables->values[a][2 * row + 1]};
          f[l] = tables->flags[a][row];
        }
        continue;
      }
      if (c.op == Op::Const) {
        Iv v{tape.constLo()[c.a], tape.constHi()[c.a]};
        for (size_t l = 0; l < L; ++l) r[l] = v, f[l] = 0;
        continue;
      }
      if (c.op == Op::Var) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = {lo[(base + l) * d + c.a], hi[(base + l) * d + c.a]};
          f[l] = 0;
        }
        continue;
      }
      const Iv* a = &regs[c.a * kLanes];
      const uint8_t* fa = &fl[c.a * kLanes];
      const bool bin = !(c.op == Op::Neg || c.op == Op::Square || c.op == Op::Sqrt ||
                         c.op == Op::Exp || c.op == Op::Log || c.op == Op::Sin ||
                         c.op == Op::Cos || c.op == Op::Tan || c.op == Op::Abs ||
                         c.op == Op::PowInt);
      const Iv* b = bin ? &regs[c.b * kLanes] : a;
      const uint8_t* fb = bin ? &fl[c.b * kLanes] : fa;
      if (c.op == Op::Add) {  // the common cases, branch-free loops
        for (size_t l = 0; l < L; ++l) {
          r[l] = {addD<R>(a[l].lo, b[l].lo), a[l].hi + b[l].hi};
          f[l] = fa[l] | fb[l];
        }
        continue;
      }
      if (c.op == Op::Sub) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = {subD<R>(a[l].lo, b[l].hi), a[l].hi - b[l].lo};
          f[l] = fa[l] | fb[l];
        }
        continue;
      }
      if (c.op == Op::Square) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = ivSquare<R>(a[l]);
          f[l] = fa[l];
        }
        continue;
      }
      if (c.op == Op::Mul) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = ivMul<R>(a[l], b[l]);
          f[l] = fa[l] | fb[l] | zeroTimesInfinity(a[l], b[l]);
        }
        continue;
      }
      if (c.op == Op::Neg) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = {-a[l].hi, -a[l].lo};
          f[l] = fa[l];
        }
        continue;
      }
      if ((c.op == Op::Min || c.op == Op::Max) && !choices) {
        if (c.op == Op::Min)
          for (size_t l = 0; l < L; ++l) {
            r[l] = {std::min(a[l].lo, b[l].lo), std::min(a[l].hi, b[l].hi)};
            f[l] = fa[l] | fb[l];
          }
        else
          for (size_t l = 0; l < L; ++l) {
            r[l] = {std::max(a[l].lo, b[l].lo), std::max(a[l].hi, b[l].hi)};
            f[l] = fa[l] | fb[l];
          }
        continue;
      }
      for (size_t l = 0; l < L; ++l) {
        uint8_t flag = fa[l] | fb[l], choice = 0;
        r[l] = apply<R>(c, a[l], b[l], flag, choice);
        f[l] = flag;
        if (choices) choices[(base + l) * m + k] = choice;
      }
    }
    const Iv* out = &regs[(m - 1) * kLanes];
    for (size_t l = 0; l < L; ++l) {
      outLo[base + l] = out[l].lo;
      outHi[base + l] = out[l].hi;
      if (flags) flags[base + l] = fl[(m - 1) * kLanes + l];
    }
    if (clauseOut)
      for (size_t k = 0; k < m; ++k)
        for (size_t l = 0; l < L; ++l) {
          clauseOut[2 * ((base + l) * m + k)] = regs[k * kLanes + l].lo;
          clauseOut[2 * ((base + l) * m + k) + 1] = regs[k * kLanes + l].hi;
          clauseFlags[(base + l) * m + k] = fl[k * kLanes + l];
        }
  }
}

// ---- affine forms -------------------------------------------------------------------------

struct Af {
  double c, x[3], e;
};

template <bool R>
struct AfOps {
  int d;
  // a + b with its rounding error added to err
  double sum(double a, double b, double& err) const {
    double u = a + b;
    if constexpr (R) err = err + (u - addD<R>(a, b));
    return u;
  }
  double prod(double a, double b, double& err) const {
    double u = a * b;
    if constexpr (R) err = err + (u - mulD<R>(a, b));
    return u;
  }
  double radius(const Af& a) const {  // rounded up
    double r = a.e;
    for (int i = 0; i < d; ++i) r = r + std::fabs(a.x[i]);
    return r;
  }
  Iv range(const Af& a) const {
    double r = radius(a);
    Iv v{subD<R>(a.c, r), a.c + r};
    if (v.lo != v.lo || v.hi != v.hi) return {-kInf, kInf};
    return v;
  }
  Af fromInterval(Iv v) const {
    Af r{};
    if (!(std::isfinite(v.lo) && std::isfinite(v.hi))) {
      r.e = kInf;
      return r;
    }
    r.c = 0.5 * v.lo + 0.5 * v.hi;
    r.e = std::max(v.hi - r.c, -subD<R>(v.lo, r.c));  // both rounded up
    return r;
  }
  Af add(const Af& a, const Af& b, double sign) const {
    Af r{};
    double err = 0;
    r.c = sum(a.c, sign * b.c, err);
    for (int i = 0; i < d; ++i) r.x[i] = sum(a.x[i], sign * b.x[i], err);
    r.e = (a.e + b.e) + err;
    return r;
  }
  Af mul(const Af& a, const Af& b) const {
    Af r{};
    double err = 0;
    r.c = prod(a.c, b.c, err);
    for (int i = 0; i < d; ++i) {
      double t1 = prod(a.c, b.x[i], err), t2 = prod(b.c, a.x[i], err);
      r.x[i] = sum(t1, t2, err);
    }
    double ra = radius(a), rb = radius(b);
    r.e = std::fabs(a.c) * b.e + std::fabs(b.c) * a.e + mulU(ra, rb) + err;
    return r;
  }
  Af square(const Af& a) const {
    Af r{};
    double err = 0;
    double ra = radius(a);
    double h = mulU(ra, ra) * 0.5;
    r.c = sum(prod(a.c, a.c, err), h, err);
    for (int i = 0; i < d; ++i) r.x[i] = prod(2.0 * a.c, a.x[i], err);
    r.e = 2.0 * std::fabs(a.c) * a.e + h + err;
    return r;
  }
};

template <bool R>
void affineImpl(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                double* outHi) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size(), d = static_cast<size_t>(tape.dims());
  AfOps<R> ops{static_cast<int>(d)};
  std::vector<Af> regs(m);
  for (size_t p = 0; p < n; ++p) {
    for (size_t k = 0; k < m; ++k) {
      const Clause& c = cl[k];
      Af& r = regs[k];
      switch (c.op) {
        case Op::Const:
          r = ops.fromInterval({tape.constLo()[c.a], tape.constHi()[c.a]});
          break;
        case Op::Var: {
          Iv v{lo[p * d + c.a], hi[p * d + c.a]};
          r = ops.fromInterval(v);
          r.x[c.a] = r.e;
          r.e = 0;
          break;
        }
        case Op::Add: r = ops.add(regs[c.a], regs[c.b], 1.0); break;
        case Op::Sub: r = ops.add(regs[c.a], regs[c.b], -1.0); break;
        case Op::Neg: {
          r = regs[c.a];
          r.c = -r.c;
          for (size_t i = 0; i < d; ++i) r.x[i] = -r.x[i];
          break;
        }
        case Op::Mul: r = ops.mul(regs[c.a], regs[c.b]); break;
        case Op::Square: r = ops.square(regs[c.a]); break;
        case Op::PowInt: {
          Af base = regs[c.a], acc{};
          bool have = false;
          int e = c.b;
          while (e) {
            if (e & 1) acc = have ? ops.mul(acc, base) : base, have = true;
            e >>= 1;
            if (e) base = ops.square(base);
          }
          r = acc;
          break;
        }
        default: {  // through intervals
          uint8_t flag = 0, choice = 0;
          Iv a = ops.range(regs[c.a]);
          Iv b = (c.op == Op::Div || c.op == Op::Min || c.op == Op::Max || c.op == Op::Pow)
                     ? ops.range(regs[c.b])
                     : a;
          r = ops.fromInterval(apply<R>(c, a, b, flag, choice));
        }
      }
    }
    Iv v = ops.range(regs[m - 1]);
    outLo[p] = v.lo;
    outHi[p] = v.hi;
  }
}

}  // namespace

void evalIntervals(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                   double* outHi, uint8_t* flags, uint8_t* choices, bool rounded) {
  UpwardScope scope(rounded);
  if (rounded) intervalsImpl<true>(tape, lo, hi, n, outLo, outHi, flags, choices);
  else intervalsImpl<false>(tape, lo, hi, n, outLo, outHi, flags, choices);
}

IntervalLattice::IntervalLattice(const Tape& tape, const std::vector<double> axisLo[3],
                                 const std::vector<double> axisHi[3])
    : tape_(tape) {
  const size_t m = tape.size(), d = static_cast<size_t>(tape.dims());
  UpwardScope scope(true);
  // per range: a box that is the range along its axis and a point (the first range's lower
  // end) along the others; all clause intervals kept
  for (size_t a = 0; a < d; ++a) {
    const size_t na = axisLo[a].size();
    std::vector<double> lo(na * d), hi(na * d), rlo(na), rhi(na);
    for (size_t r = 0; r < na; ++r)
      for (size_t b = 0; b < d; ++b) {
        lo[r * d + b] = b == a ? axisLo[a][r] : axisLo[b][0];
        hi[r * d + b] = b == a ? axisHi[a][r] : axisLo[b][0];
      }
    values_[a].resize(2 * na * m);
    flags_[a].resize(na * m);
    intervalsImpl<true>(tape, lo.data(), hi.data(), na, rlo.data(), rhi.data(), nullptr, nullptr,
                        nullptr, values_[a].data(), flags_[a].data());
  }
}

void IntervalLattice::eval(const int32_t* keys, size_t n, double* outLo, double* outHi,
                           uint8_t* flags) const {
  UpwardScope scope(true);
  AxisTables tables;
  tables.keys = keys;
  for (int a = 0; a < 3; ++a) {
    tables.values[a] = values_[a].data();
    tables.flags[a] = flags_[a].data();
  }
  intervalsImpl<true>(tape_, nullptr, nullptr, n, outLo, outHi, flags, nullptr, &tables);
}

void evalAffine(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                double* outHi, bool rounded) {
  UpwardScope scope(rounded);
  if (rounded) affineImpl<true>(tape, lo, hi, n, outLo, outHi);
  else affineImpl<false>(tape, lo, hi, n, outLo, outHi);
}

}  // namespace lisse::implicit
