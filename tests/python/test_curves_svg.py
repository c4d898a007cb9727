"""SVG path data: parsing against svgpathtools, glyph outlines (matplotlib's TextPath) parsed,
written back and flattened within tolerance, malformed data with positions."""
from __future__ import annotations

from math import comb

import numpy as np
import pytest

from lisse import curves as C
from lisse import svg
from lisse.demo.curves import glyph_path_data  # test input: a text outline as SVG path data

import svgpathtools  # noqa: E402  (a test requirement: third_party/requirements.txt)


def cplx(p):
    return complex(p[0], p[1])


def check_against_svgpathtools(d, tol=1e-12):
    ours = svg.parse_path(d).segments()
    ref = svgpathtools.parse_path(d)
    # svgpathtools keeps a whole arc as one segment; ours splits it into <= 90 degree pieces.
    i = 0
    for seg in ref:
        if isinstance(seg, svgpathtools.Arc):
            pieces = []
            while i < len(ours) and ours[i].is_rational:
                pieces.append(ours[i])
                i += 1
                if abs(cplx(pieces[-1].control_points[-1]) - seg.end) < tol:
                    break
            assert abs(cplx(pieces[0].control_points[0]) - seg.start) < tol
            assert abs(cplx(pieces[-1].control_points[-1]) - seg.end) < tol
            # Every point of our pieces lies on svgpathtools' ellipse, and its samples on ours.
            rot = np.exp(-1j * np.radians(seg.rotation))
            for pc in pieces:
                z = (pc.evaluate(np.linspace(0, 1, 50)) @ [1, 1j] - seg.center) * rot
                assert np.abs((z.real / seg.radius.real) ** 2 + (z.imag / seg.radius.imag) ** 2 - 1).max() < tol
            refpts = np.array([[seg.point(t).real, seg.point(t).imag] for t in np.linspace(0, 1, 7)])
            dist = np.min([pc.closest_point(refpts).distance for pc in pieces], axis=0)
            assert dist.max() < 1e-9
            continue
        s = ours[i]
        i += 1
        want = {svgpathtools.Line: 1, svgpathtools.QuadraticBezier: 2, svgpathtools.CubicBezier: 3}[type(seg)]
        assert s.degree == want
        for k, z in enumerate(seg.bpoints()):
            assert abs(cplx(s.control_points[k]) - z) < tol
    assert i == len(ours)


@pytest.mark.parametrize("d", [
    "M 10 20 L 30 40 H 50 V 10 Q 60 0 70 10 T 90 10 C 100 20 110 20 120 10 S 140 0 150 10 Z",
    "m10,20 l20,20 h20 v-30 q10-10 20 0 t20 0 c10 10 20 10 30 0 s20-10 30 0 z m5 5 l1 1",
    "M0 0 A 30 20 15 0 1 50 10 a 25 25 0 1 0 -20 30 A 5 5 0 0 1 100 0",
    "M1.5.5L2e1-3.5e-1l.5.5-1-1M3 3 4 4",
    "M0,0a10,5,0,1,1,10,10",
    "M0 0a10 5 0 1110 10",  # compact flags
])
def test_parse_matches_svgpathtools(d):
    check_against_svgpathtools(d)


def test_glyph_outlines_parse_write_and_flatten():
    d = glyph_path_data()
    check_against_svgpathtools(d)
    path = svg.parse_path(d)
    assert len(path.subpaths) >= 4 and all(sp.closed for sp in path.subpaths)
    # Written back and parsed again: the same segments, exactly.
    again = svg.parse_path(svg.write_path(path))
    a, b = path.segments(), again.segments()
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.control_points, y.control_points)
    ref = svgpathtools.parse_path(d)
    for tol in (0.5, 0.05, 0.005):
        lines = svg.flatten_path(path, tol)
        worst = 0.0
        for sp, poly in zip(path.subpaths, lines):
            for seg in sp.segments:
                P = seg.control_points
                n = len(P) - 1
                t = np.linspace(0, 1, 200)[:, None]
                # Closed-form Bernstein sum (not our kernel) for the exact points.
                B = sum(comb(n, i) * t ** i * (1 - t) ** (n - i) * P[i] for i in range(n + 1))
                worst = max(worst, C.polyline_distance(B, poly).max())
        assert worst <= tol, (tol, worst)
    # Area: shoelace of our fine flattening vs svgpathtools' own dense sampling.
    area = svg.polygon_area(svg.flatten_path(path, 1e-4))
    dense = []
    for sp in ref.continuous_subpaths():
        z = np.concatenate([[s.point(t) for t in np.linspace(0, 1, 400)] for s in sp])
        dense.append(np.column_stack([z.real, z.imag]))
    assert abs(area - svg.polygon_area(dense)) <= 1e-3 * abs(area)


@pytest.mark.parametrize("d, pos, what", [
    ("L 1 2", 0, "must start with a move|start with a command"),
    ("M 0 0 L 1 x", 10, "expected a number for 'L'"),
    ("M 0 0 C 1 2 3 4 5", 17, "expected a number for 'C'"),
    ("M 0 0 A 5 5 0 2 0 10 10", 14, "arc flag"),
    ("M 0 0 K 3 3", 6, "unknown command 'K'"),
    ("M 0 0 Z 4", 8, "unexpected '4' after 'Z'"),
    ("5 5", 0, "start with a command"),
])
def test_malformed_path_data(d, pos, what):
    with pytest.raises(ValueError, match=rf"position {pos}: .*({what})"):
        svg.parse_path(d)


def test_relative_equals_absolute():
    a = svg.parse_path("M 10 10 L 20 20 Q 30 0 40 20 C 50 30 60 30 70 20 Z")
    b = svg.parse_path("m 10 10 l 10 10 q 10 -20 20 0 c 10 10 20 10 30 0 z")
    for x, y in zip(a.segments(), b.segments()):
        np.testing.assert_allclose(x.control_points, y.control_points, atol=1e-14)
