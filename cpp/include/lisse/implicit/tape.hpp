#pragma once
/// lisse::implicit::Tape: an expression f(x, y[, z]) compiled to a straight-line program (SSA
/// clauses in topological order, shared subexpressions once), the representation every evaluator
/// (points, gradients, intervals, affine forms) walks. Built by `compile` from infix text.
/// Interval evaluation can shorten a tape inside a box (`shorten`): a min/max whose branch the
/// interval decides becomes a copy of that branch and the dead clauses vanish (as in libfive).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lisse::implicit {

enum class Op : uint8_t {
  Const, Var, Add, Sub, Mul, Div, Neg, Square, Sqrt, Exp, Log, Sin, Cos, Tan, Abs, Min, Max,
  PowInt,  ///< a ^ b with b an integer >= 2 stored in `b` (not a clause index)
  Pow,     ///< a ^ b = exp(b log a), a >= 0
};

/// Ops that read only `a` (PowInt's `b` is its exponent, not a clause).
inline bool isUnary(Op op) {
  switch (op) {
    case Op::Neg: case Op::Square: case Op::Sqrt: case Op::Exp: case Op::Log: case Op::Sin:
    case Op::Cos: case Op::Tan: case Op::Abs: case Op::PowInt:
      return true;
    default:
      return false;
  }
}

/// One SSA clause: result = op(a, b). For Const, `a` indexes the constant tables; for Var, `a`
/// is the variable (0 = first letter of `variables`).
struct Clause {
  Op op;
  int32_t a = 0, b = 0;
};

class Tape {
 public:
  /// Number of variables (1..3) and their one-letter names, in order.
  int dims() const { return static_cast<int>(variables_.size()); }
  const std::string& variables() const { return variables_; }
  const std::vector<Clause>& clauses() const { return clauses_; }
  size_t size() const { return clauses_.size(); }
  /// Constants: the nearest double, and an enclosure [lo, hi] of the decimal value (parsed with
  /// downward / upward rounding, so 0.1 is a two-ulp interval and 0.5 a point).
  const std::vector<double>& constValue() const { return constValue_; }
  const std::vector<double>& constLo() const { return constLo_; }
  const std::vector<double>& constHi() const { return constHi_; }
  /// Per clause: bit i set when the clause depends on variable i (for grid hoisting).
  const std::vector<uint8_t>& masks() const { return masks_; }
  /// Number of min/max clauses (choice sites).
  int numChoices() const { return numChoices_; }
  /// The source text (canonical for tapes built by `compile`).
  const std::string& source() const { return *source_; }
  std::string toString() const;  ///< one clause per line, for debugging and docs

  /// A shorter tape for a region where the interval evaluator recorded `choices` (one byte per
  /// clause: 0 = both branches possible, 1 = first operand always the min/max, 2 = second).
  /// With the choices of evalIntervals / evalIntervalDerivatives it has the same values as this
  /// tape at every point of the box, NaN included (a branch that may be NaN there is kept).
  /// Returns nullptr when nothing would change.
  std::shared_ptr<const Tape> shorten(const uint8_t* choices) const;

  // Construction (used by compile).
  int32_t add(Clause c);  ///< hash-consed: an equal clause returns the existing index
  int32_t addConst(double value, double lo, double hi);
  void setVariables(std::string v) { variables_ = std::move(v); }
  void setSource(std::string s) { source_ = std::make_shared<const std::string>(std::move(s)); }
  void truncate(size_t n) { clauses_.resize(n); }
  void finish();  ///< drops clauses the output does not use, computes masks

 private:
  std::string variables_;
  // shared by the shortened tapes (an octree makes many; CSG sources are long)
  std::shared_ptr<const std::string> source_ = std::make_shared<const std::string>();
  std::vector<Clause> clauses_;
  std::vector<double> constValue_, constLo_, constHi_;
  std::vector<uint8_t> masks_;
  int numChoices_ = 0;
  // Construction indexes (emptied by finish), open addressing: per slot a key and a clause or
  // constant index (-1 empty). clauseSlots_: the latest clause of each (op, a, b), packed
  // injectively in 64 bits; constSlots_: each constant by its value's bits (lo, hi compared).
  struct Slot {
    uint64_t key;
    int32_t index;
  };
  std::vector<Slot> clauseSlots_, constSlots_;
  size_t clauseUsed_ = 0, constUsed_ = 0;
};

using TapePtr = std::shared_ptr<const Tape>;

/// Parses infix text: + - * / ^ ** (right-associative; -x^2 = -(x^2)), unary minus, parentheses,
/// numbers (1, 2.5, 1e-3), the constants pi and e, and sqrt exp log sin cos tan abs min max pow.
/// `variables` lists the one-letter variable names ("xy" or "xyz"; 1..3 letters). Throws
/// std::invalid_argument naming the column (1-based) of a syntax error or unknown name.
TapePtr compile(const std::string& expression, const std::string& variables);

}  // namespace lisse::implicit
