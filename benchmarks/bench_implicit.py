"""lisse.implicit benchmarks: ratios against anchors measured in the same run.

- surface(method="uniform", resolution=256) vs numpy evaluation of the same field +
  skimage.measure.marching_cubes (goal <= 0.33)
- surface(method="interval") vs our own uniform on the sphere (goal <= 0.5 at 256^3, <= 0.3 at
  1024^3: a cheap function, where the shared meshing bounds what pruning can save), and where the
  uniform time goes (implicit_phases, built by `make bench`): evaluation is a small part of it,
  the marching cubes output and the Mesh build -- which the interval method must produce
  identically -- are most of it; each interval / uniform ratio also in CPU time (summed over
  threads: the one to read on a loaded machine)
- rigorous interval evaluation vs the same evaluator without outward rounding (goal <= 2)
- evaluation counts of every curve and surface method
"""
from __future__ import annotations

import json
import subprocess

import numpy as np

from lisse import implicit as I

from bench_common import best, best_wall_cpu, find_program


FIELDS = {
    "sphere": ("x^2 + y^2 + z^2 - 1", lambda X, Y, Z: X**2 + Y**2 + Z**2 - 1, (-1.2, 1.2) * 3),
    "torus": ("(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09",
              lambda X, Y, Z: (np.sqrt(X**2 + Y**2) - 0.7) ** 2 + Z**2 - 0.09, (-1.2, 1.2) * 3),
    "gyroid": ("sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
               lambda X, Y, Z: np.sin(X) * np.cos(Y) + np.sin(Y) * np.cos(Z) + np.sin(Z) * np.cos(X),
               (-6.0, 6.0) * 3),
}


def surfaces(n=256):
    from skimage import measure

    print(f"== surfaces, {n}^3 cells: ours (evaluation + meshing) vs numpy field + skimage MC")
    uniform_times, uniform_cpu, anchor_times, uniform_evals = {}, {}, {}, {}
    for name, (expr, npf, box) in FIELDS.items():
        f = I.Function(expr, "xyz")
        t_ours, c_ours, (m, st) = best_wall_cpu(
            lambda: I.surface(f, box, resolution=n, return_stats=True), 7)
        uniform_times[name], uniform_cpu[name] = t_ours, c_ours
        uniform_evals[name] = st["point_evaluations"]

        def anchor():
            xs = [np.linspace(box[2 * a], box[2 * a + 1], n + 1) for a in range(3)]
            X, Y, Z = np.meshgrid(*xs, indexing="ij", sparse=False)
            vol = npf(X, Y, Z)
            return measure.marching_cubes(vol, 0.0)

        t_ref, _ = best(anchor, 3)
        anchor_times[name] = t_ref
        print(f"{name:8s} ours {t_ours * 1e3:8.1f} ms  anchor {t_ref * 1e3:8.1f} ms  "
              f"ratio {t_ours / t_ref:5.3f} (goal <= 0.33)  V={m.n_vertices} F={m.n_faces} "
              f"point evals={st['point_evaluations']}")
    print(f"== interval octree vs our uniform, {n}^3")
    for name, (expr, _, box) in FIELDS.items():
        f = I.Function(expr, "xyz")
        t_iv, c_iv, (m, st) = best_wall_cpu(lambda: I.surface(f, box, method="interval",
                                                              resolution=n, return_stats=True), 7)
        print(f"{name:8s} interval {t_iv * 1e3:8.1f} ms  uniform {uniform_times[name] * 1e3:8.1f} ms"
              f"  ratio {t_iv / uniform_times[name]:5.3f}{' (goal <= 0.5)' if name == 'sphere' else ''}"
              f"  interval evals={st['interval_evaluations']} point evals={st['point_evaluations']}"
              f" (uniform {uniform_evals[name]}); vs numpy + skimage {t_iv / anchor_times[name]:5.3f}"
              f"; CPU time ratio {c_iv / uniform_cpu[name]:5.3f}")
        if name == "sphere":  # writing the output alone, by any method; a finer grid
            t_copy, _ = best(lambda: m.copy(), 7)
            print(f"         copying the finished Mesh alone {t_copy * 1e3:6.1f} ms "
                  f"({t_copy / uniform_times[name]:5.3f} of the uniform time)")
            for k, goal in ((2, None), (4, 0.3)):
                fine = {meth: best_wall_cpu(lambda: I.surface(f, box, method=meth,
                                                              resolution=k * n),
                                            3 if k == 2 else 1)[:2]
                        for meth in ("uniform", "interval")}
                print(f"         at {k * n}^3: interval {fine['interval'][0] * 1e3:7.1f} ms  uniform "
                      f"{fine['uniform'][0] * 1e3:7.1f} ms  ratio "
                      f"{fine['interval'][0] / fine['uniform'][0]:5.3f}"
                      f"{f' (goal <= {goal})' if goal else ' (context)'}; CPU time ratio "
                      f"{fine['interval'][1] / fine['uniform'][1]:5.3f}")


def phases(n=256):
    exe = find_program("implicit_phases")
    if exe is None:
        print("  (implicit_phases not built: run `make bench`)")
        return
    out = subprocess.run([str(exe), "--n", str(n), "--runs", "5"], capture_output=True, text=True,
                         check=True)
    p = json.loads(out.stdout.strip().splitlines()[-1])
    total = p["uniform_marching_cubes"] + p["mesh_build"]
    print(f"== where the sphere's time goes, {n}^3 ({p['triangles']} triangles), C++ best of 5")
    print(f"uniform: grid evaluation alone {p['uniform_evaluation'] * 1e3:6.1f} ms "
          f"({p['uniform_evaluation'] / total:5.3f} of the uniform total), marching cubes "
          f"{p['uniform_marching_cubes'] * 1e3:6.1f} ms, Mesh build {p['mesh_build'] * 1e3:6.1f} ms")
    print(f"interval: marching cubes {p['interval_marching_cubes'] * 1e3:6.1f} ms + the same Mesh "
          f"build; the Mesh build alone is {p['mesh_build'] / total:5.3f} of the uniform total "
          "(a floor for any method returning this mesh)")


def rounding(nboxes=400_000):
    print("== rigorous vs unrounded interval evaluation (same evaluator)")
    exprs = {
        "torus-sphere union (18 clauses)":
            "min((sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09, (x - 0.5)^2 + (y - 0.2)^2 + z^2 - 0.25)",
        "quartic": "x^4 - 5*x^2 + y^4 - 5*y^2 + z^4 - 5*z^2 + 11.8",
        "gyroid": "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
    }
    rng = np.random.default_rng(0)
    c = rng.uniform(-1, 1, (nboxes, 3))
    lo, hi = c - 0.01, c + 0.01
    for name, e in exprs.items():
        f = I.Function(e, "xyz")
        t_r, _ = best(lambda: f.interval(lo, hi), 3)
        t_u, _ = best(lambda: f.interval(lo, hi, rounded=False), 3)
        print(f"{name:34s} rounded {nboxes / t_r / 1e6:6.2f} M boxes/s  unrounded "
              f"{nboxes / t_u / 1e6:6.2f} M boxes/s  ratio {t_r / t_u:5.2f} (goal <= 2)  "
              f"tape {f.tape_length} clauses")
    f = I.Function(exprs["torus-sphere union (18 clauses)"], "xyz")
    p = rng.uniform(-1, 1, (2_000_000, 3))
    t_p, _ = best(lambda: f(p))
    print(f"point evaluation: {len(p) / t_p / 1e6:.1f} M points/s "
          f"({len(p) * f.tape_length / t_p / 1e9:.2f} G clause-evals/s, all threads)")


def counts():
    print("== evaluation counts, curves at depth 10 (1024^2)")
    curves = {
        "circle": ("x^2 + y^2 - 1", 1.5),
        "cassini a=1 b=1.02": ("(x^2 + y^2)^2 - 2*(x^2 - y^2) - (1.02^4 - 1)", 1.8),
        "lemniscate": ("(x^2 + y^2)^2 - 2*(x^2 - y^2)", 1.8),
        "devil a=.8 b=1": ("y^2*(y^2 - 0.64) - x^2*(x^2 - 1)", 1.6),
    }
    for name, (e, L) in curves.items():
        f = I.Function(e, "xy")
        row = []
        for m in I.CURVE_METHODS:
            d = 10 if m != "four-eight" else 8
            t, r = best(lambda: I.curve(f, (-L, L, -L, L), method=m, depth=d), 1)
            s = r.stats
            row.append(f"{m}: pts {s['point_evaluations']} iv {s['interval_evaluations']}"
                       f" aa {s['affine_evaluations']} ({t * 1e3:.0f} ms)")
        print(f"{name}:\n  " + "\n  ".join(row))
    print("== evaluation counts, surfaces at 128^3")
    for name, (expr, _, box) in FIELDS.items():
        for m in I.SURFACE_METHODS:
            _, st = I.surface(expr, box, method=m, resolution=128, return_stats=True)
            print(f"{name:8s} {m:9s} point evals {st['point_evaluations']:9d} interval evals "
                  f"{st['interval_evaluations']:8d} cells meshed {st['cells_meshed']}")
    f = I.Function("min(min((x-0.5)^2 + y^2 - 0.1, (x+0.5)^2 + y^2 - 0.1), "
                   "min(x^2 + (y-0.5)^2 - 0.1, x^2 + (y+0.5)^2 - 0.1))", "xy")
    r = I.curve(f, (-1, 1, -1, 1), method="interval", depth=9)
    print(f"tape shortening (4-disc union): root {r.stats['root_tape_length']} clauses, mean at "
          f"leaves {r.stats['mean_leaf_tape_length']:.1f}")


if __name__ == "__main__":
    rounding()
    counts()
    surfaces()
    phases()
