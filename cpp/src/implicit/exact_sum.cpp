// Exact long accumulation of products of doubles (see exact_sum.hpp).
#include "lisse/implicit/exact_sum.hpp"

#include <cmath>
#include <stdexcept>

namespace lisse::implicit {
namespace {

// |x| = m * 2^e with m a 53-bit integer (x != 0, finite).
void split(double x, uint64_t* m, int* e) {
  int k;
  const double f = std::frexp(std::fabs(x), &k);  // [0.5, 1) * 2^k
  *m = static_cast<uint64_t>(std::ldexp(f, 53));
  *e = k - 53;
}

// limbs += m * 2^offset, m < 2^128, offset >= 0
void addShifted(std::vector<uint64_t>& limbs, unsigned __int128 m, int offset) {
  const int limb = offset / 64, shift = offset % 64;
  const uint64_t lo = static_cast<uint64_t>(m), hi = static_cast<uint64_t>(m >> 64);
  const uint64_t v[3] = {lo << shift, (hi << shift) | (shift ? lo >> (64 - shift) : 0),
                         shift ? hi >> (64 - shift) : 0};
  unsigned __int128 carry = 0;
  for (size_t i = static_cast<size_t>(limb); i < limbs.size(); ++i) {
    const size_t k = i - static_cast<size_t>(limb);
    if (k >= 3 && carry == 0) break;
    carry += static_cast<unsigned __int128>(limbs[i]) + (k < 3 ? v[k] : 0);
    limbs[i] = static_cast<uint64_t>(carry);
    carry >>= 64;
  }
}

}  // namespace

void ExactSum::addProduct(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b))
    throw std::invalid_argument("ExactSum: a non-finite number");
  if (a == 0 || b == 0) return;
  uint64_t ma, mb;
  int ea, eb;
  split(a, &ma, &ea);
  split(b, &mb, &eb);
  const unsigned __int128 m = static_cast<unsigned __int128>(ma) * mb;  // < 2^106
  addShifted((a < 0) != (b < 0) ? negative_ : positive_, m, ea + eb - kLowExponent);
}

void ExactSum::addBox(const double* box) {
  // (x1 - x0)(y1 - y0) = x1 y1 - x1 y0 - x0 y1 + x0 y0, each product exact
  addProduct(box[1], box[3]);
  addProduct(-box[1], box[2]);
  addProduct(-box[0], box[3]);
  addProduct(box[0], box[2]);
}

}  // namespace lisse::implicit
