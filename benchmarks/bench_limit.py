"""Limit-surface benchmark: lisse against OpenSubdiv (Bfr and Far, double), measured in one run on
the same mesh and points; prints medians and the ratios the goals are stated in.

    .venv/bin/python benchmarks/bench_limit.py [--runs N] [--points N]

Goals (issue "The limit surface"), on the 256 x 256 torus with a crease ring of sharpness 2.5 of
the subdivision benchmark:
  - 1,000,000 random (face, u, v): SubdivisionSurface.evaluate <= 0.5x OpenSubdiv's Bfr
    (RefinerSurfaceFactory with its cache, Surface<double>::Evaluate; points sorted by face for
    both, so Bfr builds each face's surface once);
  - limit_points at level 3 <= 0.5x Far's RefineUniform + PrimvarRefiner Interpolate + Limit.
Both OpenSubdiv paths run through lisse's backend="opensubdiv" (the same C++ extension, GIL
released), so the ratios compare the kernels, not Python overhead.
"""
from __future__ import annotations

import argparse
import os
import platform

import numpy as np

import lisse
from lisse import shapes

from bench_common import median_time, row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--points", type=int, default=1_000_000)
    args = ap.parse_args(argv)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    torus = shapes.torus(256, 256, crease_ring=2.5)
    surf = lisse.SubdivisionSurface(torus)
    rng = np.random.default_rng(0)
    faces = np.sort(rng.integers(0, torus.n_faces, args.points)).astype(np.int32)
    uv = rng.random((args.points, 2))
    print(f"torus 256x256, crease ring 2.5, Catmull-Clark: {args.points:,} random (face, u, v)")
    ratios = {}
    for d in (0, 1):
        ours = median_time(lambda: surf.evaluate(faces, uv, derivatives=d), args.runs, True)
        bfr = median_time(lambda: surf.evaluate(faces, uv, derivatives=d, backend="opensubdiv"),
                          args.runs, True)
        what = "positions" if d == 0 else "positions + first derivatives"
        ratios[f"evaluate{d}"] = row(f"evaluate ({what}) vs Bfr", ours, bfr, 0.5)
    a = surf.evaluate(faces[:100000], uv[:100000])
    b = surf.evaluate(faces[:100000], uv[:100000], backend="opensubdiv")
    print(f"  (max |ours - Bfr| over 100,000 of the points: {np.abs(a.positions - b.positions).max():.1e})")
    ours = median_time(lambda: surf.limit_points(3), args.runs, True)
    far = median_time(lambda: surf.limit_points(3, backend="opensubdiv"), args.runs, True)
    ratios["limit_points"] = row("limit_points(3) vs Far RefineUniform+Interpolate+Limit", ours,
                                 far, 0.5)
    print("ratios: " + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
