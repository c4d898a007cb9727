"""Benchmark of the adaptive surface tessellators against evaluating their own output, measured
in this run, printed as ratios.

  lisse.surfaces.tessellate_quadtree and tessellate_48 on a bicubic B-spline sheet with random
  bumps (24 x 24 control points) and on the exact NURBS torus: the time of the tessellation
  (tree, tests, welding, the Mesh) vs surface.evaluate(u, v) of the (V, 2) parameters it returns
  (goal <= 2x: the tessellator's bookkeeping and tests cost no more than evaluating its output).
  Each row also gives the CPU-time ratio (process CPU summed over threads, fastest of the runs):
  on a shared machine the wall ratio also counts the other jobs' turns.
  For context, without a goal: the uniform grid of about as many points, and the quadtree of a
  surface evaluated in Python (a RevolutionSurface of a function), whose tests run in Python.

Usage: python benchmarks/bench_surfaces.py [--runs N]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from lisse import curves as C
from lisse import surfaces as S

from bench_common import cpu_seconds, median_time, row


def bumpy_sheet(n=24, seed=1):
    U = C.uniform_knots(n, 3)
    g = np.array([U[i + 1:i + 4].mean() for i in range(n)])
    P = np.zeros((n, n, 3))
    P[..., 0], P[..., 1] = g[:, None], g[None, :]
    P[..., 2] = 0.05 * np.random.default_rng(seed).standard_normal((n, n))
    return S.BSplineSurface(P, U, U, 3, 3)


def cases():
    sheet, torus = bumpy_sheet(), S.nurbs_torus(major=1.0, minor=0.4)
    yield "quadtree, bumpy bicubic sheet, tol 1e-4", sheet, \
        lambda s: S.tessellate_quadtree(s, 1e-4, max_depth=10, return_uv=True), 2.0
    yield "4-8, bumpy bicubic sheet, tol 1e-4", sheet, \
        lambda s: S.tessellate_48(s, 1e-4, max_depth=20, return_uv=True), 2.0
    yield "quadtree, NURBS torus, tol 1e-4", torus, \
        lambda s: S.tessellate_quadtree(s, 1e-4, max_depth=10, return_uv=True), 2.0
    yield "4-8, NURBS torus, tol 1e-4", torus, \
        lambda s: S.tessellate_48(s, 1e-4, max_depth=20, return_uv=True), 2.0
    yield "uniform 256 x 256, bumpy sheet (context)", sheet, \
        lambda s: S.tessellate(s, 256, 256, triangles=True, return_uv=True), None

    def g(z):
        return 0.6 + 0.3 * np.cos(3 * z)
    yield "quadtree, Python RevolutionSurface, tol 1e-4 (context)", S.RevolutionSurface(g, (-1, 1)), \
        lambda s: S.tessellate_quadtree(s, 1e-4, max_depth=9, return_uv=True), None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    print("tessellation vs surface.evaluate of the parameters it returns (same run)")
    ok = True
    for label, surface, run, goal in cases():
        mesh, uv = run(surface)
        u, v = np.ascontiguousarray(uv[:, 0]), np.ascontiguousarray(uv[:, 1])
        ours = median_time(lambda: run(surface), args.runs)
        anchor = median_time(lambda: surface.evaluate(u, v), args.runs, warmup=True)
        ratio = row(f"{label} ({mesh.n_vertices:,} points)", ours, anchor, goal, width=66)
        cpu = (cpu_seconds(lambda: run(surface), args.runs)
               / cpu_seconds(lambda: surface.evaluate(u, v), args.runs))
        print(f"  {'':<66} CPU-time ratio {cpu:5.2f}")
        ok &= goal is None or ratio <= goal
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
