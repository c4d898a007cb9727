"""Before/after identity check of our own limit evaluation (not part of the test suite).

    .venv/bin/python tests/limit_identity.py dump before.npz      # with the old build
    .venv/bin/python tests/limit_identity.py dump after.npz       # with the new build
    .venv/bin/python tests/limit_identity.py compare before.npz after.npz

Over every Catmull-Clark and Loop shape of the OpenSubdiv corpus (options as the regression
harness reads them) plus random triangle soups: evaluate() with second derivatives at dense
random points, at points crowded towards the faces' corners (10^-1 .. 10^-12 away, and exactly
at them), and tessellate(4)'s points and normals. compare prints, per shape, the largest
deviation of each quantity relative to its own magnitude over the shape (max |a - b| / max |b|)
and exits 1 when one exceeds --tol (1e-14 by default, after the whole list)."""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "python"))

import lisse  # noqa: E402
from lisse.limit import SubdivisionSurface  # noqa: E402

from conftest import CORPUS  # noqa: E402
from subdiv_helpers import corpus_options  # noqa: E402
from test_limit import _live_faces  # noqa: E402

QUANTITIES = ("positions", "du", "dv", "duu", "duv", "dvv")


def soup(triangles, vertices, seed, coincident=False):
    rng = np.random.default_rng(seed)
    pts = np.zeros((vertices, 3)) if coincident else rng.random((vertices, 3))
    tris = np.argsort(rng.random((triangles, vertices)), axis=1)[:, :3] if vertices < 64 else \
        np.array([rng.choice(vertices, 3, replace=False) for _ in range(triangles)])
    return lisse.Mesh(pts, np.asarray(tris, dtype=np.int64))


def shapes():
    for path in sorted(CORPUS.glob("*.obj")):
        if path.stem.startswith("bilinear"):
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = lisse.read(str(path))
        o = corpus_options(path.stem, m)
        yield path.stem, m, o
    for scheme in ("catmull-clark", "loop"):
        for coincident in (False, True):
            m = soup(600, 100, 1, coincident)
            yield f"soup_{scheme}{'_coincident' if coincident else ''}", m, {"scheme": scheme}


def live_faces(surf, m):
    return _live_faces(surf, m).astype(np.int64)


def locations(surf, m, rng, dense=3000, crowded=3000):
    """(faces, uv): random points, points crowded towards corners, and the corners themselves."""
    faces = live_faces(surf, m)
    if faces.size == 0:
        return faces, np.zeros((0, 2))
    sizes = np.asarray(m.face_sizes)
    loop = surf.scheme == "loop"
    f = rng.choice(faces, dense + crowded)
    uv = rng.random((dense + crowded, 2))
    if loop:
        flip = uv.sum(1) > 1
        uv[flip] = 1 - uv[flip]
    # crowded: towards corner 0..3 of the (sub-)face, 10^-1 .. 10^-12 away (some exactly at it)
    c = slice(dense, dense + crowded)
    scale = 10.0 ** -rng.integers(1, 13, crowded)
    scale[rng.random(crowded) < 0.1] = 0.0
    d = rng.random((crowded, 2)) * scale[:, None]
    if loop:
        k = rng.integers(0, 3, crowded)
        a, b = d[:, 0] / 2, d[:, 1] / 2
        uv[c] = np.where((k == 0)[:, None], np.column_stack([a, b]),
                         np.where((k == 1)[:, None], np.column_stack([1 - a - b, b]),
                                  np.column_stack([a, 1 - a - b])))
    else:
        corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        k = rng.integers(0, 4, crowded)
        sign = np.where(corners[k] > 0, -1.0, 1.0)
        uv[c] = corners[k] + sign * d
    # n-gons: each point into a random quad sub-face [col, col + 1/2] x [row, row + 1/2]
    if not loop:
        size = sizes[f]
        g = np.ceil(np.sqrt(size)).astype(int)
        sub = rng.integers(0, 1 << 30, f.size) % size
        ngon = size != 4
        uv[ngon] = uv[ngon] * 0.5 + np.column_stack([sub % g, sub // g])[ngon]
    return f, uv


def dump(out_path):
    rng = np.random.default_rng(20261218)
    data = {}
    for name, m, o in shapes():
        surf = SubdivisionSurface(m, o["scheme"], **{k: v for k, v in o.items() if k != "scheme"})
        f, uv = locations(surf, m, rng)
        if f.size:
            r = surf.evaluate(f, uv, derivatives=2)
            for q in QUANTITIES:
                data[f"{name}/{q}"] = getattr(r, q)
        try:
            t, normals = surf.tessellate(4)
            data[f"{name}/tess_points"] = np.asarray(t.points)
            data[f"{name}/tess_normals"] = np.asarray(normals)
        except ValueError as e:  # every face a hole
            print(name, "tessellate:", e)
        print(f"{name}: {f.size} points", flush=True)
    np.savez_compressed(out_path, **data)


def judge_against_bfr(a, b, names, tol):
    """Per differing shape: at the points where a and b differ (beyond tol of the quantity's
    scale), how many of each are nearer Bfr (backend="opensubdiv", approximation levels 10) and
    the largest distance to Bfr of each there, relative to that scale."""
    rng = np.random.default_rng(20261218)
    print("at the points that differ, distance to Bfr relative to the quantity's scale:")
    for name, m, o in shapes():
        surf = SubdivisionSurface(m, o["scheme"], **{k: v for k, v in o.items() if k != "scheme"})
        f, uv = locations(surf, m, rng)
        if name not in names:
            continue
        rows = []
        if f.size:
            idx = np.zeros(f.size, bool)
            for q in QUANTITIES[:3]:
                x, y = a[f"{name}/{q}"], b[f"{name}/{q}"]
                idx |= np.abs(x - y).max(1) > tol * np.abs(x).max()
            if idx.any():
                try:
                    r = surf.evaluate(f[idx], uv[idx], derivatives=1, backend="opensubdiv")
                    for q in QUANTITIES[:3]:
                        x, y = a[f"{name}/{q}"][idx], b[f"{name}/{q}"][idx]
                        ref, scale = getattr(r, q), np.abs(a[f"{name}/{q}"]).max() or 1.0
                        da, db = np.abs(x - ref).max(1) / scale, np.abs(y - ref).max(1) / scale
                        rows.append(f"{q}: {idx.sum()} pts, a nearer {(da < db).sum()}, b nearer "
                                    f"{(db < da).sum()}, max a {da.max():.2g} b {db.max():.2g}")
                except (RuntimeError, ValueError) as e:
                    rows.append(f"Bfr refuses: {str(e)[:60]}")
        key = f"{name}/tess_normals"
        if key in a.files:
            x, y = a[key], b[key]
            idx = np.abs(x - y).max(1) > tol
            if idx.any():
                try:
                    _, ref = surf.tessellate(4, backend="opensubdiv")
                    da, db = np.abs(x - ref).max(1)[idx], np.abs(y - ref).max(1)[idx]
                    rows.append(f"normals: {idx.sum()} pts, a nearer {(da < db).sum()}, b nearer "
                                f"{(db < da).sum()}, max a {da.max():.2g} b {db.max():.2g}")
                except (RuntimeError, ValueError) as e:
                    rows.append(f"Bfr refuses: {str(e)[:60]}")
        print(f"  {name}: " + "; ".join(rows))


def compare(a_path, b_path, tol, reference=False):
    a, b = np.load(a_path), np.load(b_path)
    assert sorted(a.files) == sorted(b.files), set(a.files) ^ set(b.files)
    worst, failed = {}, []
    for key in sorted(a.files):
        x, y = a[key], b[key]
        assert x.shape == y.shape, key
        finite = np.isfinite(x) & np.isfinite(y)
        assert (np.isfinite(x) == np.isfinite(y)).all(), f"{key}: non-finite values differ"
        scale = np.abs(x[finite]).max(initial=0.0)
        dev = np.abs(x[finite] - y[finite]).max(initial=0.0) / scale if scale > 0 else \
            float(np.abs(x[finite] - y[finite]).max(initial=0.0))
        shape, q = key.split("/")
        worst[q] = max(worst.get(q, 0.0), dev)
        if dev > tol:
            failed.append((key, dev))
    for key, dev in failed:
        print(f"DIFFERS {key}: {dev:.3g}")
    if failed and reference:
        judge_against_bfr(a, b, {key.split("/")[0] for key, _ in failed}, tol)
    print("largest relative deviation per quantity over all shapes:")
    for q, dev in sorted(worst.items()):
        print(f"  {q:13s} {dev:.3g}")
    print(f"{len(a.files)} arrays compared, {len(failed)} above {tol:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("out")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--tol", type=float, default=1e-14)
    c.add_argument("--bfr", action="store_true",
                   help="for the shapes that differ, which of a and b is nearer Bfr's values")
    args = p.parse_args()
    if args.cmd == "dump":
        dump(args.out)
    else:
        sys.exit(compare(args.a, args.b, args.tol, args.bfr))
