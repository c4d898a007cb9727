// The icosphere and its fit to the sphere (see lisse/schemes/icosphere.hpp).
#include "lisse/schemes/icosphere.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "lisse/core/errors.hpp"
#include "lisse/schemes/schemes.hpp"

namespace lisse::schemes {
namespace {

Mesh icosahedron() {
  const double t = (1 + std::sqrt(5.0)) / 2;
  const double p[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                           {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                           {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  const double scale = 1.0 / std::sqrt(1 + t * t);
  std::vector<double> points;
  for (const auto& q : p)
    for (double c : q) points.push_back(c * scale);
  std::vector<int32_t> faces = {0, 11, 5, 0, 5, 1,  0, 1, 7,  0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                                11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                                3, 8, 9, 4, 9, 5,  2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  return Mesh(std::move(points), std::vector<int32_t>(20, 3), std::move(faces));
}

glm::dvec3 at(const std::vector<double>& P, int32_t v) {
  return glm::dvec3(P[3 * v], P[3 * v + 1], P[3 * v + 2]);
}

// Distance from the origin to the segment p-q.
double segmentDistance(const glm::dvec3& p, const glm::dvec3& q) {
  const glm::dvec3 d = q - p;
  const double t = std::clamp(-glm::dot(p, d) / std::max(glm::dot(d, d), 1e-300), 0.0, 1.0);
  return glm::length(p + t * d);
}

// Distance from the origin to the triangle: the plane's foot when it falls inside, else the
// nearest edge.
double triangleDistance(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
  const double h = glm::dot(a, n);
  const glm::dvec3 foot = h * n;
  bool inside = true;
  for (const auto& [p, q] : {std::pair{a, b}, {b, c}, {c, a}})
    inside = inside && glm::dot(glm::cross(q - p, foot - p), n) >= -1e-15;
  if (inside) return std::abs(h);
  return std::min({segmentDistance(a, b), segmentDistance(b, c), segmentDistance(c, a)});
}

}  // namespace

Mesh icosphere(int level, double radius) {
  if (level < 0 || level > kMaxIcosphereLevel)
    throw std::invalid_argument("levels: expected an integer 0.." +
                                std::to_string(kMaxIcosphereLevel) + ", got " + std::to_string(level));
  if (!(radius > 0) || !std::isfinite(radius))
    throw std::invalid_argument("radius: expected a positive number, got " + std::to_string(radius));
  Mesh m = icosahedron();
  SchemeOptions o;
  o.buildMatrices = false;
  for (int l = 0; l < level; ++l) {
    m = subdivide(m, Scheme::Midpoint, 1, o).mesh;
    std::vector<double> P = m.points();
    for (size_t v = 0; v < P.size() / 3; ++v) {
      const double len = glm::length(glm::dvec3(P[3 * v], P[3 * v + 1], P[3 * v + 2]));
      for (int c = 0; c < 3; ++c) P[3 * v + c] /= len;
    }
    m.setPoints(std::move(P));
  }
  std::vector<double> P = m.points();
  for (double& c : P) c *= radius;
  m.setPoints(std::move(P));
  return m;
}

SphereFit sphereFit(const Mesh& m, double radius) {
  if (!m.isTriangleMesh()) {
    for (int32_t f = 0; f < m.numFaces(); ++f)
      if (m.faceSizes()[f] != 3)
        throw TopologyError("sphere fit: face " + std::to_string(f) + " has " +
                            std::to_string(m.faceSizes()[f]) + " vertices, expected triangles");
  }
  const auto& P = m.points();
  SphereFit fit;
  fit.triangles = m.numFaces();
  const auto& ev = m.edgeVertices();
  const int32_t ne = m.numEdges();
  double sum = 0.0;
  fit.edgeMin = ne ? INFINITY : 0.0;
  for (int32_t e = 0; e < ne; ++e) {
    const double len = glm::distance(at(P, ev[2 * e]), at(P, ev[2 * e + 1]));
    fit.edgeMin = std::min(fit.edgeMin, len);
    fit.edgeMax = std::max(fit.edgeMax, len);
    sum += len;
  }
  fit.edgeMean = ne ? sum / ne : 0.0;
  double closest = INFINITY;
  const auto& fv = m.faceVertices();
  for (int32_t f = 0; f < m.numFaces(); ++f)
    closest = std::min(closest, triangleDistance(at(P, fv[3 * f]), at(P, fv[3 * f + 1]),
                                                 at(P, fv[3 * f + 2])));
  fit.deviation = radius - closest;
  for (int32_t v = 0; v < m.numVertices(); ++v)
    fit.vertexDeviation = std::max(fit.vertexDeviation, std::abs(glm::length(at(P, v)) - radius));
  return fit;
}

}  // namespace lisse::schemes
