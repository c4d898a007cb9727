// Point, gradient and grid evaluation (round-to-nearest doubles). The three share one scalar
// definition of every operation, so a grid value equals the point value bit for bit.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lisse/implicit/eval.hpp"

namespace lisse::implicit {
namespace {

inline double powInt(double x, int n) {
  double r = 1.0, b = x;
  while (n) {
    if (n & 1) r *= b;
    n >>= 1;
    if (n) b *= b;
  }
  return r;
}

// out[i] = op(a[i * sa], b[i * sb]) for i < len, strides 0 or 1 (specialised so that the
// contiguous case vectorises).
template <class F>
inline void run(F f, const double* a, int sa, const double* b, int sb, double* out, size_t len) {
  if (sa && sb) {
    for (size_t i = 0; i < len; ++i) out[i] = f(a[i], b[i]);
  } else if (sa) {
    const double bv = b[0];
    for (size_t i = 0; i < len; ++i) out[i] = f(a[i], bv);
  } else if (sb) {
    const double av = a[0];
    for (size_t i = 0; i < len; ++i) out[i] = f(av, b[i]);
  } else {
    const double v = f(a[0], b[0]);
    for (size_t i = 0; i < len; ++i) out[i] = v;
  }
}

// Compiled twice, for AVX2 and for the baseline, picked at load time: the same IEEE operations
// (no FMA: -ffp-contract=off), four lanes per instruction instead of two.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void runClause(const Clause& c, const double* a, int sa, const double* b, int sb, double* out,
               size_t len) {
  switch (c.op) {
    case Op::Add: run([](double x, double y) { return x + y; }, a, sa, b, sb, out, len); break;
    case Op::Sub: run([](double x, double y) { return x - y; }, a, sa, b, sb, out, len); break;
    case Op::Mul: run([](double x, double y) { return x * y; }, a, sa, b, sb, out, len); break;
    case Op::Div: run([](double x, double y) { return x / y; }, a, sa, b, sb, out, len); break;
    case Op::Min:
      run([](double x, double y) { return y < x ? y : x; }, a, sa, b, sb, out, len);
      break;
    case Op::Max:
      run([](double x, double y) { return y > x ? y : x; }, a, sa, b, sb, out, len);
      break;
    case Op::Pow:
      run([](double x, double y) { return std::pow(x, y); }, a, sa, b, sb, out, len);
      break;
    case Op::Neg: run([](double x, double) { return -x; }, a, sa, a, sa, out, len); break;
    case Op::Square: run([](double x, double) { return x * x; }, a, sa, a, sa, out, len); break;
    case Op::Sqrt:
      run([](double x, double) { return std::sqrt(x); }, a, sa, a, sa, out, len);
      break;
    case Op::Exp: run([](double x, double) { return std::exp(x); }, a, sa, a, sa, out, len); break;
    case Op::Log: run([](double x, double) { return std::log(x); }, a, sa, a, sa, out, len); break;
    case Op::Sin: run([](double x, double) { return std::sin(x); }, a, sa, a, sa, out, len); break;
    case Op::Cos: run([](double x, double) { return std::cos(x); }, a, sa, a, sa, out, len); break;
    case Op::Tan: run([](double x, double) { return std::tan(x); }, a, sa, a, sa, out, len); break;
    case Op::Abs:
      run([](double x, double) { return std::fabs(x); }, a, sa, a, sa, out, len);
      break;
    case Op::PowInt: {
      const int n = c.b;
      run([n](double x, double) { return powInt(x, n); }, a, sa, a, sa, out, len);
      break;
    }
    default: break;
  }
}

constexpr size_t kLanes = 128;

}  // namespace

void evalPoints(const Tape& tape, const double* points, size_t n, double* out) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size(), d = static_cast<size_t>(tape.dims());
  auto body = [&](size_t begin, size_t end) {
    // registers of `lanes` points per clause (few points, e.g. an octree leaf's corners, need
    // few: no large zero-filled block per call)
    const size_t lanes = std::min(kLanes, end - begin);
    std::vector<double> regs(m * lanes);
    for (size_t base = begin; base < end; base += lanes) {
      const size_t L = std::min(lanes, end - base);
      for (size_t k = 0; k < m; ++k) {
        const Clause& c = cl[k];
        double* r = &regs[k * lanes];
        if (c.op == Op::Const) {
          std::fill(r, r + L, tape.constValue()[c.a]);
        } else if (c.op == Op::Var) {
          for (size_t l = 0; l < L; ++l) r[l] = points[(base + l) * d + c.a];
        } else {
          const double* a = &regs[c.a * lanes];
          const double* b = isUnary(c.op) ? a : &regs[c.b * lanes];
          runClause(c, a, 1, b, 1, r, L);
        }
      }
      std::copy(&regs[(m - 1) * lanes], &regs[(m - 1) * lanes] + L, out + base);
    }
  };
  if (n < 4 * kLanes) {
    body(0, n);
    return;
  }
  const size_t chunks = (n + kLanes * 16 - 1) / (kLanes * 16);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t ch = r.begin(); ch != r.end(); ++ch)
      body(ch * kLanes * 16, std::min(n, (ch + 1) * kLanes * 16));
  });
}

void evalGradients(const Tape& tape, const double* points, size_t n, double* value,
                   double* grad) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size(), d = static_cast<size_t>(tape.dims());
  std::vector<double> v(m), g(m * d);
  for (size_t p = 0; p < n; ++p) {
    for (size_t k = 0; k < m; ++k) {
      const Clause& c = cl[k];
      double* gk = &g[k * d];
      double va = 0, vb = 0;
      const double *ga = nullptr, *gb = nullptr;
      if (c.op != Op::Const && c.op != Op::Var) {
        va = v[c.a];
        ga = &g[c.a * d];
        if (!isUnary(c.op)) vb = v[c.b], gb = &g[c.b * d];
      }
      double r = 0;
      runClause(c, &va, 1, isUnary(c.op) ? &va : &vb, 1, &r, 1);
      switch (c.op) {
        case Op::Const:
          r = tape.constValue()[c.a];
          for (size_t i = 0; i < d; ++i) gk[i] = 0;
          break;
        case Op::Var:
          r = points[p * d + c.a];
          for (size_t i = 0; i < d; ++i) gk[i] = i == static_cast<size_t>(c.a) ? 1.0 : 0.0;
          break;
        case Op::Add: for (size_t i = 0; i < d; ++i) gk[i] = ga[i] + gb[i]; break;
        case Op::Sub: for (size_t i = 0; i < d; ++i) gk[i] = ga[i] - gb[i]; break;
        case Op::Mul: for (size_t i = 0; i < d; ++i) gk[i] = ga[i] * vb + va * gb[i]; break;
        case Op::Div: for (size_t i = 0; i < d; ++i) gk[i] = (ga[i] - r * gb[i]) / vb; break;
        case Op::Neg: for (size_t i = 0; i < d; ++i) gk[i] = -ga[i]; break;
        case Op::Square: for (size_t i = 0; i < d; ++i) gk[i] = 2 * va * ga[i]; break;
        case Op::Sqrt: for (size_t i = 0; i < d; ++i) gk[i] = ga[i] / (2 * r); break;
        case Op::Exp: for (size_t i = 0; i < d; ++i) gk[i] = r * ga[i]; break;
        case Op::Log: for (size_t i = 0; i < d; ++i) gk[i] = ga[i] / va; break;
        case Op::Sin: for (size_t i = 0; i < d; ++i) gk[i] = std::cos(va) * ga[i]; break;
        case Op::Cos: for (size_t i = 0; i < d; ++i) gk[i] = -std::sin(va) * ga[i]; break;
        case Op::Tan: for (size_t i = 0; i < d; ++i) gk[i] = (1 + r * r) * ga[i]; break;
        case Op::Abs:
          for (size_t i = 0; i < d; ++i) gk[i] = (va < 0 ? -1.0 : (va > 0 ? 1.0 : 0.0)) * ga[i];
          break;
        case Op::Min:
          for (size_t i = 0; i < d; ++i) gk[i] = vb < va ? gb[i] : ga[i];
          break;
        case Op::Max:
          for (size_t i = 0; i < d; ++i) gk[i] = vb > va ? gb[i] : ga[i];
          break;
        case Op::PowInt: {
          double dp = c.b * powInt(va, c.b - 1);
          for (size_t i = 0; i < d; ++i) gk[i] = dp * ga[i];
          break;
        }
        case Op::Pow: {
          double la = std::log(va);
          for (size_t i = 0; i < d; ++i) gk[i] = r * (gb[i] * la + vb * ga[i] / va);
          break;
        }
      }
      v[k] = r;
    }
    value[p] = v[m - 1];
    for (size_t i = 0; i < d; ++i) grad[p * d + i] = g[(m - 1) * d + i];
  }
}

GridEvaluator::GridEvaluator(const Tape& tape, const double* xs, size_t nx, const double* ys,
                             size_t ny)
    : tape_(tape), nx_(nx), ny_(ny), stat_(tape.size()) {
  const auto& cl = tape.clauses();
  const auto& mask = tape.masks();
  const size_t m = cl.size();
  // Static clauses (no z): computed once over their own axes.
  for (size_t k = 0; k < m; ++k) {
    if (mask[k] & 4) continue;
    const Clause& c = cl[k];
    const size_t sx = sxOf(mask[k]), sy = syOf(mask[k]);
    auto& st = stat_[k];
    st.resize(sx * sy);
    if (c.op == Op::Const) st[0] = tape.constValue()[c.a];
    else if (c.op == Op::Var && c.a == 0) std::copy(xs, xs + nx, st.begin());
    else if (c.op == Op::Var && c.a == 1) std::copy(ys, ys + ny, st.begin());
    else {
      for (size_t j = 0; j < sy; ++j) {
        const double *pa, *pb;
        int sa, sb;
        operand(c.a, j, stat_[c.a], &pa, &sa);
        if (isUnary(c.op)) pb = pa, sb = sa;
        else operand(c.b, j, stat_[c.b], &pb, &sb);
        runClause(c, pa, sa, pb, sb, st.data() + j * sx, sx);
      }
    }
  }
  // Row slots of the full-dimensional clauses by liveness: a slot is reused once the last
  // clause reading its value is done, so a tile's working set is the tape's widest cut, not
  // the whole tape (a CSG model's thousands of rows would not stay in the L1 cache).
  std::vector<size_t> lastUse(m, 0);
  for (size_t q = 0; q < m; ++q) {
    if ((mask[q] & 7) != 7) continue;
    const Clause& c = cl[q];
    lastUse[c.a] = q;
    if (!isUnary(c.op)) lastUse[c.b] = q;
  }
  lastUse[m - 1] = m;  // the output stays
  slot_.assign(m, -1);
  std::vector<int32_t> freeSlots;
  std::vector<std::vector<size_t>> freedAt(m);
  for (size_t q = 0; q < m; ++q) {
    if ((mask[q] & 7) != 7) continue;
    if (freeSlots.empty()) slot_[q] = nSlots_++;
    else slot_[q] = freeSlots.back(), freeSlots.pop_back();
    // operands read for the last time by q free their slots after q is written
    const Clause& c = cl[q];
    for (size_t op : {static_cast<size_t>(c.a), static_cast<size_t>(c.b)}) {
      if (op == static_cast<size_t>(c.b) && isUnary(c.op)) continue;
      if (slot_[op] >= 0 && lastUse[op] == q) {
        freeSlots.push_back(slot_[op]);
        lastUse[op] = m + 1;  // freed once (a binary clause may read the same operand twice)
      }
    }
    if (lastUse[q] == 0) freeSlots.push_back(slot_[q]);  // never read (dead code)
  }
}

// z-dependent clauses without both x and y: whole-plane arrays (at most one axis long)
void GridEvaluator::prepare(double z, Scratch& s) const {
  const auto& cl = tape_.clauses();
  const auto& mask = tape_.masks();
  const size_t m = cl.size();
  auto& dyn = s.dyn;
  dyn.resize(m);
  for (size_t q = 0; q < m; ++q) {
    if (!(mask[q] & 4) || ((mask[q] & 3) == 3)) continue;
    const Clause& c = cl[q];
    const size_t sx = sxOf(mask[q]), sy = syOf(mask[q]);
    auto& st = dyn[q];
    st.resize(sx * sy);
    if (c.op == Op::Var) {
      st[0] = z;
      continue;
    }
    for (size_t j = 0; j < sy; ++j) {
      const double *pa, *pb;
      int sa, sb;
      operand(c.a, j, (mask[c.a] & 4) ? dyn[c.a] : stat_[c.a], &pa, &sa);
      if (isUnary(c.op)) pb = pa, sb = sa;
      else operand(c.b, j, (mask[c.b] & 4) ? dyn[c.b] : stat_[c.b], &pb, &sb);
      runClause(c, pa, sa, pb, sb, st.data() + j * sx, sx);
    }
  }
}

void GridEvaluator::plane(double z, double* o, Scratch& s) const {
  const auto& cl = tape_.clauses();
  const auto& mask = tape_.masks();
  const size_t m = cl.size(), nx = nx_, ny = ny_;
  prepare(z, s);
  const auto& dyn = s.dyn;
  auto& rows = s.rows;
  // rows of at most kTile points: the registers of a long tape (a CSG model has thousands of
  // clauses) stay in cache instead of streaming m * nx doubles per row
  constexpr size_t kTile = 64;
  const size_t T = std::min(nx, kTile);
  rows.resize(static_cast<size_t>(nSlots_) * T);
  const size_t outK = m - 1;
  for (size_t j = 0; j < ny; ++j) {
    for (size_t i0 = 0; i0 < nx; i0 += T) {
      const size_t len = std::min(T, nx - i0);
      for (size_t q = 0; q < m; ++q) {
        if ((mask[q] & 7) != 7) continue;
        const Clause& c = cl[q];
        auto access = [&](size_t op, const double** p, int* st) {
          if ((mask[op] & 7) == 7) {
            *p = &rows[slot_[op] * T], *st = 1;
          } else {
            operand(op, j, (mask[op] & 4) ? dyn[op] : stat_[op], p, st);
            if (*st) *p += i0;
          }
        };
        const double *pa, *pb;
        int sa, sb;
        access(c.a, &pa, &sa);
        if (isUnary(c.op)) pb = pa, sb = sa;
        else access(c.b, &pb, &sb);
        // the output clause writes straight into the plane
        double* dst = q == outK ? o + j * nx + i0 : &rows[slot_[q] * T];
        runClause(c, pa, sa, pb, sb, dst, len);
      }
    }
    if ((mask[outK] & 7) != 7) {
      const double* src;
      int st;
      operand(outK, j, (mask[outK] & 4) ? dyn[outK] : stat_[outK], &src, &st);
      double* dst = o + j * nx;
      if (st) std::copy(src, src + nx, dst);
      else std::fill(dst, dst + nx, src[0]);
    }
  }
}

void GridEvaluator::points(double z, const int64_t* index, size_t n, double* out,
                           Scratch& s) const {
  const auto& cl = tape_.clauses();
  const auto& mask = tape_.masks();
  const size_t m = cl.size(), outK = m - 1;
  prepare(z, s);
  const auto& dyn = s.dyn;
  auto& rows = s.rows;
  const size_t S = static_cast<size_t>(nSlots_);
  rows.resize((S + 2) * kLanes);
  double *ga = &rows[S * kLanes], *gb = &rows[(S + 1) * kLanes];  // gathered operands
  size_t ii[kLanes], jj[kLanes];
  // operand op at the L points: the full-dimensional rows, or gathered from its axes' arrays
  auto access = [&](size_t op, size_t L, double* buf) -> const double* {
    const uint8_t mk = mask[op];
    if ((mk & 7) == 7) return &rows[slot_[op] * kLanes];
    const double* v = ((mk & 4) ? dyn[op] : stat_[op]).data();
    const size_t sx = sxOf(mk);
    for (size_t t = 0; t < L; ++t)
      buf[t] = v[((mk & 2) ? jj[t] * sx : 0) + ((mk & 1) ? ii[t] : 0)];
    return buf;
  };
  for (size_t base = 0; base < n; base += kLanes) {
    const size_t L = std::min(kLanes, n - base);
    for (size_t t = 0; t < L; ++t) {
      const size_t at = static_cast<size_t>(index[base + t]);
      ii[t] = at % nx_, jj[t] = at / nx_;
    }
    for (size_t q = 0; q < m; ++q) {
      if ((mask[q] & 7) != 7) continue;
      const Clause& c = cl[q];
      const double* pa = access(c.a, L, ga);
      const double* pb = isUnary(c.op) ? pa : access(c.b, L, gb);
      runClause(c, pa, 1, pb, 1, &rows[slot_[q] * kLanes], L);
    }
    const double* r = access(outK, L, ga);
    std::copy(r, r + L, out + base);
  }
}

void evalGrid(const Tape& tape, const double* xs, size_t nx, const double* ys, size_t ny,
              const double* zs, size_t nz, double* out) {
  GridEvaluator ev(tape, xs, nx, ys, ny);
  auto chunk = [&](size_t k0, size_t k1) {
    GridEvaluator::Scratch s;
    for (size_t k = k0; k < k1; ++k) ev.plane(zs[k], out + k * nx * ny, s);
  };
  if (nz < 4 || nx * ny * nz < 100000) {
    chunk(0, nz);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nz, 2),
                    [&](const tbb::blocked_range<size_t>& r) { chunk(r.begin(), r.end()); });
}

}  // namespace lisse::implicit
