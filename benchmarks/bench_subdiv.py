"""Subdivision benchmark: lisse against OpenSubdiv (Far, double), CGAL and OpenMesh, measured in
one run on the same meshes; prints medians and the ratios the goals are stated in.

    make bench            (builds the anchor programs, then runs every benchmark)
    .venv/bin/python benchmarks/bench_subdiv.py [--runs N] [--build-dir build/dev]

Goals (issue "Subdivision surfaces"): torus 256x256 with a crease ring of sharpness 2.5,
Catmull-Clark, 3 levels: lisse.subdivide <= 0.33x OpenSubdiv's Create + RefineUniform +
Interpolate and <= 0.33x CGAL; plan.refine <= 0.6x OpenSubdiv's Interpolate; Loop on an
icosahedron refined to 20,480 triangles, 3 levels: <= 0.33x OpenSubdiv; peak memory growth of
the torus case <= 2x the bytes of its output arrays.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import lisse
from lisse import shapes

from bench_common import ROOT, find_program, median_time, row
sys.path.insert(0, str(ROOT / "tests" / "python"))
from subdiv_helpers import simple_text  # noqa: E402  (the reference programs' text format)


def anchor(build: Path, name: str, args: list[str], mesh_file: Path) -> dict | None:
    exe = find_program(name, build / "benchmarks")
    if exe is None:
        print(f"  ({name} not built: run `make bench`)")
        return None
    with open(mesh_file) as fh:
        res = subprocess.run([str(exe), *args], stdin=fh, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])



def output_bytes(m) -> int:
    arrays = [m.points, m.face_sizes, m.face_offsets, m.face_vertices, m.edges, m.edge_sharpness,
              m.vertex_sharpness]
    return sum(np.asarray(a).nbytes for a in arrays) + m.n_faces  # + holes (1 byte each)


# Run in a fresh process. ru_maxrss would carry the parent's peak across fork/exec, so the peak is
# read from /proc: writing 5 to clear_refs resets VmHWM to the current resident size.
MEMORY_PROBE = r"""
import numpy as np, lisse
from lisse import shapes
def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024
m = shapes.torus(256, 256, crease_ring=2.5)
open("/proc/self/clear_refs", "w").write("5")
base = status("VmRSS:")
r = lisse.subdivide(m, levels=3)
peak = status("VmHWM:")
arrays = [r.points, r.face_sizes, r.face_offsets, r.face_vertices, r.edges, r.edge_sharpness,
          r.vertex_sharpness]
out = sum(np.asarray(a).nbytes for a in arrays) + r.n_faces
print(peak - base, out)
"""



def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--build-dir", default=str(ROOT / "build" / "dev"))
    args = ap.parse_args(argv)
    build = Path(args.build_dir)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    ratios = {}
    with tempfile.TemporaryDirectory() as tmp:
        torus = shapes.torus(256, 256, crease_ring=2.5)
        tfile = Path(tmp) / "torus.txt"
        tfile.write_text(simple_text(torus, creases=True))
        print(f"torus 256x256, crease ring 2.5, Catmull-Clark, 3 levels "
              f"({torus.n_faces} -> {torus.n_faces * 64} faces)")
        ours = median_time(lambda: lisse.subdivide(torus, levels=3), args.runs)
        plan = lisse.SubdivisionPlan(torus, levels=3)
        moved = np.asarray(torus.points) * 1.01
        frame = np.empty((plan.n_vertices, 3))  # reused, as OpenSubdiv's anchor reuses its buffer
        refine = median_time(lambda: plan.refine(moved, out=frame), args.runs)
        refine_new = median_time(lambda: plan.refine(moved), args.runs)
        osd = anchor(build, "osd_bench", ["catmull-clark", "3", "--runs", str(args.runs),
                                          "--boundary", "edge-and-corner"], tfile)
        cgal = anchor(build, "cgal_bench", ["catmull-clark", "3", "--runs", str(args.runs)], tfile)
        om = anchor(build, "openmesh_bench", ["catmull-clark", "3", "--runs", str(max(1, args.runs // 2))], tfile)
        if osd:
            ratios["subdivide/osd"] = row("lisse.subdivide vs OSD Create+Refine+Interpolate", ours,
                                          osd["create_refine_interpolate"], 0.33)
            ratios["refine/osd"] = row("plan.refine(out=) vs OSD Interpolate", refine, osd["interpolate"], 0.6)
            row("plan.refine, new output array each call (context)", refine_new, osd["interpolate"])
        if cgal:
            ratios["subdivide/cgal"] = row("lisse.subdivide vs CGAL CatmullClark_subdivision", ours,
                                           cgal["subdivide"], 0.33)
        if om:
            row("lisse.subdivide vs OpenMesh CatmullClarkT (context)", ours, om["subdivide"])

        ico = lisse.subdivide(shapes.icosahedron(), scheme="loop", levels=5)
        ifile = Path(tmp) / "ico.txt"
        ifile.write_text(simple_text(ico, creases=True))
        print(f"icosahedron refined to {ico.n_faces} triangles, Loop, 3 levels "
              f"(-> {ico.n_faces * 64} triangles)")
        ours_loop = median_time(lambda: lisse.subdivide(ico, scheme="loop", levels=3), args.runs)
        osd_loop = anchor(build, "osd_bench", ["loop", "3", "--runs", str(args.runs),
                                               "--boundary", "edge-and-corner"], ifile)
        if osd_loop:
            ratios["loop/osd"] = row("lisse.subdivide(loop) vs OSD Create+Refine+Interpolate",
                                     ours_loop, osd_loop["create_refine_interpolate"], 0.33)
        try:
            import igl

            V, F = np.asarray(ico.points), np.asarray(ico.faces).astype(np.int64)
            t_igl = median_time(lambda: igl.loop(V, F, 3), max(1, args.runs // 2))
            row("lisse.subdivide(loop) vs libigl igl.loop (context)", ours_loop, t_igl)
        except ImportError:
            print("  (libigl not installed: igl.loop not measured)")

    growth, out = (int(x) for x in subprocess.run([sys.executable, "-c", MEMORY_PROBE],
                                                   capture_output=True, text=True, check=True).stdout.split())
    ratios["memory"] = growth / out
    print(f"peak memory growth of the torus case: {growth / 2**20:.0f} MiB for {out / 2**20:.0f} MiB "
          f"of output arrays: ratio {growth / out:.2f}  {'ok' if growth <= 2 * out else 'MISSES goal <= 2'}")
    print("ratios: " + json.dumps({k: round(v, 3) for k, v in ratios.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
