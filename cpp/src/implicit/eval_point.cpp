// Point, gradient and grid evaluation (round-to-nearest doubles). The three share one scalar
// definition of every operation, so a grid value equals the point value bit for bit.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"
#include "point_ops.hpp"
#include "tile_program.hpp"

namespace lisse::implicit {
namespace {

using ops::powInt;

// out[i] = op(a[i * sa], b[i * sb]) for i < len, strides 0 or 1 (specialised so that the
// contiguous case vectorises).
template <class F>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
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
  ops::withOp(c.op, c.op == Op::PowInt ? c.b : 0,
              [&](auto f) { run(f, a, sa, b, sb, out, len); });
}

constexpr size_t kLanes = 128;

size_t roundUp4(size_t n) { return (n + 3) & ~size_t(3); }

// Registers and input lanes of a TileProgram for tiles of T points, the table pointing at them.
void layout(const TileProgram& prog, size_t T, std::vector<double>& regs,
            std::vector<double>& lanes, std::vector<double*>& table) {
  const size_t S = static_cast<size_t>(prog.slots()), I = prog.inputs().size();
  regs.resize(S * T);
  if (lanes.size() < I * T) lanes.resize(I * T, 0.0);  // lanes past the points stay defined
  table.resize(S + I);
  for (size_t r = 0; r < S; ++r) table[r] = regs.data() + r * T;
  for (size_t e = 0; e < I; ++e) table[S + e] = lanes.data() + e * T;
}

}  // namespace

void evalPoints(const Tape& tape, const double* points, size_t n, double* out) {
  const TileProgram prog(tape, std::vector<uint8_t>(tape.size(), 1));
  const size_t d = static_cast<size_t>(tape.dims());
  if (n < 4 * kLanes) {
    PointTiles().eval(tape, prog, points, n, out);
    return;
  }
  const size_t chunks = (n + kLanes * 16 - 1) / (kLanes * 16);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks), [&](const tbb::blocked_range<size_t>& r) {
    PointTiles tiles;
    for (size_t ch = r.begin(); ch != r.end(); ++ch) {
      const size_t begin = ch * kLanes * 16, end = std::min(n, (ch + 1) * kLanes * 16);
      tiles.eval(tape, prog, points + begin * d, end - begin, out + begin);
    }
  });
}

void PointTiles::eval(const Tape& tape, const TileProgram& prog, const double* points, size_t n,
                      double* out) {
  if (!n) return;
  const auto& cl = tape.clauses();
  const size_t d = static_cast<size_t>(tape.dims());
  // tiles of `T` points (few points, e.g. an octree leaf's corners, need few lanes)
  const size_t T = roundUp4(std::min(kLanes, n));
  layout(prog, T, regs_, lanes_, table_);
  const size_t S = static_cast<size_t>(prog.slots());
  const auto& in = prog.inputs();
  for (size_t e = 0; e < in.size(); ++e)  // constants: broadcast once
    if (cl[in[e]].op == Op::Const)
      std::fill(table_[S + e], table_[S + e] + T, tape.constValue()[cl[in[e]].a]);
  for (size_t base = 0; base < n; base += T) {
    core::pollInterrupt();  // Ctrl-C between blocks (a long expression on many points takes seconds)
    const size_t L = std::min(T, n - base);
    for (size_t e = 0; e < in.size(); ++e) {  // variables: one column each
      const Clause& c = cl[in[e]];
      if (c.op != Op::Var) continue;
      double* r = table_[S + e];
      for (size_t l = 0; l < L; ++l) r[l] = points[(base + l) * d + c.a];
    }
    prog.run(table_.data(), roundUp4(L));
    const double* r = table_[prog.output()];
    std::copy(r, r + L, out + base);
  }
}

void evalGradients(const Tape& tape, const double* points, size_t n, double* value,
                   double* grad) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size(), d = static_cast<size_t>(tape.dims());
  std::vector<double> v(m), g(m * d);
  for (size_t p = 0; p < n; ++p) {
    if ((p & 63) == 0) core::pollInterrupt();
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
  // tiles of at most about 256 points splitting a row evenly (257 points: 2 tiles of 132, not
  // 256 + 1); longer tiles amortise the per-step dispatch, the registers stay in L1 / L2
  const size_t tiles = std::max<size_t>(1, (nx + 255) / 256);
  tile_ = roundUp4((nx + tiles - 1) / tiles);
  // Static clauses (no z): computed once over their own axes.
  for (size_t k = 0; k < m; ++k) {
    if (mask[k] & 4) continue;
    const Clause& c = cl[k];
    const size_t sx = sxOf(mask[k]), sy = syOf(mask[k]);
    auto& st = stat_[k];
    st.resize(sx * sy + padOf(mask[k]));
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
  std::vector<uint8_t> full(m);
  for (size_t k = 0; k < m; ++k) full[k] = (mask[k] & 7) == 7;
  prog_ = std::make_shared<const TileProgram>(tape, full);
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
    st.resize(sx * sy + padOf(mask[q]));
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
  const auto& mask = tape_.masks();
  const TileProgram& prog = *prog_;
  const size_t nx = nx_, ny = ny_, T = tile_;
  prepare(z, s);
  layout(prog, T, s.rows, s.lanes, s.table);
  // The inputs of the program: lines along x are pointed at tile by tile (they are padded by a
  // tile); values constant along x are broadcast into their lanes, per plane or per row.
  const auto& in = prog.inputs();
  const size_t S = static_cast<size_t>(prog.slots());
  std::vector<size_t> lines, rowScalars;
  for (size_t e = 0; e < in.size(); ++e) {
    const uint8_t mk = mask[in[e]];
    if (mk & 1) lines.push_back(e);
    else if (mk & 2) rowScalars.push_back(e);
    else std::fill(s.lanes.data() + e * T, s.lanes.data() + (e + 1) * T, store(in[e], s)[0]);
  }
  std::vector<const double*> lineRow(lines.size());
  double** table = s.table.data();
  for (size_t j = 0; j < ny; ++j) {
    for (size_t e : rowScalars)
      std::fill(s.lanes.data() + e * T, s.lanes.data() + (e + 1) * T, store(in[e], s)[j]);
    for (size_t t = 0; t < lines.size(); ++t) {
      const size_t k = static_cast<size_t>(in[lines[t]]);
      lineRow[t] = store(k, s).data() + ((mask[k] & 2) ? j * nx : 0);
    }
    for (size_t i0 = 0; i0 < nx; i0 += T) {
      // (the program only reads inputs: pointing into the const lines is safe)
      for (size_t t = 0; t < lines.size(); ++t)
        table[S + lines[t]] = const_cast<double*>(lineRow[t] + i0);
      prog.run(table, T);
      const double* r = table[prog.output()];
      std::copy(r, r + std::min(T, nx - i0), o + j * nx + i0);
    }
  }
}

void GridEvaluator::points(double z, const int64_t* index, size_t n, double* out,
                           Scratch& s) const {
  const auto& mask = tape_.masks();
  const TileProgram& prog = *prog_;
  prepare(z, s);
  layout(prog, kLanes, s.rows, s.lanes, s.table);
  const auto& in = prog.inputs();
  const size_t S = static_cast<size_t>(prog.slots());
  double* const* table = s.table.data();
  // Inputs by the axes they vary along: none (filled once), x or y (gathered by i or j), both
  // (gathered by the flat index itself: a whole-plane array is laid out j * nx + i).
  std::vector<size_t> byX, byY, byXY;
  for (size_t e = 0; e < in.size(); ++e) {
    const uint8_t mk = mask[in[e]] & 3;
    if (mk == 0) std::fill(table[S + e], table[S + e] + kLanes, store(in[e], s)[0]);
    else (mk == 1 ? byX : mk == 2 ? byY : byXY).push_back(e);
  }
  size_t ii[kLanes], jj[kLanes];
  for (size_t base = 0; base < n; base += kLanes) {
    const size_t L = std::min(kLanes, n - base);
    const int64_t* at = index + base;
    if (!byX.empty() || !byY.empty())
      for (size_t t = 0; t < L; ++t) {
        const size_t f = static_cast<size_t>(at[t]);
        jj[t] = f / nx_, ii[t] = f - jj[t] * nx_;
      }
    for (size_t e : byXY) {
      const double* v = store(in[e], s).data();
      double* buf = table[S + e];
      for (size_t t = 0; t < L; ++t) buf[t] = v[at[t]];
    }
    for (size_t e : byX) {
      const double* v = store(in[e], s).data();
      double* buf = table[S + e];
      for (size_t t = 0; t < L; ++t) buf[t] = v[ii[t]];
    }
    for (size_t e : byY) {
      const double* v = store(in[e], s).data();
      double* buf = table[S + e];
      for (size_t t = 0; t < L; ++t) buf[t] = v[jj[t]];
    }
    prog.run(table, roundUp4(L));
    const double* r = table[prog.output()];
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
