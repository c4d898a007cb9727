#pragma once
/// The icosphere: the icosahedron split `level` times 1 -> 4 at edge midpoints (the midpoint
/// scheme), every vertex pushed out to the sphere after each split, and the measures of how well
/// it approximates the sphere.
#include "lisse/mesh/mesh.hpp"

namespace lisse::schemes {

constexpr int kMaxIcosphereLevel = 10;  ///< 20 * 4^10 = 20,971,520 triangles

/// 20 * 4^level triangles (outward), all vertices at distance `radius` from the origin.
/// level: 0..kMaxIcosphereLevel; radius: finite and > 0 (std::invalid_argument otherwise).
/// Vertex and face order: the midpoint scheme's (old vertices first).
Mesh icosphere(int level, double radius = 1.0);

/// How a triangle mesh around the origin approximates the sphere of `radius`.
struct SphereFit {
  int32_t triangles = 0;
  double edgeMin = 0, edgeMean = 0, edgeMax = 0;
  /// The largest distance of the flat triangles from the sphere over the whole surface: radius
  /// minus the closest approach of any triangle to the centre (exact closest point per triangle:
  /// interior, edge or vertex).
  double deviation = 0;
  /// The same measured only at the vertices: max | |p| - radius |.
  double vertexDeviation = 0;
};

/// For triangle meshes (TopologyError naming the first other face).
SphereFit sphereFit(const Mesh& mesh, double radius);

}  // namespace lisse::schemes
