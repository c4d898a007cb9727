"""A CSG scene of many primitives for the implicit tests and benchmarks, built twice from one
description: as lisse.implicit expression text and as a numpy field (the anchor), plus a plain
Python scalar function (for manifold3d.Manifold.level_set).

Primitives (signed distances): spheres, boxes, capped cylinders, capsules, tori. Two primitives
sit at each site of a jittered 4 x 4 x 2 lattice and are combined by union, intersection,
difference, smooth union or smooth difference; the sites are united by a balanced min tree (so
the parser's nesting stays shallow and an octree box sees only its neighbours)."""
from __future__ import annotations

import math

import numpy as np


class Node:
    def __init__(self, expr, field, scalar):
        self.expr, self.field, self.scalar = expr, field, scalar


def _r(v):
    return repr(float(v))


def sphere(c, r):
    a, b, d = map(_r, c)
    return Node(f"sqrt((x-{a})^2 + (y-{b})^2 + (z-{d})^2) - {_r(r)}",
                lambda X, Y, Z: np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (Z - c[2]) ** 2) - r,
                lambda x, y, z: math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - r)


def box(c, h):
    a, b, d = map(_r, c)
    return Node(f"max(max(abs(x-{a}) - {_r(h[0])}, abs(y-{b}) - {_r(h[1])}), abs(z-{d}) - {_r(h[2])})",
                lambda X, Y, Z: np.maximum(np.maximum(np.abs(X - c[0]) - h[0],
                                                      np.abs(Y - c[1]) - h[1]),
                                           np.abs(Z - c[2]) - h[2]),
                lambda x, y, z: max(max(abs(x - c[0]) - h[0], abs(y - c[1]) - h[1]),
                                    abs(z - c[2]) - h[2]))


def cylinder(c, r, h):  # axis z, capped at c.z +- h
    a, b, d = map(_r, c)
    return Node(f"max(sqrt((x-{a})^2 + (y-{b})^2) - {_r(r)}, abs(z-{d}) - {_r(h)})",
                lambda X, Y, Z: np.maximum(np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2) - r,
                                           np.abs(Z - c[2]) - h),
                lambda x, y, z: max(math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2) - r,
                                    abs(z - c[2]) - h))


def capsule(p, q, r):
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    dd = float(d @ d)
    P, D = list(map(_r, p)), list(map(_r, d))
    t = (f"min(max(((x-{P[0]})*{D[0]} + (y-{P[1]})*{D[1]} + (z-{P[2]})*{D[2]})/{_r(dd)}, 0), 1)")
    expr = (f"sqrt((x-{P[0]}-{t}*{D[0]})^2 + (y-{P[1]}-{t}*{D[1]})^2 + (z-{P[2]}-{t}*{D[2]})^2)"
            f" - {_r(r)}")

    def field(X, Y, Z):
        T = np.clip(((X - p[0]) * d[0] + (Y - p[1]) * d[1] + (Z - p[2]) * d[2]) / dd, 0, 1)
        return np.sqrt((X - p[0] - T * d[0]) ** 2 + (Y - p[1] - T * d[1]) ** 2 +
                       (Z - p[2] - T * d[2]) ** 2) - r

    def scalar(x, y, z):
        T = min(max(((x - p[0]) * d[0] + (y - p[1]) * d[1] + (z - p[2]) * d[2]) / dd, 0), 1)
        return math.sqrt((x - p[0] - T * d[0]) ** 2 + (y - p[1] - T * d[1]) ** 2 +
                         (z - p[2] - T * d[2]) ** 2) - r
    return Node(expr, field, scalar)


def torus(c, R, r):  # around the z axis
    a, b, d = map(_r, c)
    return Node(f"sqrt((sqrt((x-{a})^2 + (y-{b})^2) - {_r(R)})^2 + (z-{d})^2) - {_r(r)}",
                lambda X, Y, Z: np.sqrt((np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2) - R) ** 2 +
                                        (Z - c[2]) ** 2) - r,
                lambda x, y, z: math.sqrt((math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2) - R) ** 2 +
                                          (z - c[2]) ** 2) - r)


def union(a, b):
    return Node(f"min({a.expr}, {b.expr})", lambda *p: np.minimum(a.field(*p), b.field(*p)),
                lambda *p: min(a.scalar(*p), b.scalar(*p)))


def intersection(a, b):
    return Node(f"max({a.expr}, {b.expr})", lambda *p: np.maximum(a.field(*p), b.field(*p)),
                lambda *p: max(a.scalar(*p), b.scalar(*p)))


def difference(a, b):
    return Node(f"max({a.expr}, -({b.expr}))", lambda *p: np.maximum(a.field(*p), -b.field(*p)),
                lambda *p: max(a.scalar(*p), -b.scalar(*p)))


def smooth_union(a, b, k):
    """Polynomial smooth minimum (Quilez), as lisse.implicit.smooth_union writes it."""
    expr = f"min({a.expr}, {b.expr}) - max({_r(k)} - abs(({a.expr}) - ({b.expr})), 0)^2/{_r(4 * k)}"

    def field(*p):
        u, v = a.field(*p), b.field(*p)
        return np.minimum(u, v) - np.maximum(k - np.abs(u - v), 0) ** 2 / (4 * k)

    def scalar(*p):
        u, v = a.scalar(*p), b.scalar(*p)
        return min(u, v) - max(k - abs(u - v), 0) ** 2 / (4 * k)
    return Node(expr, field, scalar)


def smooth_difference(a, b, k):
    nb = Node(f"-({b.expr})", lambda *p: -b.field(*p), lambda *p: -b.scalar(*p))
    expr = f"max({a.expr}, {nb.expr}) + max({_r(k)} - abs(({a.expr}) - ({nb.expr})), 0)^2/{_r(4 * k)}"

    def field(*p):
        u, v = a.field(*p), nb.field(*p)
        return np.maximum(u, v) + np.maximum(k - np.abs(u - v), 0) ** 2 / (4 * k)

    def scalar(*p):
        u, v = a.scalar(*p), nb.scalar(*p)
        return max(u, v) + max(k - abs(u - v), 0) ** 2 / (4 * k)
    return Node(expr, field, scalar)


def _balanced(nodes, op):
    while len(nodes) > 1:
        nodes = [op(nodes[i], nodes[i + 1]) if i + 1 < len(nodes) else nodes[i]
                 for i in range(0, len(nodes), 2)]
    return nodes[0]


def csg_scene(seed: int = 7):
    """64 primitives at 32 sites in (-1, 1)^3 -> (Node, box, counts by kind and operation)."""
    rng = np.random.default_rng(seed)
    kinds = ["sphere", "box", "cylinder", "capsule", "torus"]
    ops = ["smooth_union", "difference", "union", "intersection", "smooth_difference"]
    sites, used_kinds, used_ops, k = [], {}, {}, 0

    def primitive(kind, c, s):
        if kind == "sphere":
            return sphere(c, s)
        if kind == "box":
            return box(c, s * rng.uniform(0.6, 1.0, 3))
        if kind == "cylinder":
            return cylinder(c, 0.7 * s, s)
        if kind == "capsule":
            d = rng.normal(size=3)
            d *= 0.8 * s / np.linalg.norm(d)
            return capsule(c - d, c + d, 0.45 * s)
        return torus(c, 0.8 * s, 0.3 * s)

    for i in range(4):
        for j in range(4):
            for l in range(2):
                c = np.array([-0.75 + 0.5 * i, -0.75 + 0.5 * j, -0.5 + 1.0 * l])
                c = c + rng.uniform(-0.05, 0.05, 3)
                s = rng.uniform(0.13, 0.18)
                ka, kb = kinds[k % 5], kinds[(k + 2) % 5]
                a = primitive(ka, c, s)
                b = primitive(kb, c + rng.uniform(-0.08, 0.08, 3), 0.8 * s)
                op = ops[k % 5]
                node = {"smooth_union": lambda: smooth_union(a, b, 0.04),
                        "difference": lambda: difference(a, b),
                        "union": lambda: union(a, b),
                        "intersection": lambda: intersection(a, b),
                        "smooth_difference": lambda: smooth_difference(a, b, 0.03)}[op]()
                sites.append(node)
                used_kinds[ka] = used_kinds.get(ka, 0) + 1
                used_kinds[kb] = used_kinds.get(kb, 0) + 1
                used_ops[op] = used_ops.get(op, 0) + 1
                k += 1
    return _balanced(sites, union), (-1.0, 1.0) * 3, {"primitives": used_kinds, "sites": used_ops}
