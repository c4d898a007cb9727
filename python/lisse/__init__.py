"""lisse: smooth shapes from Python at native speed.

Meshes on OpenMesh half-edges with crease sharpness, corners, holes and UVs; mesh files (OBJ with
OpenSubdiv's tags, OFF, PLY, STL, and USD through lisse.usd with usd-core); Catmull-Clark, Loop and bilinear subdivision with OpenSubdiv's
semi-sharp creases, from our own kernels or through OpenSubdiv for cross-validation.

>>> import lisse
>>> m = lisse.read("cube.obj")
>>> fine = lisse.subdivide(m, levels=3)
>>> fine.points.shape, fine.edge_sharpness.max()
"""
from . import _lisse, curves, implicit, schemes, shapes, surfaces, svg, usd
from ._lisse import TopologyError
from ._lisse.mesh import Mesh
from .files import read, write
from .convert import from_pyvista, from_soup, from_trimesh, to_pyvista, to_soup, to_trimesh, triangulate
from .schemes import icosphere, icosphere_table, subdivide_curve
from .schemes import limit_points as curve_limit_points
from .subdivision import SubdivisionPlan, refine_face_varying, subdivide
from .limit import SubdivisionSurface
from .memory import MemoryLimitError, get_memory_limit, set_memory_limit

# The curve schemes' limit points under their former name (an alias of curve_limit_points; the
# limit of a subdivision surface's vertices is SubdivisionSurface.vertex_limits).
limit_points = curve_limit_points

__version__ = "0.1.0"

# Conversions as methods too, so each representation is one call away from a Mesh.
Mesh.from_soup = staticmethod(from_soup)
Mesh.to_soup = to_soup
Mesh.to_pyvista = to_pyvista
Mesh.to_trimesh = to_trimesh
Mesh.from_pyvista = staticmethod(from_pyvista)
Mesh.from_trimesh = staticmethod(from_trimesh)

# find_edge and crease_by_angle check their scalars in lisse's words first
from . import _mesh_checks  # noqa: E402

_mesh_checks.install()

__all__ = ["Mesh", "TopologyError", "read", "write", "subdivide", "SubdivisionPlan", "shapes",
           "schemes", "usd", "curves", "surfaces", "svg", "implicit", "subdivide_curve", "curve_limit_points", "limit_points", "icosphere", "icosphere_table", "from_soup", "to_soup", "to_pyvista",
           "from_pyvista", "to_trimesh", "from_trimesh", "triangulate", "SubdivisionSurface", "refine_face_varying",
           "MemoryLimitError", "set_memory_limit", "get_memory_limit"]
