#pragma once
// A tape's lane-varying clauses compiled for tiles of points held as struct-of-arrays: one row
// of T doubles per register, registers reused by liveness (the working set is the tape's widest
// cut, not the whole tape, so a CSG model's tile stays in the L1/L2 cache), and each step a
// tight loop over the T lanes that the compiler vectorises. The other clauses (constants,
// variables, or what a grid computes once per line or plane) are inputs: arrays of T lanes the
// caller points at. Values are those of ops:: (point_ops.hpp), bit for bit. A clause read only
// by the next one's operation is fused into it (one loop, the value kept in a vector register).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "lisse/implicit/tape.hpp"

namespace lisse::implicit {

class TileProgram {
 public:
  /// inTile[k]: clause k is computed per lane by the program (its operands are clauses in the
  /// tile or inputs); the others are inputs. Const and Var clauses are never in the tile.
  TileProgram(const Tape& tape, const std::vector<uint8_t>& inTile);

  /// The operand table run() reads: entries [0, slots()) are the registers (T doubles each,
  /// caller-owned), entry slots() + e the T lanes of input e, which is clause inputs()[e].
  int32_t slots() const { return slots_; }
  const std::vector<int32_t>& inputs() const { return inputs_; }
  size_t tableSize() const { return static_cast<size_t>(slots_) + inputs_.size(); }
  /// Table entry holding the tape's output after run() (a register or an input).
  int32_t output() const { return output_; }
  /// Steps (for statistics): clauses computed per lane.
  size_t steps() const { return steps_.size(); }

  /// Runs the steps over lanes [0, T) (T a multiple of 4; lanes past the caller's points compute
  /// harmless garbage). Registers must not overlap each other or the inputs.
  void run(double* const* table, size_t T) const;

  /// d = code(a, b); or, fused, d = outer(code(a, b), c) (outer(c, code(a, b)) when right).
  static constexpr uint8_t kPlain = 0xff;
  struct Step {
    uint8_t code;            // an Op
    uint8_t outer = kPlain;  // the Op reading code's value, or kPlain
    bool right = false;
    int32_t n = 0;  // PowInt's exponent
    int32_t d, a, b, c;
  };

 private:
  std::vector<Step> steps_;
  std::vector<int32_t> inputs_;
  int32_t slots_ = 0, output_ = 0;
};

/// Points (n by tape.dims(), row-major) through a program compiled with every clause in the tile
/// (TileProgram(tape, all ones)), in tiles of at most 128 lanes; the buffers are kept from call
/// to call, so many small batches (an octree's leaf blocks) allocate nothing after the first.
/// Same bits as evalPoints. One instance per thread.
class PointTiles {
 public:
  void eval(const Tape& tape, const TileProgram& prog, const double* points, size_t n,
            double* out);

 private:
  std::vector<double> regs_, lanes_;
  std::vector<double*> table_;
};

}  // namespace lisse::implicit
