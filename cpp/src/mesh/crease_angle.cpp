#include "lisse/mesh/crease_angle.hpp"

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/unit_frame.hpp"
#include "lisse/mesh/manifold.hpp"

namespace lisse {
namespace {

void checkSharpness(double s, const char* name) {
  if (!std::isfinite(s) || s < 0)
    throw std::invalid_argument(std::string(name) + ": expected a finite number >= 0, got " +
                                std::to_string(s));
}

// Newell's normal of every face: twice the vector area, exact for planar polygons and a stated,
// orientation-consistent choice for non-planar ones. Not normalised (a zero vector marks a
// degenerate face); only its direction is used. Each face is taken from its first corner and
// divided by the power of two of its largest coordinate (core::frameExponent; exact): cross products of coordinates
// near 1e308 overflowed, of denormal ones vanished (a cube of side 1e-323 had no crease at
// 90 degrees), and of a small face far from the origin cancelled.
std::vector<glm::dvec3> newellNormals(const Mesh& mesh) {
  const auto& p = mesh.points();
  const auto& offsets = mesh.faceOffsets();
  const auto& fv = mesh.faceVertices();
  std::vector<glm::dvec3> normals(mesh.numFaces());
  for (int32_t f = 0; f < mesh.numFaces(); ++f) {
    const int32_t begin = offsets[f], end = offsets[f + 1];
    double largest = 0;
    for (int32_t c = begin; c < end; ++c)
      for (int k = 0; k < 3; ++k) largest = std::max(largest, std::abs(p[3 * fv[c] + k]));
    const int e = core::frameExponent(largest, 0);
    auto at = [&](int32_t v) {
      return glm::dvec3(std::ldexp(p[3 * v], -e), std::ldexp(p[3 * v + 1], -e),
                        std::ldexp(p[3 * v + 2], -e));
    };
    const glm::dvec3 origin = at(fv[begin]);
    glm::dvec3 n(0.0);
    for (int32_t c = begin; c < end; ++c)
      n += glm::cross(at(fv[c]) - origin, at(fv[c + 1 < end ? c + 1 : begin]) - origin);
    normals[f] = n;
  }
  return normals;
}

}  // namespace

CreaseByAngleResult creaseByAngle(Mesh& mesh, double degrees, double sharpness,
                                  bool keepExisting, double cornerSharpness) {
  if (!std::isfinite(degrees) || degrees < 0 || degrees >= 180)
    throw std::invalid_argument("degrees: expected an angle in [0, 180), got " +
                                std::to_string(degrees));
  checkSharpness(sharpness, "sharpness");
  checkSharpness(cornerSharpness, "corners");

  // Each manifold edge's faces from its corners (no half-edges needed: any connectivity works).
  const std::vector<uint8_t> manifold = manifoldEdgeFlags(mesh);
  std::vector<int32_t> faceA(mesh.numEdges(), -1), faceB(mesh.numEdges(), -1);
  const auto& offsets = mesh.faceOffsets();
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t c = offsets[f]; c < offsets[f + 1]; ++c) {
      const int32_t e = mesh.faceEdges()[c];
      (faceA[e] < 0 ? faceA[e] : faceB[e]) = f;
    }
  const auto& ev = mesh.edgeVertices();
  const std::vector<glm::dvec3> normals = newellNormals(mesh);
  const double threshold = glm::radians(degrees);

  std::vector<double> edgeSharp = mesh.edgeSharpness();
  std::vector<double> vertexSharp = mesh.vertexSharpness();
  if (!keepExisting) {
    std::fill(edgeSharp.begin(), edgeSharp.end(), 0.0);
    std::fill(vertexSharp.begin(), vertexSharp.end(), 0.0);
  }

  CreaseByAngleResult result;
  std::vector<int32_t> selectedAt(mesh.numVertices(), 0);
  for (int32_t e = 0; e < mesh.numEdges(); ++e) {
    const int32_t f0 = faceA[e], f1 = faceB[e];
    // Boundary edges are the boundary rule's business; a non-manifold edge (more than two
    // faces, or two inconsistently oriented ones) has no dihedral angle: both are untouched.
    if (!manifold[e] || f1 < 0) continue;
    const glm::dvec3 &n0 = normals[f0], &n1 = normals[f1];
    const double sine = glm::length(glm::cross(n0, n1)), cosine = glm::dot(n0, n1);
    if (sine == 0.0 && cosine == 0.0) continue;  // a degenerate face: no angle to speak of
    // atan2 keeps small and near-180 angles accurate where acos of a dot product would not.
    if (std::atan2(sine, cosine) <= threshold) continue;
    edgeSharp[e] = std::max(edgeSharp[e], sharpness);
    ++result.edges;
    ++selectedAt[ev[2 * e]];
    ++selectedAt[ev[2 * e + 1]];
  }
  if (cornerSharpness > 0)
    for (int32_t v = 0; v < mesh.numVertices(); ++v)
      if (selectedAt[v] == 1 || selectedAt[v] >= 3) {
        vertexSharp[v] = std::max(vertexSharp[v], cornerSharpness);
        ++result.corners;
      }
  mesh.setAllEdgeSharpness(std::move(edgeSharp));
  mesh.setAllVertexSharpness(std::move(vertexSharp));
  return result;
}

}  // namespace lisse
