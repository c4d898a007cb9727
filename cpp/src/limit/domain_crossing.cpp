#include "domain_crossing.hpp"

#include <cmath>

namespace lisse::limit::detail {

using glm::dvec2;

namespace {
const dvec2 kQuad[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
const dvec2 kTriangle[3] = {{0, 0}, {1, 0}, {0, 1}};
}  // namespace

DomainCrossing::DomainCrossing(const Mesh& cage, bool loop, const std::vector<uint8_t>& skip)
    : cage_(cage), loop_(loop), skip_(skip) {
  const auto& sizes = cage.faceSizes();
  const auto& offsets = cage.faceOffsets();
  const auto& fv = cage.faceVertices();
  cornerStart_.assign(static_cast<size_t>(cage.numVertices()) + 1, 0);
  for (int32_t v : fv) ++cornerStart_[static_cast<size_t>(v) + 1];
  for (size_t v = 1; v < cornerStart_.size(); ++v) cornerStart_[v] += cornerStart_[v - 1];
  std::vector<int32_t> next(cornerStart_.begin(), cornerStart_.end() - 1);
  corners_.resize(2 * fv.size());
  for (int32_t f = 0; f < cage.numFaces(); ++f)
    for (int32_t k = 0; k < sizes[f]; ++k) {
      const int32_t at = next[fv[offsets[f] + k]]++;
      corners_[2 * at] = f, corners_[2 * at + 1] = k;
    }
}

dvec2 DomainCrossing::tile(int32_t f, int32_t i) const { return tileOf(cage_.faceSizes()[f], i); }

DomainPoint DomainCrossing::onEdge(int32_t f, int32_t k, double t) const {
  const int32_t n = cage_.faceSizes()[f];
  DomainPoint p;
  p.face = f;
  if (loop_ || n == 4) {
    const dvec2* c = loop_ ? kTriangle : kQuad;
    p.uv = c[k] + t * (c[(k + 1) % n] - c[k]);
  } else if (t <= 0.5) {  // sub-face k's side from vertex k
    p.lo = tile(f, k), p.hi = p.lo + 0.5, p.uv = p.lo + dvec2(t, 0.0);
  } else {  // sub-face k + 1's side from vertex k + 1
    p.lo = tile(f, (k + 1) % n), p.hi = p.lo + 0.5, p.uv = p.lo + dvec2(0.0, 1.0 - t);
  }
  return p;
}

bool DomainCrossing::opposite(int32_t f, int32_t k, int32_t& g, int32_t& j) const {
  const auto& sizes = cage_.faceSizes();
  const auto& offsets = cage_.faceOffsets();
  const auto& fv = cage_.faceVertices();
  const int32_t a = fv[offsets[f] + k], b = fv[offsets[f] + (k + 1) % sizes[f]];
  int forward = 0, backward = 0;
  for (int32_t c = cornerStart_[a]; c < cornerStart_[a + 1]; ++c) {
    const int32_t h = corners_[2 * c], i = corners_[2 * c + 1], m = sizes[h];
    if (fv[offsets[h] + (i + 1) % m] == b) ++forward;  // h's edge i runs a -> b
    if (fv[offsets[h] + (i + m - 1) % m] == b) ++backward, g = h, j = (i + m - 1) % m;  // b -> a
  }
  return forward == 1 && backward == 1;
}

bool DomainCrossing::cross(const DomainPoint& p, Side side, DomainPoint& out) const {
  const int32_t f = p.face, n = cage_.faceSizes()[f];
  const dvec2 uv = p.uv;
  int32_t k;   // the cage edge crossed
  double t;    // the fraction along it from its vertex k
  if (loop_) {
    if (side == Side::VMin) k = 0, t = uv.x;
    else if (side == Side::UMin) k = 2, t = 1.0 - uv.y;
    else k = 1, t = uv.y;  // (u = 1 or v = 1 is a corner on the hypotenuse)
  } else if (n == 4) {
    switch (side) {
      case Side::VMin: k = 0, t = uv.x; break;
      case Side::UMax: k = 1, t = uv.y; break;
      case Side::VMax: k = 2, t = 1.0 - uv.x; break;
      default: k = 3, t = 1.0 - uv.y; break;
    }
  } else {
    const int32_t i = subFaceAt(n, p.lo);
    const dvec2 st = 2.0 * (uv - p.lo);
    switch (side) {
      case Side::VMin: k = i, t = st.x / 2; break;
      case Side::UMin: k = (i + n - 1) % n, t = 1.0 - st.y / 2; break;
      default: {  // the sides at the face's centre: sub-face i + 1's (t, 1), i - 1's (1, s)
        const bool up = side == Side::UMax;
        out.face = f;
        out.lo = tile(f, (i + (up ? 1 : n - 1)) % n), out.hi = out.lo + 0.5;
        out.uv = out.lo + (up ? dvec2(st.y / 2, 0.5) : dvec2(0.5, st.x / 2));
        return true;
      }
    }
  }
  int32_t g, j;
  if (!opposite(f, k, g, j) || skip_[g]) return false;
  out = onEdge(g, j, 1.0 - t);
  return true;
}

}  // namespace lisse::limit::detail
