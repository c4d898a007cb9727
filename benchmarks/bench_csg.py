"""An evaluation-dominated implicit model: a CSG scene of 64 primitives (spheres, boxes, capped
cylinders, capsules, tori; union, intersection, difference, smooth union and smooth difference;
tests/python/implicit_helpers.csg_scene) meshed at 256^3 and 512^3. Ratios against anchors
measured in the same run:

- surface(method="interval") (octree with tape shortening) vs surface(method="uniform"), same
  mesh vertex for vertex: goal <= 0.1 at 256^3
- surface(method="uniform") vs numpy (the same scene vectorised) + skimage.measure.marching_cubes:
  goal <= 0.2
- surface(method="interval") vs manifold3d.Manifold.level_set (a Python function per point) at
  an equal cell size: goal >= 100x faster
- clauses evaluated per box at each octree depth and per leaf corner point

Each ratio is printed for wall time and for CPU time (summed over threads; the one to read on a
loaded machine, where wall time also counts the other jobs' turns).

    .venv/bin/python benchmarks/bench_csg.py [--quick]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from lisse import implicit as I

from bench_common import best, best_wall_cpu

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
from implicit_helpers import csg_scene  # noqa: E402  (the scene the tests check too)


def numpy_skimage(node, box, n, slab=16):
    """The anchor: the field on the (n + 1)^3 lattice by numpy, slab by slab (the whole grid at
    once would hold dozens of 3-D temporaries), then skimage's marching cubes."""
    from skimage import measure

    xs = [np.linspace(box[2 * a], box[2 * a + 1], n + 1) for a in range(3)]
    vol = np.empty((n + 1,) * 3)
    X, Y = np.meshgrid(xs[0], xs[1], indexing="ij")
    for k0 in range(0, n + 1, slab):
        zs = xs[2][k0:k0 + slab]
        vol[:, :, k0:k0 + len(zs)] = node.field(X[:, :, None], Y[:, :, None], zs[None, None, :])
    return measure.marching_cubes(vol, 0.0)


def manifold_level_set(node, box, n):
    import manifold3d

    lo, hi = box[0::2], box[1::2]
    edge = (hi[0] - lo[0]) / n
    # manifold3d: positive inside
    return manifold3d.Manifold.level_set(lambda x, y, z: -node.scalar(x, y, z),
                                         [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]], edge)


def main(quick=False):
    node, box, counts = csg_scene()
    f = I.Function(node.expr, "xyz")
    print(f"== CSG scene: {sum(counts['primitives'].values())} primitives {counts['primitives']}, "
          f"sites {counts['sites']}; tape {f.tape_length} clauses, {f._tape.num_choices} min/max")
    sizes = (128,) if quick else (256, 512)
    for n in sizes:
        runs = 1 if n >= 512 else 2
        t_u, c_u, mu = best_wall_cpu(lambda: I.surface(f, box, resolution=n), runs)
        t_i, c_i, (mi, st) = best_wall_cpu(lambda: I.surface(f, box, method="interval",
                                                             resolution=n, return_stats=True), 3)
        same = (np.array_equal(np.asarray(mi.points), np.asarray(mu.points)) and
                np.array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices)))
        t_s, _ = best(lambda: I.surface(f, box, method="interval", resolution=n, shorten=False), 1)
        print(f"{n}^3: uniform {t_u:7.2f} s  interval {t_i:7.3f} s  ratio {t_i / t_u:6.4f}"
              f"{' (goal <= 0.1)' if n == 256 else ''}  same mesh: {same}  "
              f"(V={mi.n_vertices} F={mi.n_faces}); interval without tape shortening {t_s:6.3f} s "
              f"(ratio {t_s / t_u:6.4f})")
        print(f"   CPU time: uniform {c_u:7.2f} s  interval {c_i:7.3f} s  ratio {c_i / c_u:6.4f}"
              f"{' (goal <= 0.1)' if n == 256 else ''}")
        print(f"   boxes per octree level {st['level_boxes']}")
        print("   clauses per box per level "
              f"{[round(c, 1) for c in st['level_clauses_per_box']]}; leaf corner points "
              f"{st['leaf_points']} at {st['leaf_clauses_per_point']:.1f} clauses per point "
              f"(root tape {st['root_tape_length']})")
        if n == 256 or quick:
            t_a, c_a, _ = best_wall_cpu(lambda: numpy_skimage(node, box, n), 1)
            print(f"   numpy + skimage {t_a:7.2f} s: uniform / anchor {t_u / t_a:6.4f} (goal <= 0.2), "
                  f"interval / anchor {t_i / t_a:6.4f}; CPU time: anchor {c_a:7.2f} s, "
                  f"uniform / anchor {c_u / c_a:6.4f}, interval / anchor {c_i / c_a:6.4f}")
            t_copy, _ = best(lambda: mi.copy(), 5)
            print(f"   floor: copying the finished Mesh {t_copy * 1e3:6.1f} ms "
                  f"({t_copy / t_i:5.3f} of the interval time)")
    try:
        import manifold3d  # noqa: F401
    except ImportError:
        print("manifold3d not installed (pip install manifold3d): level_set anchor skipped")
        return
    n = 24 if quick else 40
    t0 = time.perf_counter()
    m = manifold_level_set(node, box, n)
    t_m = time.perf_counter() - t0
    t_i, mi = best(lambda: I.surface(f, box, method="interval", resolution=n), 5)
    t_u, _ = best(lambda: I.surface(f, box, resolution=n), 5)
    print(f"== vs manifold3d.Manifold.level_set at edge length {2.0 / n:.4f} ({n} cells per axis): "
          f"manifold {t_m:7.2f} s ({m.num_vert()} vertices), ours interval {t_i * 1e3:6.2f} ms "
          f"-> {t_m / t_i:8.0f}x faster (goal >= 100x); uniform {t_m / t_u:8.0f}x")


if __name__ == "__main__":
    main("--quick" in sys.argv)
