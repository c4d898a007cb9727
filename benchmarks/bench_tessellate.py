"""Tessellation and closest points of the limit surface, measured in one run against their
anchors; prints medians and the ratios the goals are stated in.

    make bench            (builds the anchor programs, then runs every benchmark)
    .venv/bin/python benchmarks/bench_tessellate.py [--runs N] [--points N] [--build-dir build/dev]

Goals (issue "Native core"):
  - SubdivisionSurface.tessellate(rate) <= 1.5x evaluate() of the same number of points (with
    first derivatives: tessellate returns normals), at rates 4, 8, 16 on the 512-face torus
    (shapes.torus(32, 16)) and at rate 4 on the 256 x 256 torus with a crease ring of 2.5;
  - tessellate <= 1x OpenSubdiv's own path for the same job (Bfr::Tessellation + Bfr::Surface
    evaluation of its points with tangents, benchmarks/anchors/osd_tessellate_bench.cpp);
  - closest_point of 100,000 random points in twice the bounding box of the creased 512-face
    torus <= 1x libigl's point_mesh_squared_distance on the rate-8 tessellation (its tree build
    included). Its exactness is tested in tests/python/test_limit_native.py.

Timed with glibc's malloc told to keep freed memory (bench_common.retain_freed_memory says why:
by default the ratio depends on which calls came before, 0.73-1.79 for the same work), and
tessellate and evaluate timed in turn (bench_common.paired_median_times: this machine's steal
time otherwise moves the ratio by 0.4 from run to run).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

import lisse
from lisse import shapes

from bench_common import ROOT, cpu_seconds, median_time, paired_median_times, retain_freed_memory, row
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_subdiv import anchor  # noqa: E402
sys.path.insert(0, str(ROOT / "tests" / "python"))
from subdiv_helpers import simple_text  # noqa: E402


def same_points(surf, tess_mesh):
    """(faces, uv) of as many points as the tessellation has, sorted by face (evaluate's best
    case, as the tessellation's own points are)."""
    n = tess_mesh.n_vertices
    rng = np.random.default_rng(0)
    faces = np.sort(rng.integers(0, surf.mesh.n_faces, n)).astype(np.int32)
    return faces, rng.random((n, 2))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--build-dir", default=str(ROOT / "build" / "dev"))
    args = ap.parse_args(argv)
    build = Path(args.build_dir)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    # before anything is allocated: the ratios are the work's, not the heap's history
    print(retain_freed_memory())
    ratios = {}
    cases = [("torus 32x16", shapes.torus(32, 16), (4, 8, 16)),
             ("torus 256x256 crease 2.5", shapes.torus(256, 256, crease_ring=2.5), (4,))]
    with tempfile.TemporaryDirectory() as tmp:
        for label, cage, rates in cases:
            surf = lisse.SubdivisionSurface(cage)
            mfile = Path(tmp) / "cage.txt"
            mfile.write_text(simple_text(cage, creases=True))
            for rate in rates:
                tess, _ = surf.tessellate(rate)
                faces, uv = same_points(surf, tess)
                ours, ev = paired_median_times(lambda: surf.tessellate(rate),
                                               lambda: surf.evaluate(faces, uv, derivatives=1),
                                               args.runs)
                print(f"{label}, rate {rate}: {tess.n_vertices:,} points, {tess.n_faces:,} quads")
                ratios[f"tessellate{rate}/evaluate ({label})"] = row(
                    "tessellate vs evaluate(derivatives=1), same count", ours, ev, 1.5)
                # the same in process CPU time (both threads summed): what a loaded machine
                # still tells, where wall time also counts the other jobs' turns
                row("  in CPU time (context)", cpu_seconds(lambda: surf.tessellate(rate), args.runs),
                    cpu_seconds(lambda: surf.evaluate(faces, uv, derivatives=1), args.runs))
                # each series on its own, as before the calls took turns: the steal time of a
                # shared machine falls on the two unequally, and a tessellation no longer follows
                # an evaluation's frees (its scratch memory then takes some page faults again)
                row("  each timed on its own (context)",
                    median_time(lambda: surf.tessellate(rate), args.runs, True),
                    median_time(lambda: surf.evaluate(faces, uv, derivatives=1), args.runs, True))
                ev0 = median_time(lambda: surf.evaluate(faces, uv), args.runs)
                row("tessellate vs evaluate(derivatives=0) (context)", ours, ev0)
                osd = anchor(build, "osd_tessellate_bench",
                             ["catmull-clark", str(rate), "--runs", str(args.runs),
                              "--boundary", "edge-and-corner"], mfile)
                if osd:
                    ratios[f"tessellate{rate}/bfr ({label})"] = row(
                        f"tessellate vs Bfr Tessellation+Surface ({osd['points']:,} points)",
                        ours, osd["tessellate"], 1.0)

    # closest points against libigl on the rate-8 tessellation
    cage = shapes.torus(32, 16, crease_ring=2.5)
    surf = lisse.SubdivisionSurface(cage)
    p = np.asarray(cage.points)
    lo, hi = p.min(0), p.max(0)
    centre, half = (lo + hi) / 2, (hi - lo)
    rng = np.random.default_rng(1)
    q = centre + (rng.random((args.points, 3)) - 0.5) * 2 * half
    ours = median_time(lambda: surf.closest_point(q), max(1, args.runs // 2), True)
    print(f"creased torus 32x16: closest_point of {args.points:,} random points in twice the bbox")
    try:
        import igl
    except ImportError:
        igl = None
        print("  (libigl not installed: pip install libigl)")
    if igl:
        tess, _ = surf.tessellate(8)
        V = np.asarray(tess.points)
        F = np.asarray(tess.face_vertices).reshape(-1, 4)
        T = np.ascontiguousarray(np.vstack([F[:, [0, 1, 2]], F[:, [0, 2, 3]]]), dtype=np.int64)
        theirs = median_time(lambda: igl.point_mesh_squared_distance(q, V, T),
                             max(1, args.runs // 2), True)
        ratios["closest_point/libigl"] = row(
            "closest_point vs libigl point_mesh_squared_distance (rate 8)", ours, theirs, 1.0)
    print("ratios: " + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
