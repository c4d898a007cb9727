#pragma once
/// Exact sums of products of doubles, for the rigorous area bounds of implicit regions: the
/// proven cells are float boxes, and the measure of their union is the exact sum of their float
/// areas (x1 - x0)(y1 - y0), which no double sum reproduces. A fixed-point accumulator (a
/// Kulisch long accumulator) spanning every product of two finite doubles holds it exactly:
/// value = (positive - negative) * 2^kLowExponent, each a little-endian array of 64-bit limbs.
#include <cstdint>
#include <vector>

namespace lisse::implicit {

class ExactSum {
 public:
  /// Weight of bit 0: below the smallest product of two subnormals' integer mantissas.
  static constexpr int kLowExponent = -2368;
  static constexpr int kLimbs = 70;  // up to 2^(4480 - 2368): products of two doubles, summed

  ExactSum() : positive_(kLimbs, 0), negative_(kLimbs, 0) {}
  /// Adds a * b exactly (a, b finite; throws std::invalid_argument otherwise).
  void addProduct(double a, double b);
  /// Adds the area (x1 - x0) * (y1 - y0) of the box {x0, x1, y0, y1} exactly.
  void addBox(const double* box);

  const std::vector<uint64_t>& positive() const { return positive_; }
  const std::vector<uint64_t>& negative() const { return negative_; }

 private:
  std::vector<uint64_t> positive_, negative_;
};

}  // namespace lisse::implicit
