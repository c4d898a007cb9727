"""The representations of the field, each one call away: polygon soup <-> indexed Mesh, and
Mesh <-> pyvista.PolyData / trimesh.Trimesh (when those packages are installed)."""
from __future__ import annotations

import numpy as np

from . import _lisse
from ._validate import _int_array, converted, mesh_argument, real_array, real_number


def from_soup(corners, face_sizes=None, tolerance: float = 0.0) -> "_lisse.mesh.Mesh":
    """Welds a polygon soup (every face lists its own corner positions, as STL does) into an
    indexed Mesh. corners: (F, k, 3) for faces of one size, or (C, 3) with face_sizes (F,).
    Corners closer than `tolerance` become one vertex (0 merges exact duplicates only).

    >>> tri = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0], [0, 1, 0]]]
    >>> lisse.from_soup(tri).n_vertices
    4
    """
    c = real_array(corners, "corners", convert=False)  # the shape before any copy
    if c.ndim == 3 and c.shape[2] == 3:
        if face_sizes is not None:
            raise ValueError("face_sizes: not needed for an (F, k, 3) soup")
        face_sizes = np.full(c.shape[0], c.shape[1], dtype=np.int32)
        c = converted(c, "corners").reshape(-1, 3)
    elif c.ndim != 2 or c.shape[1] != 3 or face_sizes is None:
        raise ValueError(f"corners: expected (F, k, 3), or (C, 3) with face_sizes; got {c.shape}")
    sizes = _int_array(face_sizes, "face_sizes").reshape(-1)  # checked at full width
    if int(sizes.sum()) != c.shape[0]:
        raise ValueError(f"face_sizes: sum {int(sizes.sum())} != {c.shape[0]} corners")
    c = converted(c, "corners")
    tolerance = real_number(tolerance, "tolerance")
    if not np.isfinite(tolerance) or tolerance < 0:
        raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance}")
    if not np.all(np.isfinite(c)):
        raise ValueError("corners: non-finite coordinate")
    points, face_vertices = _lisse.mesh.weld(np.ascontiguousarray(c), tolerance=float(tolerance))
    return _lisse.mesh.Mesh(points, face_sizes=sizes, face_vertices=face_vertices)


def to_soup(mesh):
    """-> (corners (C, 3), face_sizes (F,)): every face with its own copies of its corner
    positions; corners is (F, k, 3) when all faces have k corners."""
    mesh_argument(mesh)
    corners = np.asarray(mesh.points)[np.asarray(mesh.face_vertices)]
    sizes = np.array(mesh.face_sizes)
    if sizes.size and np.all(sizes == sizes[0]):
        return corners.reshape(sizes.size, int(sizes[0]), 3), sizes
    return corners, sizes


def triangulate(mesh) -> np.ndarray:
    """(T, 3) int32 fan triangulation of every face (for renderers and trimesh)."""
    mesh_argument(mesh)
    sizes = np.asarray(mesh.face_sizes)
    offsets = np.asarray(mesh.face_offsets)
    fv = np.asarray(mesh.face_vertices)
    tris_per_face = sizes - 2
    face_of = np.repeat(np.arange(sizes.size), tris_per_face)
    local = np.arange(tris_per_face.sum()) - np.repeat(np.cumsum(tris_per_face) - tris_per_face, tris_per_face)
    start = offsets[:-1][face_of]
    return np.stack([fv[start], fv[start + local + 1], fv[start + local + 2]], axis=1).astype(np.int32)


def to_pyvista(mesh):
    """pyvista.PolyData with the same points and polygons (needs pyvista)."""
    mesh_argument(mesh)
    import pyvista as pv

    sizes = np.asarray(mesh.face_sizes)
    cells = np.insert(np.asarray(mesh.face_vertices), np.asarray(mesh.face_offsets)[:-1], sizes)
    return pv.PolyData(np.array(mesh.points), cells.astype(np.int64))


def from_pyvista(poly) -> "_lisse.mesh.Mesh":
    """A Mesh from pyvista.PolyData polygons (its vtkCellArray's offsets and connectivity,
    read as arrays)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    if not callable(getattr(poly, "GetPolys", None)):
        raise TypeError(f"poly: expected a pyvista.PolyData, got {type(poly).__name__}")
    strips = poly.GetNumberOfStrips()
    if strips:  # (they were dropped: a stripped sphere came back with no faces)
        raise ValueError(f"poly: {strips} triangle strips, which lisse reads as no polygons; "
                         f"poly.triangulate() makes them triangles")
    cells = poly.GetPolys()
    offsets = vtk_to_numpy(cells.GetOffsetsArray()).astype(np.int64)
    fv = vtk_to_numpy(cells.GetConnectivityArray())
    return _lisse.mesh.Mesh(np.asarray(poly.points, dtype=np.float64),
                            face_sizes=np.diff(offsets).astype(np.int32),
                            face_vertices=fv.astype(np.int64))


def to_trimesh(mesh):
    """trimesh.Trimesh (fan-triangulated; process=False keeps our vertex order; needs trimesh)."""
    mesh_argument(mesh)
    import trimesh

    return trimesh.Trimesh(vertices=np.array(mesh.points), faces=triangulate(mesh), process=False)


def from_trimesh(tm) -> "_lisse.mesh.Mesh":
    """A Mesh from a trimesh.Trimesh."""
    if not (hasattr(tm, "vertices") and hasattr(tm, "faces")):  # (an AttributeError before)
        raise TypeError(f"tm: expected a trimesh.Trimesh, got {type(tm).__name__}")
    return _lisse.mesh.Mesh(np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces))
