"""Benchmark of the adaptive surface tessellators against evaluating points, measured in this
run, printed as ratios.

  lisse.surfaces.tessellate_quadtree and tessellate_48 on a bicubic B-spline sheet with random
  bumps (24 x 24 control points) and on the exact NURBS torus. Each case is first run once
  through a recording wrapper (a Python surface whose evaluate(u, v) returns the real surface's
  values and records the parameters it was asked for): its mesh and parameters must equal the
  direct run's bit for bit (asserted), and it gives E, the number of points the tessellator
  evaluates, beside V, the number of vertices it outputs. Two ratios per case, in wall time and
  in CPU time (process CPU summed over threads, fastest of the runs; wall: the median; the
  tessellation and its anchors take turns run by run, so that a shared machine's drifting load
  falls on both):

  (a) the issue's literal goal: the tessellation (tree, tests, welding, the Mesh) vs
      surface.evaluate(u, v) of the (V, 2) parameters it returns, goal <= 2x. Printed, not
      enforced: a certified tessellator must also evaluate points that are not output vertices
      (a quadtree leaf's edge midpoints and centre, a 4-8 triangle's edge midpoints), so the
      ratio is at least E / V (about 2.8 to 4 here) even with zero bookkeeping, and <= 2 is
      unattainable as written.
  (b) the closest honest version: the tessellation vs surface.evaluate(u, v) of the E
      parameters it evaluated, goal <= 2x (its bookkeeping and tests cost no more than the
      evaluations themselves). The exit code follows (b), wall and CPU.

  On a shared machine the wall ratio also counts the other jobs' turns; the CPU ratio does not.
  For context, without a goal: the uniform grid of about as many points, and the quadtree of a
  surface evaluated in Python (a RevolutionSurface of a function), whose tests run in Python.

Usage: python benchmarks/bench_surfaces.py [--runs N]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from lisse import curves as C
from lisse import surfaces as S

from bench_common import retain_freed_memory, row


def bumpy_sheet(n=24, seed=1):
    U = C.uniform_knots(n, 3)
    g = np.array([U[i + 1:i + 4].mean() for i in range(n)])
    P = np.zeros((n, n, 3))
    P[..., 0], P[..., 1] = g[:, None], g[None, :]
    P[..., 2] = 0.05 * np.random.default_rng(seed).standard_normal((n, n))
    return S.BSplineSurface(P, U, U, 3, 3)


class Recording:
    """The surface seen through evaluate(u, v) only (so the tessellators call it back from C++),
    recording every parameter pair it is asked for."""

    def __init__(self, surface):
        self.surface, self.u, self.v = surface, [], []
        self.domain_u, self.domain_v = surface.domain_u, surface.domain_v
        self.closed_u = bool(getattr(surface, "closed_u", False))
        self.closed_v = bool(getattr(surface, "closed_v", False))

    def evaluate(self, u, v):
        self.u.append(np.array(u, dtype=float))
        self.v.append(np.array(v, dtype=float))
        return self.surface.evaluate(u, v)


def same_output(a, b):
    (ma, uva), (mb, uvb) = a, b
    return (np.array_equal(ma.points, mb.points) and np.array_equal(uva, uvb)
            and np.array_equal(ma.face_offsets, mb.face_offsets)
            and np.array_equal(np.ravel(ma.face_vertices), np.ravel(mb.face_vertices)))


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


def timed_interleaved(jobs, runs):
    """Per job: the median wall seconds and the fastest process CPU seconds of `runs` calls,
    the jobs taking turns (after one untimed call each)."""
    for fn in jobs.values():
        fn()
    walls = {k: [] for k in jobs}
    cpus = {k: [] for k in jobs}
    for _ in range(runs):
        for k, fn in jobs.items():
            c, t = time.process_time(), time.perf_counter()
            out = fn()
            walls[k].append(time.perf_counter() - t)
            cpus[k].append(time.process_time() - c)
            del out
    return ({k: statistics.median(x) for k, x in walls.items()}, {k: min(x) for k, x in cpus.items()})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    print(retain_freed_memory())  # (before anything is allocated: see bench_common)
    print("tessellation vs surface.evaluate (same run): (a) of the V parameters it returns, the "
          "issue's goal (unattainable: ratio >= E/V); (b) of the E parameters it evaluates")
    ok = True
    w = 66
    for label, surface, run, goal in cases():
        out = run(surface)
        mesh, uv = out
        rec = Recording(surface)
        if not same_output(out, run(rec)):
            raise AssertionError(f"{label}: the recording run's output differs from the direct run's")
        eu, ev = np.concatenate(rec.u), np.concatenate(rec.v)
        u, v = np.ascontiguousarray(uv[:, 0]), np.ascontiguousarray(uv[:, 1])
        V, E = mesh.n_vertices, eu.size
        print(f"  {label}: V {V:,} output, E {E:,} evaluated, E/V {E / V:.2f}")
        # Interleaved (ours, then each anchor, per run): the load of a shared machine drifts.
        jobs = {"ours": lambda: run(surface), "V": lambda: surface.evaluate(u, v),
                "E": lambda: surface.evaluate(eu, ev)}
        wall, cpu = timed_interleaved(jobs, args.runs)
        for name, key, g in (("(a) vs evaluate of V", "V", None), ("(b) vs evaluate of E", "E", goal)):
            ratio = row(f"    {name}, wall", wall["ours"], wall[key], g, width=w)
            ratio_cpu = cpu["ours"] / cpu[key]
            verdict = "" if g is None else ("  ok" if ratio_cpu <= g else f"  MISSES goal <= {g}")
            print(f"  {'    ' + name + ', CPU':<{w}} {cpu['ours'] * 1e3:9.1f} ms vs "
                  f"{cpu[key] * 1e3:9.1f} ms   ratio {ratio_cpu:5.2f}{verdict}")
            if key == "V" and goal is not None:
                print(f"  {'':<{w}} (the issue's goal <= {goal}: unattainable, E/V = {E / V:.2f})")
            if g is not None:
                ok &= ratio <= g and ratio_cpu <= g
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
