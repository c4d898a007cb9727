// Uniform tessellations: the nu x nv parameter grid of a rectangle-domain surface, and the
// n^2-triangle grid of a triangle-domain one.
#include <stdexcept>
#include <string>
#include <utility>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {

Tessellation tessellateUniform(const Surface& s, int64_t nu, int64_t nv, bool triangles) {
  detail::requirePlanarOrSpatial(s, "tessellate");
  if (nu < 1 || nv < 1)
    throw std::invalid_argument("nu, nv must be >= 1, got " + std::to_string(nu) + ", " +
                                std::to_string(nv));
  if ((nu + 1) > kMaxGridPoints / (nv + 1))
    throw std::invalid_argument("nu, nv: a " + std::to_string(nu) + " x " + std::to_string(nv) +
                                " grid is over the limit of 2^26 grid points");
  const size_t cells = static_cast<size_t>(nu * nv);
  std::vector<int32_t> sizes;
  detail::CornerRows rows;
  auto corner = [&](int64_t i, int64_t j) { rows.lookUp(i, j); };
  if (triangles) {
    sizes.assign(2 * cells, 3);
    rows.reserve(6 * cells);
    for (int half = 0; half < 2; ++half)
      for (int64_t i = 0; i < nu; ++i)
        for (int64_t j = 0; j < nv; ++j) {
          corner(i, j);
          if (half == 0) corner(i + 1, j);
          corner(i + 1, j + 1);
          if (half == 1) corner(i, j + 1);
        }
  } else {
    sizes.assign(cells, 4);
    rows.reserve(4 * cells);
    for (int64_t i = 0; i < nu; ++i)
      for (int64_t j = 0; j < nv; ++j) corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1);
  }
  detail::LatticePoints points(s, nu, nv);
  std::vector<int32_t> cornerRows = std::move(rows).resolve(points);
  return detail::assemble(points, poleSides(s), sizes, std::move(cornerRows));
}

Tessellation tessellateTriangle(const Surface& s, int64_t n) {
  detail::requirePlanarOrSpatial(s, "tessellate_triangle");
  if (n < 1 || (n + 1) * (n + 2) / 2 > kMaxGridPoints)
    throw std::invalid_argument("n: expected 1..8190 (at most 2^26 grid points), got " +
                                std::to_string(n));
  // Node (i, j) (i + j <= n) is row j (n + 1) - j (j - 1) / 2 + i, as BezierTriangle.index.
  auto index = [n](int64_t i, int64_t j) {
    return static_cast<int32_t>(j * (n + 1) - j * (j - 1) / 2 + i);
  };
  const size_t nodes = static_cast<size_t>((n + 1) * (n + 2) / 2);
  std::vector<double> st;
  st.reserve(2 * nodes);
  for (int64_t j = 0; j <= n; ++j)
    for (int64_t i = 0; i <= n - j; ++i) {
      st.push_back(static_cast<double>(i) / static_cast<double>(n));
      st.push_back(static_cast<double>(j) / static_cast<double>(n));
    }
  const int d = s.dimension();
  std::vector<double> P(nodes * d), xyz(3 * nodes, 0.0);
  s.evaluate(st.data(), nodes, P.data());
  for (size_t k = 0; k < nodes; ++k)
    for (int c = 0; c < d; ++c) xyz[3 * k + c] = P[k * d + c];
  std::vector<int32_t> corners;
  corners.reserve(static_cast<size_t>(3 * n * n));
  for (int64_t j = 0; j < n; ++j)
    for (int64_t i = 0; i < n - j; ++i) {
      corners.insert(corners.end(), {index(i, j), index(i + 1, j), index(i, j + 1)});
      if (i + j + 2 <= n)
        corners.insert(corners.end(), {index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  std::vector<int32_t> sizes(corners.size() / 3, 3);
  return Tessellation{Mesh(std::move(xyz), std::move(sizes), std::move(corners)), std::move(st)};
}

}  // namespace lisse::surfaces
