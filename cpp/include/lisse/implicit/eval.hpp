#pragma once
/// Evaluators over a Tape: batched points, forward-mode gradients, uniform grids (clauses that
/// depend on fewer variables are computed once per line or plane), rigorous intervals and
/// rigorous affine forms. Arrays are row-major: points #N by dims.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lisse/implicit/tape.hpp"

namespace lisse::implicit {

/// f at n points: points n by dims -> out n. Round-to-nearest double arithmetic.
void evalPoints(const Tape& tape, const double* points, size_t n, double* out);

/// f and its gradient (forward-mode automatic differentiation): points n by dims ->
/// value n, grad n by dims.
void evalGradients(const Tape& tape, const double* points, size_t n, double* value, double* grad);

/// f on the grid xs (nx) x ys (ny) x zs (nz; nz = 1 and zs = {0} for 2 variables):
/// out[(k * ny + j) * nx + i] = f(xs[i], ys[j], zs[k]). Same bits as evalPoints at those
/// points; each clause is computed over only the axes it depends on. Parallel over k.
void evalGrid(const Tape& tape, const double* xs, size_t nx, const double* ys, size_t ny,
              const double* zs, size_t nz, double* out);

class TileProgram;  // internal: the lane-varying clauses compiled for tiles (tile_program.hpp)

/// The planes of evalGrid one at a time: the clauses that do not depend on z are computed once
/// (constructor), `plane` fills out[j * nx + i] = f(xs[i], ys[j], z) with the same bits as
/// evalGrid. `plane` is const and thread-safe with one Scratch per thread. The clauses over all
/// three axes run as one vectorised program over tiles of a row (struct-of-arrays registers).
class GridEvaluator {
 public:
  GridEvaluator(const Tape& tape, const double* xs, size_t nx, const double* ys, size_t ny);
  struct Scratch {
    std::vector<std::vector<double>> dyn;
    std::vector<double> rows, lanes;
    std::vector<double*> table;
  };
  void plane(double z, double* out, Scratch& scratch) const;
  /// f at n points of the plane z given by flat indices j * nx + i, same bits as `plane`
  /// (for sparse grids: the clauses over fewer axes are looked up, not recomputed).
  void points(double z, const int64_t* index, size_t n, double* out, Scratch& scratch) const;
  /// Points per tile of `plane`: a multiple of 4, at most 256 (plus rounding), splitting nx evenly.
  size_t tile() const { return tile_; }

 private:
  void prepare(double z, Scratch& scratch) const;  // the z-dependent clauses below 3-D
  size_t sxOf(uint8_t mk) const { return (mk & 1) ? nx_ : size_t(1); }
  size_t syOf(uint8_t mk) const { return (mk & 2) ? ny_ : size_t(1); }
  // room past the end of a line (an array along x), so a row's last tile reads within it
  size_t padOf(uint8_t mk) const { return (mk & 1) ? tile_ : size_t(0); }
  const std::vector<double>& store(size_t k, const Scratch& s) const {
    return (tape_.masks()[k] & 4) ? s.dyn[k] : stat_[k];
  }
  void operand(size_t k, size_t j, const std::vector<double>& store, const double** p,
               int* s) const {
    const uint8_t mk = tape_.masks()[k];
    *p = store.data() + ((mk & 2) ? j * sxOf(mk) : 0);
    *s = (mk & 1) ? 1 : 0;
  }
  const Tape& tape_;
  size_t nx_, ny_, tile_ = 4;
  std::vector<std::vector<double>> stat_;
  std::shared_ptr<const TileProgram> prog_;
};

/// Flag bits of an interval result.
enum IntervalFlag : uint8_t {
  /// f may be NaN somewhere in the box: undefined (sqrt/log of negatives, x/0, ...) or NaN of
  /// overflow (inf / inf, inf - inf, 0 * inf, sin/cos of inf). Sound: every box holding a point
  /// where evalPoints answers NaN has it (it may also be set where no point is NaN).
  kUndefined = 1,
  /// f is NaN at every point of the box (defined nowhere in it), where that can be proved:
  /// log / sqrt of an argument negative throughout (log(0) = -inf and sqrt(-0) = -0 are
  /// defined), pow of a finite negative base with an exponent that holds no integer, and any
  /// operation with such an operand (min / max too: they answer NaN for a NaN operand,
  /// point_ops.hpp), except pow(NaN, 0) = pow(1, NaN) = 1. Rigorous: evalPoints answers NaN at
  /// every point of a box so flagged. Always set with kUndefined.
  kNowhere = 2,
};

/// Rigorous interval enclosures of f over n boxes: lo, hi n by dims (box corners) ->
/// outLo, outHi n, such that every value f takes at a point of the box where it is defined
/// lies in [outLo, outHi]. With `rounded` (the default) every bound of every operation is rounded
/// outward (upward rounding mode plus negation for lower bounds; libm results widened by a few
/// ulps; sin/cos/tan extrema and poles located conservatively). rounded = false is the same
/// evaluator in round-to-nearest: not rigorous, kept to measure the cost of rounding and to show
/// that the containment tests can fail. The enclosures also hold the rounded point values of
/// evalPoints, infinities included, except NaN, which the flags report. flags (n, optional):
/// IntervalFlag bits (a kNowhere box has no defined value: its [outLo, outHi] means nothing). choices (n by tape.size(), optional): per min/max clause 1 if its first
/// operand is the result over the whole box, 2 if the second, 0 if undecided or if the operand
/// it would drop may be NaN in the box (a min/max of a NaN is NaN, point_ops.hpp): the tape
/// shortened by them (Tape::shorten) has the whole tape's values in the box, NaN included.
void evalIntervals(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                   double* outHi, uint8_t* flags = nullptr, uint8_t* choices = nullptr,
                   bool rounded = true);

/// Whether f may be NaN somewhere in the box lo..hi (dims each; kUndefined over it). Where not,
/// no box inside it is flagged either.
bool mayBeUndefined(const Tape& tape, const double* lo, const double* hi);
/// Whether some box inside lo..hi may be flagged kNowhere: f may be NaN in it and the tape has
/// a log, sqrt or pow clause (the sources of kNowhere). Where not, the meshers that use the
/// flags only to drop kNowhere boxes ask for none (their tests cost 10-20% of an interval
/// evaluation: 1 / (x - 0.25) alone is undefined somewhere, never throughout a box).
bool mayBeNowhere(const Tape& tape, const double* lo, const double* hi);

/// evalIntervals (rounded, no choices) for boxes of a lattice: along axis a a box is one of the
/// ranges [axisLo[a][r], axisHi[a][r]]. The clauses over one variable (sin(x), y^2, ...) are
/// evaluated once per range of their axis (constructor) and looked up, so a box costs only its
/// mixed clauses; the results have the same bits as evalIntervals on the boxes' corners.
class IntervalLattice {
 public:
  IntervalLattice(const Tape& tape, const std::vector<double> axisLo[3],
                  const std::vector<double> axisHi[3]);
  /// n boxes, box q being range keys[q * dims + a] along axis a. Thread-safe.
  void eval(const int32_t* keys, size_t n, double* outLo, double* outHi,
            uint8_t* flags = nullptr) const;

 private:
  const Tape& tape_;
  std::vector<double> values_[3];  // per axis: #ranges by #clauses intervals (lo, hi)
  std::vector<uint8_t> flags_[3];
};

/// Rigorous affine-arithmetic range of f over n boxes (AF1 forms: one noise symbol per variable
/// plus one accumulated error term, with every rounding error added to it). Polynomial clauses
/// keep the correlation (x - x = 0); other functions go through the interval evaluator.
void evalAffine(const Tape& tape, const double* lo, const double* hi, size_t n, double* outLo,
                double* outHi, bool rounded = true);

/// Rigorous enclosures of f and of its derivatives over n boxes by interval automatic
/// differentiation: forward mode on (value, gradient[, Hessian]) whose every entry is an
/// outward-rounded interval (the operations of evalIntervals), so that for every point x of a box
/// where f is twice differentiable, f(x), grad f(x) and Hess f(x) lie in the enclosures. At a kink
/// the box may hold (abs, min, max with both branches possible) the gradient enclosure is the
/// hull of the branches' (it contains Clarke's generalised gradient, which is what the mean-value
/// theorem of a Lipschitz function needs) and the Hessian enclosure is (-inf, inf).
/// lo, hi n by dims; value n by 2 (lo, hi); grad n by dims by 2; hess (order 2, else unused)
/// n by dims by dims by 2 (symmetric, both halves written). flags (optional, n): IntervalFlag
/// bits as evalIntervals'; choices as evalIntervals.
void evalIntervalDerivatives(const Tape& tape, const double* lo, const double* hi, size_t n,
                             int order, double* value, double* grad, double* hess,
                             uint8_t* flags = nullptr, uint8_t* choices = nullptr,
                             bool rounded = true);

/// The range oracles of implicit enumeration (each a rigorous enclosure of f over a box):
/// Interval = Moore's natural interval extension (evalIntervals); Affine = evalAffine;
/// MeanValue = f(c) + sum_i G_i(X) (X_i - c_i) with c the box centre, f(c) a rounded interval and
/// G the gradient enclosure; Taylor = f(c) + grad f(c).(X - c) + 1/2 (X - c)^T H(X) (X - c)
/// with grad f(c) and H(X) enclosed rigorously. Both centred forms are intersected with the
/// natural extension, and fall back to it where f may be undefined in the box (the forms need
/// f continuous on it). Best = the intersection of all four.
enum class Oracle : uint8_t { Interval, Affine, MeanValue, Taylor, Best };
/// "interval", "affine", "mean-value", "taylor", "best"; std::invalid_argument otherwise.
Oracle oracleFromName(const std::string& name);

/// Enclosures of f over n boxes by `oracle`: lo, hi n by dims -> outLo, outHi n. choices
/// (optional, n by tape.size()) as evalIntervals, from the natural extension the oracle computes
/// (for Affine: from the interval evaluator, run for them only when asked). rounded = false: the
/// same arithmetic without outward rounding (not rigorous; the mutation tests).
/// flags (optional, n): IntervalFlag bits of the natural extension (for Affine: an interval
/// pass run for them, shared with the choices').
void enclose(const Tape& tape, const double* lo, const double* hi, size_t n, Oracle oracle,
             double* outLo, double* outHi, uint8_t* choices = nullptr, bool rounded = true,
             uint8_t* flags = nullptr);

/// x0 + (x1 - x0) * i / n, exactly x1 at i = n: the one formula every grid and tree uses so
/// that neighbouring cells and methods agree bit for bit.
inline double lattice(double x0, double x1, int64_t i, int64_t n) {
  if (i == n) return x1;
  return x0 + (x1 - x0) * (static_cast<double>(i) / static_cast<double>(n));
}

}  // namespace lisse::implicit
