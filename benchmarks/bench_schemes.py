"""Benchmark of lisse.schemes against its anchors, measured in this run, printed as ratios.

  Doo-Sabin and sqrt3 on a 65,536-face closed torus, 2 levels, vs CGAL's Subdivision_method_3
  (benchmarks/anchors/cgal_bench, Surface_mesh with double points): goal <= 0.33x.
  Warren Loop on the 65,536-triangle torus, 2 levels, vs libigl's igl.loop (pip libigl): goal
  <= 0.5x. Also, for context: butterfly vs OpenMesh is not timed (no anchor program), midpoint
  vs igl.upsample.

Usage: python benchmarks/bench_schemes.py [--runs N] [--anchors DIR] [--build-dir BUILD]
The anchors are found in DIR, BUILD/benchmarks, $LISSE_BENCH_DIR, $LISSE_BUILD_DIR/benchmarks,
build/bench/benchmarks or build/dev/benchmarks (configure with -DLISSE_BENCH=ON and build the cgal_bench target).
Timing is like for like: ours is the median wall time of one subdivide call (the returned mesh
is released after the clock stops, as cgal_bench frees its mesh outside the timed region), the
anchor's the median it reports for the same input mesh and the same number of runs.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import lisse
from lisse import schemes, shapes

from bench_common import ROOT, find_program, median_time
sys.path.insert(0, str(ROOT / "tests" / "python"))
from subdiv_helpers import simple_text  # noqa: E402  (the anchors' text format)


def cases():
    quads = shapes.torus(256, 256)  # 65,536 quads
    t = shapes.torus(128, 256)
    f = np.asarray(t.face_vertices).reshape(-1, 4)
    tris = lisse.Mesh(t.points, np.vstack([f[:, [0, 1, 2]], f[:, [0, 2, 3]]]))  # 65,536 triangles
    return quads, tris


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--anchors", default=None, help="directory holding cgal_bench")
    ap.add_argument("--build-dir", default=None, help="a build dir (its benchmarks/ holds cgal_bench)")
    args = ap.parse_args(argv)
    quads, tris = cases()
    rows = []
    cgal = find_program("cgal_bench", args.anchors,
                        Path(args.build_dir) / "benchmarks" if args.build_dir else None)
    for scheme, mesh in (("doo-sabin", quads), ("sqrt3", tris)):
        ours = median_time(lambda: schemes.subdivide(mesh, scheme, 2), args.runs)
        anchor = None
        if cgal is not None:
            res = subprocess.run([str(cgal), scheme, "2", "--runs", str(args.runs)],
                                 input=simple_text(mesh), capture_output=True, text=True,
                                 check=True)
            anchor = json.loads(res.stdout)["subdivide"]
        rows.append((f"{scheme} 65,536 faces L2", "CGAL", ours, anchor, 0.33))
    try:
        import igl
    except ImportError:
        igl = None
    V = np.asarray(tris.points)
    F = np.asarray(tris.face_vertices).reshape(-1, 3).astype(np.int64)
    for scheme, fn, goal in (("loop-warren", "loop", 0.5), ("midpoint", "upsample", None)):
        ours = median_time(lambda: schemes.subdivide(tris, scheme, 2), args.runs)
        anchor = median_time(lambda: getattr(igl, fn)(V, F, 2), args.runs) if igl else None
        rows.append((f"{scheme} 65,536 tris L2", f"libigl {fn}", ours, anchor, goal))
    for scheme, mesh in (("butterfly", tris), ("four-eight", quads)):
        ours = median_time(lambda: schemes.subdivide(mesh, scheme, 2), args.runs)
        rows.append((f"{scheme} 65,536 faces L2", "-", ours, None, None))
    print(f"{'case':32s} {'anchor':16s} {'lisse s':>9s} {'anchor s':>9s} {'ratio':>7s} {'goal':>6s}")
    ok = True
    for case, name, ours, anchor, goal in rows:
        ratio = ours / anchor if anchor else float("nan")
        met = "" if goal is None or anchor is None else ("ok" if ratio <= goal else "MISSED")
        ok &= met != "MISSED"
        print(f"{case:32s} {name:16s} {ours:9.4f} {anchor if anchor else float('nan'):9.4f} "
              f"{ratio:7.3f} {('<=' + str(goal)) if goal else '':>6s} {met}")
    if cgal is None:
        print("(cgal_bench not found: configure with -DLISSE_BENCH=ON and build it)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
