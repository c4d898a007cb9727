// Rigorous interval and affine evaluation on the primitives of interval_ops.hpp (outward
// rounding; R = false: the same evaluator without rounding, the mutation / cost baseline).
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "interval_ops.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"

#pragma STDC FENV_ACCESS ON

namespace lisse::implicit {
namespace {

using namespace detail;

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
// F: the clauses' flags are wanted (flags, choices or clauseFlags); without them the hot loops
// (sums, products) skip the flag tests (the meshers' lattice enclosures ask for no flags).
template <bool R, bool F>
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
    core::pollInterrupt();  // Ctrl-C between blocks (a long expression on many points takes seconds)
    const size_t L = std::min(kLanes, n - base);
    for (size_t k = 0; k < m; ++k) {
      const Clause& c = cl[k];
      Iv* r = &regs[k * kLanes];
      uint8_t* f = &fl[k * kLanes];
      if (const int a = tables ? soleAxis(tape.masks()[k]) : -1; a >= 0) {
        for (size_t l = 0; l < L; ++l) {
          const size_t row = static_cast<size_t>(tables->keys[(base + l) * d + a]) * m + k;
          r[l] = {tables->values[a][2 * row], tables->values[a][2 * row + 1]};
          if constexpr (F) f[l] = tables->flags[a][row];
        }
        continue;
      }
      if (c.op == Op::Const) {
        Iv v{tape.constLo()[c.a], tape.constHi()[c.a]};
        for (size_t l = 0; l < L; ++l) r[l] = v;
        if constexpr (F) std::fill(f, f + L, uint8_t(0));
        continue;
      }
      if (c.op == Op::Var) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = {lo[(base + l) * d + c.a], hi[(base + l) * d + c.a]};
        }
        if constexpr (F) std::fill(f, f + L, uint8_t(0));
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
          if constexpr (F) f[l] = fa[l] | fb[l] | oppositeInfinities(a[l], b[l]);
        }
        continue;
      }
      if (c.op == Op::Sub) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = {subD<R>(a[l].lo, b[l].hi), a[l].hi - b[l].lo};
          if constexpr (F) f[l] = fa[l] | fb[l] | oppositeInfinities(a[l], negated(b[l]));
        }
        continue;
      }
      if (c.op == Op::Square) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = ivSquare<R>(a[l]);
          if constexpr (F) f[l] = fa[l];
        }
        continue;
      }
      if (c.op == Op::Mul) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = ivMul<R>(a[l], b[l]);
          if constexpr (F) f[l] = fa[l] | fb[l] | zeroTimesInfinity(a[l], b[l]);
        }
        continue;
      }
      if (c.op == Op::Neg) {
        for (size_t l = 0; l < L; ++l) {
          r[l] = negated(a[l]);
          if constexpr (F) f[l] = fa[l];
        }
        continue;
      }
      if ((c.op == Op::Min || c.op == Op::Max) && !choices) {
        if (c.op == Op::Min)
          for (size_t l = 0; l < L; ++l) {
            r[l] = {std::min(a[l].lo, b[l].lo), std::min(a[l].hi, b[l].hi)};
            if constexpr (F) f[l] = fa[l] | fb[l];
          }
        else
          for (size_t l = 0; l < L; ++l) {
            r[l] = {std::max(a[l].lo, b[l].lo), std::max(a[l].hi, b[l].hi)};
            if constexpr (F) f[l] = fa[l] | fb[l];
          }
        continue;
      }
      for (size_t l = 0; l < L; ++l) {
        uint8_t flag = F ? (c.op == Op::Pow ? powOperandFlags(a[l], fa[l], b[l], fb[l])
                                            : static_cast<uint8_t>(fa[l] | fb[l]))
                         : 0;
        uint8_t choice = 0;
        r[l] = apply<R>(c, a[l], b[l], flag, choice);
        if constexpr (F) f[l] = flag;
        if (choices) choices[(base + l) * m + k] = definedChoice(choice, fa[l], fb[l]);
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
    if ((p & 63) == 0) core::pollInterrupt();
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
  const bool f = flags || choices;
  if (rounded && f) intervalsImpl<true, true>(tape, lo, hi, n, outLo, outHi, flags, choices);
  else if (rounded) intervalsImpl<true, false>(tape, lo, hi, n, outLo, outHi, nullptr, nullptr);
  else if (f) intervalsImpl<false, true>(tape, lo, hi, n, outLo, outHi, flags, choices);
  else intervalsImpl<false, false>(tape, lo, hi, n, outLo, outHi, nullptr, nullptr);
}

bool mayBeUndefined(const Tape& tape, const double* lo, const double* hi) {
  double elo, ehi;
  uint8_t flag = 0;
  evalIntervals(tape, lo, hi, 1, &elo, &ehi, &flag);
  return flag & kUndefined;
}

bool mayBeNowhere(const Tape& tape, const double* lo, const double* hi) {
  const auto& cl = tape.clauses();
  const bool source = std::any_of(cl.begin(), cl.end(), [](const Clause& c) {
    return c.op == Op::Log || c.op == Op::Sqrt || c.op == Op::Pow;
  });
  return source && mayBeUndefined(tape, lo, hi);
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
    intervalsImpl<true, true>(tape, lo.data(), hi.data(), na, rlo.data(), rhi.data(), nullptr, nullptr,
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
  if (flags) intervalsImpl<true, true>(tape_, nullptr, nullptr, n, outLo, outHi, flags, nullptr, &tables);
  else intervalsImpl<true, false>(tape_, nullptr, nullptr, n, outLo, outHi, nullptr, nullptr, &tables);
}

void evalAffine(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                double* outHi, bool rounded) {
  UpwardScope scope(rounded);
  if (rounded) affineImpl<true>(tape, lo, hi, n, outLo, outHi);
  else affineImpl<false>(tape, lo, hi, n, outLo, outHi);
}

}  // namespace lisse::implicit
