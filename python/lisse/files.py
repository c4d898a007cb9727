"""lisse.read / lisse.write: the C++ readers and writers by extension (.obj .off .ply .stl), and
USD (.usd .usda .usdc) through lisse.usd when usd-core is installed."""
from __future__ import annotations

from . import _lisse
from ._progress import reporter
from ._validate import mesh_argument, path_argument, regular_file, temporary_beside
from .usd import is_usd_path


def read(path, *, progress=None) -> "_lisse.mesh.Mesh":
    """Reads a mesh by extension: .obj (with OpenSubdiv's `t` crease/corner/hole/option tags
    and vt UVs), .off, .ply (ASCII or binary), .stl (ASCII or binary; welded), and
    .usd/.usda/.usdc (the stage's one UsdGeomMesh; lisse.usd.read picks one of several).
    Any connectivity OpenSubdiv takes is read as it is (edges in three or more faces, several
    fans at a vertex, faces repeating a vertex: see Mesh.non_manifold_edges).
    Raises OSError naming the file and line for unreadable or malformed files and ValueError
    for bad USD attributes.
    progress: True (tqdm bar) or a callable(done, total) counting bytes read and parsed;
    Ctrl-C stops the read with KeyboardInterrupt."""
    regular_file(path_argument(path))
    with reporter(progress, "read") as report:
        if is_usd_path(path):
            from . import usd
            mesh = usd.read(path)
            if report is not None:
                report(1, 1)
            return mesh
        return _lisse.io.read(path, progress=report)


def write(path, mesh, binary: bool = False) -> None:
    """Writes a mesh by extension (.obj keeps sharpness, corners, holes, options and UVs as
    tags; .usda/.usdc/.usd keep them as UsdGeomMesh attributes, on a new stage at /mesh).
    binary=True selects binary PLY/STL (.usd is binary already). Written through a temporary
    file renamed at the end, so a failed or interrupted (Ctrl-C) write leaves no partial file."""
    path_argument(path)
    mesh_argument(mesh)
    if not isinstance(binary, (bool, int)) or isinstance(binary, int) and binary not in (0, 1):
        raise TypeError(f"binary: expected True or False, got {type(binary).__name__}")
    binary = bool(binary)
    if is_usd_path(path):
        from . import usd
        return usd.write_file(path, mesh)
    return _lisse.io.write(path, mesh, binary=binary)


def write_text_atomically(path, text: str) -> None:
    """Writes text to a temporary file beside `path` and renames it over `path`, as lisse.write
    does: a failed write (disk full, a folder, no permission) leaves nothing half-written, and
    the error names `path`, not the temporary file."""
    import os
    fd, tmp = temporary_beside(path)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException as exc:
        os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OSError(f"cannot write '{os.fsdecode(path)}': {exc.strerror or exc}") from None
        raise
