// libFuzzer target: the expression parser (lisse::implicit::compile) and, for what compiles,
// the evaluators' promises at points of boxes (a violation aborts: a silent wrong answer is a
// finding like a crash):
//  - every value of the point evaluator that is not NaN lies in the box's interval enclosure
//    (the natural extension contains the rounded point values too, infinities included, so this
//    holds bit for bit), and a NaN point value has the box flagged kUndefined (domain errors and
//    NaN of overflow alike: inf / inf, inf - inf, 0 * inf, sin(inf));
//  - a box flagged kNowhere (f proved NaN throughout) is flagged kUndefined too, and every
//    sample point of it is NaN;
//  - the tape shortened by the box's min/max choices (Tape::shorten) has the full tape's values
//    at the box's points, NaN included (a decided min/max is its kept operand there, and a
//    branch that may be NaN somewhere in the box is never dropped; the seeds *_overflow_nan*
//    are the long runs' findings from before NaN of overflow was flagged);
//  - evalGrid on the box's sample lines has the same bits as evalPoints (documented).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/tape.hpp"

namespace {

// Boxes with corners at awkward places: zero, negatives, integers, large magnitudes.
constexpr double kCorners[][2] = {{-2.0, 2.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.5, 3.0},
                                  {-3.0, -0.5}, {700.0, 720.0}, {-1e-3, 1e-3}, {2.0, 2.0}};
constexpr int kBoxes = sizeof(kCorners) / sizeof(kCorners[0]);
constexpr int kSamples = 5;  // per axis: the corners, the middle, quarter points

// The same bits, or both NaN (a NaN's payload may differ between evaluators).
bool same(double a, double b) {
  return std::isnan(a) ? std::isnan(b) : std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;  // long inputs only slow the search down
  const std::string text(reinterpret_cast<const char*>(data), size);
  lisse::implicit::TapePtr tape;
  try {
    tape = lisse::implicit::compile(text, "xy");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  std::vector<uint8_t> choices;
  for (int bx = 0; bx < kBoxes; ++bx)
    for (int by = 0; by < kBoxes; by += 3) {
      const double lo[2] = {kCorners[bx][0], kCorners[by][0]};
      const double hi[2] = {kCorners[bx][1], kCorners[by][1]};
      double ilo, ihi;
      uint8_t flag = 0;
      choices.assign(tape->size(), 0);
      lisse::implicit::evalIntervals(*tape, lo, hi, 1, &ilo, &ihi, &flag, choices.data());
      // the samples: row-major over (x index j, y index i), as evalGrid's out[i * nx + j]
      double xs[kSamples], ys[kSamples], pts[2 * kSamples * kSamples], vals[kSamples * kSamples];
      for (int j = 0; j < kSamples; ++j) {
        xs[j] = lisse::implicit::lattice(lo[0], hi[0], j, kSamples - 1);
        ys[j] = lisse::implicit::lattice(lo[1], hi[1], j, kSamples - 1);
      }
      for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
          pts[2 * (i * kSamples + j)] = xs[j];
          pts[2 * (i * kSamples + j) + 1] = ys[i];
        }
      lisse::implicit::evalPoints(*tape, pts, kSamples * kSamples, vals);
      auto fail = [&](const char* what, int k, double got) {
        std::fprintf(stderr, "%s: f(%.17g, %.17g) = %.17g, got %.17g; interval [%.17g, %.17g]"
                     " flags %d for box [%g, %g] x [%g, %g]\n  %s\n", what, pts[2 * k],
                     pts[2 * k + 1], vals[k], got, ilo, ihi, flag, lo[0], hi[0], lo[1], hi[1],
                     text.c_str());
        std::abort();
      };
      if ((flag & lisse::implicit::kNowhere) && !(flag & lisse::implicit::kUndefined))
        fail("a box flagged nowhere defined but not undefined", 0, vals[0]);
      for (int k = 0; k < kSamples * kSamples; ++k) {
        if (std::isnan(vals[k]) && !(flag & lisse::implicit::kUndefined))
          fail("NaN point value in a box not flagged undefined", k, vals[k]);
        if (!std::isnan(vals[k]) && (flag & lisse::implicit::kNowhere))
          fail("defined point value in a box flagged nowhere defined", k, vals[k]);
        if (!std::isnan(vals[k]) && !(ilo <= vals[k] && vals[k] <= ihi))
          fail("enclosure violated", k, vals[k]);
      }
      double other[kSamples * kSamples];
      if (const lisse::implicit::TapePtr shorter = tape->shorten(choices.data())) {
        lisse::implicit::evalPoints(*shorter, pts, kSamples * kSamples, other);
        for (int k = 0; k < kSamples * kSamples; ++k)  // (a min(-0, 0) may keep either 0)
          if (std::isnan(vals[k]) ? !std::isnan(other[k]) : vals[k] != other[k])
            fail("shortened tape differs", k, other[k]);
      }
      const double z = 0.0;
      lisse::implicit::evalGrid(*tape, xs, kSamples, ys, kSamples, &z, 1, other);
      for (int k = 0; k < kSamples * kSamples; ++k)
        if (!same(vals[k], other[k])) fail("evalGrid differs from evalPoints", k, other[k]);
    }
  return 0;
}
