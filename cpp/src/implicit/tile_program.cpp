// TileProgram: register allocation by liveness, and the vectorised tile kernel.
#include "tile_program.hpp"

#include "point_ops.hpp"

namespace lisse::implicit {

namespace {

// Operations cheap enough to fuse (vectorised, no libm call): a fused step computes a child
// clause and its only reader in one loop, keeping the child's value in a vector register.
bool fusible(Op op) {
  switch (op) {
    case Op::Add: case Op::Sub: case Op::Mul: case Op::Div: case Op::Min: case Op::Max:
    case Op::Neg: case Op::Square: case Op::Sqrt: case Op::Abs:
      return true;
    default:
      return false;
  }
}

}  // namespace

TileProgram::TileProgram(const Tape& tape, const std::vector<uint8_t>& inTile) {
  const auto& cl = tape.clauses();
  const size_t m = cl.size();
  if (!m) return;
  auto tiled = [&](size_t k) {
    return inTile[k] && cl[k].op != Op::Const && cl[k].op != Op::Var;
  };
  auto second = [&](size_t k) { return isUnary(cl[k].op) ? cl[k].a : cl[k].b; };
  // readers of each clause among the tiled ones (the output has one more: the caller)
  std::vector<int32_t> uses(m, 0);
  for (size_t q = 0; q < m; ++q) {
    if (!tiled(q)) continue;
    ++uses[cl[q].a];
    if (!isUnary(cl[q].op)) ++uses[cl[q].b];
  }
  ++uses[m - 1];
  // Fusion, greedily in tape order: a tiled clause absorbs one operand that only it reads (the
  // later one if both qualify), unless that operand has absorbed one itself (two levels).
  std::vector<int32_t> child(m, -1);  // the absorbed operand of each clause
  std::vector<uint8_t> absorbed(m, 0);
  for (size_t q = 0; q < m; ++q) {
    if (!tiled(q) || !fusible(cl[q].op)) continue;
    for (int32_t k : {second(q), cl[q].a}) {
      if (tiled(k) && fusible(cl[k].op) && uses[k] == 1 && child[k] < 0 && !absorbed[k]) {
        child[q] = k;
        absorbed[k] = 1;
        break;
      }
    }
  }
  // the steps in tape order and the clauses each reads: (x, y) the operation's operands, or with
  // a child the child's operands and the other operand of the clause
  struct Plan { int32_t q, r[3]; };
  std::vector<Plan> plan;
  for (size_t q = 0; q < m; ++q) {
    if (!tiled(q) || absorbed[q]) continue;
    const int32_t k = child[q];
    if (k < 0) {
      plan.push_back({static_cast<int32_t>(q), {cl[q].a, second(q), cl[q].a}});
    } else {
      // (a unary clause has no other operand: the child's first stands in, unread)
      const int32_t other =
          isUnary(cl[q].op) ? cl[k].a : (cl[q].a == k ? cl[q].b : cl[q].a);
      plan.push_back({static_cast<int32_t>(q), {cl[k].a, second(k), other}});
    }
  }
  // table entry of every clause the program touches: registers first, inputs numbered after
  std::vector<int32_t> slot(m, -1), input(m, -1);
  std::vector<size_t> lastUse(m, 0);  // last step reading each clause (the output: none)
  for (size_t t = 0; t < plan.size(); ++t)
    for (int32_t r : plan[t].r) {
      lastUse[r] = t;
      if (!tiled(r) && input[r] < 0) {
        input[r] = static_cast<int32_t>(inputs_.size());
        inputs_.push_back(r);
      }
    }
  if (!tiled(m - 1) && input[m - 1] < 0) {
    input[m - 1] = static_cast<int32_t>(inputs_.size());
    inputs_.push_back(static_cast<int32_t>(m - 1));
  }
  lastUse[m - 1] = plan.size();
  // A register is reused once the last step reading its value is done; a step never writes a
  // register it reads (its operands are freed after it is allocated).
  std::vector<int32_t> freeSlots;
  for (size_t t = 0; t < plan.size(); ++t) {
    const int32_t q = plan[t].q;
    if (freeSlots.empty()) slot[q] = slots_++;
    else slot[q] = freeSlots.back(), freeSlots.pop_back();
    for (int32_t r : plan[t].r)
      if (tiled(r) && lastUse[r] == t) {
        freeSlots.push_back(slot[r]);
        lastUse[r] = plan.size() + 1;  // freed once (a step may read the same operand twice)
      }
    if (lastUse[q] == 0 && q != static_cast<int32_t>(m - 1)) freeSlots.push_back(slot[q]);
  }
  auto entry = [&](int32_t r) { return tiled(r) ? slot[r] : slots_ + input[r]; };
  for (const Plan& p : plan) {
    const Clause& c = cl[p.q];
    Step s{};
    s.d = slot[p.q];
    s.a = entry(p.r[0]), s.b = entry(p.r[1]), s.c = entry(p.r[2]);
    const int32_t k = child[p.q];
    if (k < 0) {
      s.code = static_cast<uint8_t>(c.op);
      s.n = c.op == Op::PowInt ? c.b : 0;
      s.outer = kPlain;
    } else {
      s.code = static_cast<uint8_t>(cl[k].op);
      s.outer = static_cast<uint8_t>(c.op);
      s.right = cl[p.q].a != k;  // the child is the second operand
    }
    steps_.push_back(s);
  }
  output_ = entry(static_cast<int32_t>(m - 1));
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

// d = g(f(a, b), c), or g(c, f(a, b)) when Right (a unary g ignores c)
template <bool Right, class F, class G>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void fused(F f, G g, const double* __restrict a, const double* __restrict b,
                  const double* __restrict c, double* __restrict d, size_t T) {
  for (size_t l = 0; l < T; ++l) {
    const double t = f(a[l], b[l]);
    d[l] = Right ? g(c[l], t) : g(t, c[l]);
  }
}

// withOp restricted to the fusible operations
template <class V>
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void withFusible(Op op, V&& visit) {
  switch (op) {
    case Op::Add: visit(ops::Add{}); break;
    case Op::Sub: visit(ops::Sub{}); break;
    case Op::Mul: visit(ops::Mul{}); break;
    case Op::Div: visit(ops::Div{}); break;
    case Op::Min: visit(ops::Min{}); break;
    case Op::Max: visit(ops::Max{}); break;
    case Op::Neg: visit(ops::Neg{}); break;
    case Op::Square: visit(ops::Square{}); break;
    case Op::Sqrt: visit(ops::Sqrt{}); break;
    case Op::Abs: visit(ops::Abs{}); break;
    default: break;
  }
}

}  // namespace

// Compiled twice, for AVX2 and for the baseline, picked at load time: the same IEEE operations
// (no FMA: -ffp-contract=off), four lanes per instruction instead of two. One dispatch per tile.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default"), flatten))
#endif
void TileProgram::run(double* const* table, size_t T) const {
  T &= ~size_t(3);
  for (const Step& s : steps_) {
    const double* a = table[s.a];
    const double* b = table[s.b];
    double* d = table[s.d];
    if (s.outer == kPlain) {
      ops::withOp(static_cast<Op>(s.code), s.n, [&](auto f) { lanes(f, a, b, d, T); });
      continue;
    }
    const double* c = table[s.c];
    withFusible(static_cast<Op>(s.code), [&](auto f) {
      withFusible(static_cast<Op>(s.outer), [&](auto g) {
        if (s.right) fused<true>(f, g, a, b, c, d, T);
        else fused<false>(f, g, a, b, c, d, T);
      });
    });
  }
}

}  // namespace lisse::implicit
