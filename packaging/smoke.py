"""Every layer of an installed lisse, once: the proof that a wheel works where it is installed.

    python smoke.py write EXPECTED.npz SHAPE.obj    # in the development build: the expected arrays
    python smoke.py check EXPECTED.npz SHAPE.obj    # where the wheel is installed: compare

Both runs make the same calls: read a creased corpus shape and subdivide it (our kernels, checked
against the OpenSubdiv backend bundled in the wheel), limit points and exact evaluation, Loop and
Doo-Sabin, an implicit surface, a NURBS circle, and the `lisse` console script. `check` compares
every array with what the development build wrote (1e-12 of the array's scale; integer arrays
exactly) and exits non-zero on any difference.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def results(shape: Path) -> dict[str, np.ndarray]:
    import lisse

    out: dict[str, np.ndarray] = {}
    cage = lisse.read(str(shape))
    fine = lisse.subdivide(cage, levels=2)
    ref = lisse.subdivide(cage, levels=2, backend="opensubdiv")
    scale = float(np.ptp(ref.points, axis=0).max())
    if np.abs(fine.points - ref.points).max() > 1e-12 * scale:
        raise SystemExit("subdivide: our kernels differ from the bundled OpenSubdiv backend")
    if not np.array_equal(fine.face_vertices, ref.face_vertices):
        raise SystemExit("subdivide: faces differ from the bundled OpenSubdiv backend")
    out["subdiv_points"] = fine.points
    out["subdiv_faces"] = np.asarray(fine.face_vertices)
    out["subdiv_sharpness"] = fine.edge_sharpness

    surf = lisse.SubdivisionSurface(cage)
    out["limit_positions"] = surf.limit_points(level=1).positions
    faces = np.arange(cage.num_faces) if hasattr(cage, "num_faces") else np.arange(len(cage.face_sizes))
    uv = np.tile([[0.25, 0.6]], (len(faces), 1))
    out["limit_evaluate"] = surf.evaluate(faces, uv).positions

    tri = lisse.icosphere(1)
    out["loop_points"] = lisse.subdivide(tri, scheme="loop", levels=2).points
    out["doo_sabin_points"] = lisse.subdivide(lisse.shapes.torus(8, 6), scheme="doo-sabin", levels=2).points

    sphere = lisse.implicit.surface("x^2 + y^2 + z^2 - 1", resolution=32)
    out["implicit_points"] = sphere.points
    out["implicit_faces"] = np.asarray(sphere.face_vertices)

    circle = lisse.curves.nurbs_circle([0.0, 0.0], 2.0)
    out["nurbs_circle"] = circle.evaluate(np.linspace(0.0, 1.0, 101))

    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "fine.obj"
        script = Path(sys.executable).parent / "lisse"   # the console script the wheel installed
        subprocess.run([str(script), "subdivide", str(shape), "-o", str(target), "--levels", "1"],
                       check=True, capture_output=True)
        out["cli_points"] = lisse.read(str(target)).points
    return out


def main() -> int:
    mode, expected, shape = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    start = time.perf_counter()
    got = results(shape)
    elapsed = time.perf_counter() - start
    if mode == "write":
        np.savez(expected, **got)
        print(f"smoke: wrote {len(got)} expected arrays to {expected}")
        return 0
    want = np.load(expected)
    bad = []
    for name in sorted(want.files):
        a, b = want[name], got.get(name)
        if b is None or a.shape != b.shape:
            bad.append(f"{name}: shape {None if b is None else b.shape}, expected {a.shape}")
        elif np.issubdtype(a.dtype, np.integer):
            if not np.array_equal(a, b):
                bad.append(f"{name}: integers differ")
        else:
            tol = 1e-12 * max(1.0, float(np.abs(a).max(initial=0.0)))
            err = float(np.abs(a - b).max(initial=0.0))
            if not err <= tol:
                bad.append(f"{name}: largest difference {err:.3g} (allowed {tol:.3g})")
    import lisse
    print(f"smoke: lisse {lisse.__version__}, {len(want.files)} arrays compared, "
          f"{len(bad)} differ; every layer ran in {elapsed:.2f} s")
    for line in bad:
        print("  " + line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
