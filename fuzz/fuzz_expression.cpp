// libFuzzer target: the expression parser (lisse::implicit::compile) and, for what compiles,
// the rigour of the interval evaluator: at points of a box, every finite value of the point
// evaluator must lie in the box's interval enclosure. A violation aborts (a silent wrong answer
// is a finding like a crash).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/tape.hpp"

namespace {

// Boxes with corners at awkward places: zero, negatives, integers, large magnitudes.
constexpr double kCorners[][2] = {{-2.0, 2.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.5, 3.0},
                                  {-3.0, -0.5}, {700.0, 720.0}, {-1e-3, 1e-3}, {2.0, 2.0}};
constexpr int kBoxes = sizeof(kCorners) / sizeof(kCorners[0]);
constexpr int kSamples = 5;  // per axis: the corners, the middle, quarter points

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
  for (int bx = 0; bx < kBoxes; ++bx)
    for (int by = 0; by < kBoxes; by += 3) {
      const double lo[2] = {kCorners[bx][0], kCorners[by][0]};
      const double hi[2] = {kCorners[bx][1], kCorners[by][1]};
      double ilo, ihi;
      lisse::implicit::evalIntervals(*tape, lo, hi, 1, &ilo, &ihi);
      double pts[2 * kSamples * kSamples], vals[kSamples * kSamples];
      for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
          const double s = i / double(kSamples - 1), t = j / double(kSamples - 1);
          pts[2 * (i * kSamples + j)] = i == kSamples - 1 ? hi[0] : lo[0] + (hi[0] - lo[0]) * s;
          pts[2 * (i * kSamples + j) + 1] = j == kSamples - 1 ? hi[1] : lo[1] + (hi[1] - lo[1]) * t;
        }
      lisse::implicit::evalPoints(*tape, pts, kSamples * kSamples, vals);
      for (int k = 0; k < kSamples * kSamples; ++k)
        if (std::isfinite(vals[k]) && !(ilo <= vals[k] && vals[k] <= ihi)) {
          std::fprintf(stderr, "enclosure violated: f(%.17g, %.17g) = %.17g not in [%.17g, %.17g]"
                       " for box [%g, %g] x [%g, %g]\n  %s\n", pts[2 * k], pts[2 * k + 1],
                       vals[k], ilo, ihi, lo[0], hi[0], lo[1], hi[1], text.c_str());
          std::abort();
        }
    }
  return 0;
}
