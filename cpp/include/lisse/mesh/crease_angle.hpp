#pragma once
/// Creases from the geometry: the sharp edges of scanned or CAD meshes, found by the dihedral
/// angle between the two faces of each edge (OpenSubdiv leaves this to the user; its issue #1063
/// suggests exactly a normal-angle threshold).
#include <cstdint>

#include "lisse/mesh/mesh.hpp"

namespace lisse {

struct CreaseByAngleResult {
  int32_t edges = 0;    ///< edges whose angle exceeded the threshold
  int32_t corners = 0;  ///< vertices given corner sharpness
};

/// Sets `sharpness` on every interior edge whose dihedral angle exceeds `degrees`: the angle
/// between the normals of its two faces (0 for a flat pair, up to 180 for a fold). Each face's
/// normal is Newell's normal (the vector area), so non-planar polygons have one stated normal;
/// an edge next to a face of zero area is never selected. Boundary edges are untouched, and so
/// are non-manifold edges (lisse::nonManifoldEdges: more than two faces or two inconsistently
/// oriented ones have no dihedral angle); any connectivity is accepted.
///
/// keepExisting: true keeps every sharpness already on the mesh (a selected edge gets the larger
/// of its own and `sharpness`); false first clears all edge and corner sharpness.
/// cornerSharpness > 0: also sets that corner sharpness (again the larger one when keeping) on
/// every vertex where three or more selected edges meet or where a chain of selected edges ends
/// (exactly one selected edge); 0 sets no corners.
///
/// Throws std::invalid_argument when degrees is not in [0, 180) or a sharpness is not finite
/// and >= 0. The result does not depend on the thread count (the work is serial and O(E + F)).
CreaseByAngleResult creaseByAngle(Mesh& mesh, double degrees, double sharpness,
                                  bool keepExisting, double cornerSharpness);

}  // namespace lisse
