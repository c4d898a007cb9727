// TileProgram: register allocation by liveness, and the vectorised tile kernel.
#include "tile_program.hpp"

#include "point_ops.hpp"

namespace lisse::implicit {

TileProgram::TileProgram(const Tape& tape, const std::vector<uint8_t>& inTile) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size();
  auto tiled = [&](size_t k) {
    return inTile[k] && cl[k].op != Op::Const && cl[k].op != Op::Var;
  };
  // table entry of every clause the program touches: registers first, inputs numbered after
  std::vector<int32_t> slot(m, -1), input(m, -1);
  auto useInput = [&](size_t k) {
    if (!tiled(k) && input[k] < 0) {
      input[k] = static_cast<int32_t>(inputs_.size());
      inputs_.push_back(static_cast<int32_t>(k));
    }
  };
  // last reader of each tiled clause (the output stays live to the end)
  std::vector<size_t> lastUse(m, 0);
  for (size_t q = 0; q < m; ++q) {
    if (!tiled(q)) continue;
    const Clause& c = cl[q];
    lastUse[c.a] = q;
    useInput(c.a);
    if (!isUnary(c.op)) lastUse[c.b] = q, useInput(c.b);
  }
  if (m) {
    lastUse[m - 1] = m;
    useInput(m - 1);
  }
  // A register is reused once the last step reading its value is done; a step never writes a
  // register it reads (its operands are freed after it is allocated).
  std::vector<int32_t> freeSlots;
  struct Raw { uint8_t code; int32_t n; int32_t d, a, b; bool aIn, bIn; };
  std::vector<Raw> raw;
  for (size_t q = 0; q < m; ++q) {
    if (!tiled(q)) continue;
    if (freeSlots.empty()) slot[q] = slots_++;
    else slot[q] = freeSlots.back(), freeSlots.pop_back();
    const Clause& c = cl[q];
    const bool un = isUnary(c.op);
    const int32_t b = un ? c.a : c.b;
    raw.push_back({static_cast<uint8_t>(c.op), c.op == Op::PowInt ? c.b : 0, slot[q],
                   tiled(c.a) ? slot[c.a] : input[c.a], tiled(b) ? slot[b] : input[b],
                   !tiled(c.a), !tiled(b)});
    for (size_t op : {static_cast<size_t>(c.a), static_cast<size_t>(b)}) {
      if (tiled(op) && lastUse[op] == q) {
        freeSlots.push_back(slot[op]);
        lastUse[op] = m + 1;  // freed once (a binary clause may read the same operand twice)
      }
    }
    if (lastUse[q] == 0) freeSlots.push_back(slot[q]);  // never read (dead code)
  }
  // inputs after the registers
  for (const Raw& r : raw)
    steps_.push_back({r.code, r.n, r.d, r.aIn ? slots_ + r.a : r.a, r.bIn ? slots_ + r.b : r.b});
  if (m) output_ = tiled(m - 1) ? slot[m - 1] : slots_ + input[m - 1];
}

namespace {

template <class F>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void lanes(F f, const double* __restrict a, const double* __restrict b,
                  double* __restrict d, size_t T) {
  for (size_t l = 0; l < T; ++l) d[l] = f(a[l], b[l]);
}

}  // namespace

// Compiled twice, for AVX2 and for the baseline, picked at load time: the same IEEE operations
// (no FMA: -ffp-contract=off), four lanes per instruction instead of two. One dispatch per tile.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void TileProgram::run(double* const* table, size_t T) const {
  T &= ~size_t(3);
  for (const Step& s : steps_) {
    const double* a = table[s.a];
    const double* b = table[s.b];
    double* d = table[s.d];
    ops::withOp(static_cast<Op>(s.code), s.n, [&](auto f) { lanes(f, a, b, d, T); });
  }
}

}  // namespace lisse::implicit
