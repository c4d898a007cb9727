"""Issue 13's memory policy for subdivide: the peak of lisse.subdivide(levels=3) of a 0.96 MB
OBJ that lists one triangle 120,000 times (5.76 million output quads) is the output mesh itself
(each parent level released as its child is made; it was the output plus the last parent level,
1.35x), the memory estimate that guards the call is that peak, and a plan's mesh is not copied
when Python reads it. Each peak is measured in a fresh subprocess (Linux: /proc/self/status VmHWM)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import lisse
from subdiv_helpers import compare_refined, mixed_cage

pytestmark = pytest.mark.skipif(not Path("/proc/self/statm").exists(), reason="needs Linux /proc")

MB = 1 << 20
SLACK = 32 * MB  # the allocator's and the worker threads' own, beside the arrays


def same_triangle_obj(path: Path, copies: int) -> Path:
    path.write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * copies)
    return path


# Resident memory just before the call (the baseline) and the process's peak after it, the bytes
# of every array the refined mesh holds, and the estimate of the footprint the call claims.
WORKER = textwrap.dedent("""
    import json, os, sys
    import numpy as np
    import lisse
    path, scheme, kind = sys.argv[1:4]
    m = lisse.read(path)
    page = os.sysconf("SC_PAGE_SIZE")
    with open("/proc/self/statm") as f:
        before = int(f.read().split()[1]) * page
    if kind == "plan":
        plan = lisse.SubdivisionPlan(m, scheme=scheme, levels=3)
        r = plan.mesh
        footprint = "levels"
    elif kind == "opensubdiv":
        r = lisse.subdivide(m, scheme=scheme, levels=3, backend="opensubdiv")
        footprint = "opensubdiv"
    else:
        r = lisse.subdivide(m, scheme=scheme, levels=3)
        footprint = "output"
    # (VmHWM, not ru_maxrss: across exec Linux keeps in ru_maxrss the high-water mark of the
    # process that spawned this one, which inside a large test run is the larger)
    with open("/proc/self/status") as f:
        peak = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmHWM:"))
    names = ("points", "face_sizes", "face_offsets", "face_vertices", "face_edges", "edges",
             "edge_sharpness", "vertex_sharpness", "holes")
    out = sum(np.asarray(getattr(r, n)).nbytes for n in names)
    est = lisse._lisse.subdiv.estimate_bytes(m, scheme=scheme, levels=3, footprint=footprint)
    print(json.dumps({"before": before, "peak": peak, "out": out, "estimate": est,
                      "faces": r.n_faces}))
""")


def measure(path: Path, scheme: str, kind: str = "subdivide") -> dict:
    res = subprocess.run([sys.executable, "-c", WORKER, str(path), scheme, kind],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("scheme,faces", [("catmull-clark", 120000 * 3 * 4 ** 2),
                                          ("loop", 120000 * 4 ** 3)])
def test_same_triangle_120000_levels_3_peaks_at_its_output(tmp_path, scheme, faces):
    path = same_triangle_obj(tmp_path / "same_triangle_120000.obj", 120000)
    assert path.stat().st_size < 1_000_000
    r = measure(path, scheme)
    assert r["faces"] == faces
    grown = r["peak"] - r["before"]
    # The output's arrays are all written (resident), so they are a floor; the old kernel held
    # the last parent level beside them (catmull-clark: 725 MB over 539 MB of output, 1.35x).
    assert r["out"] <= grown <= 1.1 * r["out"] + SLACK, r
    # The estimate that guards the call is that peak: not below what is allocated, not far above.
    assert grown <= 1.1 * r["estimate"] + SLACK, r
    assert r["estimate"] <= 1.1 * r["out"], r


def test_a_plan_holds_its_levels_once_and_its_mesh_is_not_copied(tmp_path):
    path = same_triangle_obj(tmp_path / "same_triangle_120000.obj", 120000)
    r = measure(path, "catmull-clark", "plan")
    grown = r["peak"] - r["before"]
    # The plan's mesh as Python reads it is the plan's own (a copy doubled it: 1.2 GB).
    assert r["out"] <= grown <= 1.1 * r["estimate"] + SLACK, r
    plan = lisse.SubdivisionPlan(lisse.shapes.cube(), levels=2)
    assert np.shares_memory(np.asarray(plan._plan.mesh.points), np.asarray(plan._plan.mesh.points))


def test_the_opensubdiv_backend_is_checked_against_what_far_holds(tmp_path):
    # Far keeps every level's full incidence (about 3.5x our output): the check of
    # backend='opensubdiv' models it rather than reusing our kernel's estimate (909 MB for
    # 100k quads at levels=3 against 2.35 GB measured).
    path = tmp_path / "torus.obj"
    lisse.write(str(path), lisse.shapes.torus(200, 125))
    r = measure(path, "catmull-clark", "opensubdiv")
    grown = r["peak"] - r["before"]
    assert r["out"] <= grown <= 1.1 * r["estimate"] + SLACK, r
    assert r["estimate"] <= 1.25 * grown, r


@pytest.mark.parametrize("scheme", ["catmull-clark", "loop"])
@pytest.mark.parametrize("levels", [1, 2, 3])
def test_same_triangle_repeated_against_opensubdiv(tmp_path, scheme, levels):
    # The same shape, small: every level refined with the parent released as the child is
    # made, against OpenSubdiv's Far (non-manifold edges of 40 faces, vertices of valence 40).
    m = lisse.read(str(same_triangle_obj(tmp_path / "t.obj", 40)))
    compare_refined(lisse.subdivide(m, scheme=scheme, levels=levels),
                    lisse.subdivide(m, scheme=scheme, levels=levels, backend="opensubdiv"))


@pytest.mark.parametrize("boundary", ["none", "edge-and-corner"])
@pytest.mark.parametrize("crease_method", ["uniform", "chaikin"])
def test_user_sharpness_and_holes_survive_the_released_last_level(crease_method, boundary):
    # The last level's user sharpness is kept as (edge, value) pairs while the parent is
    # released, then written into the output: against OpenSubdiv, with fractional and infinite
    # creases, corners and holes on mixed faces (quads, triangles, pentagons, hexagons).
    m = mixed_cage(seed=3)
    assert np.asarray(m.holes).any() and np.asarray(m.edge_sharpness).any()
    for levels in (1, 2, 3):
        o = dict(levels=levels, crease_method=crease_method, boundary=boundary)
        compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))
