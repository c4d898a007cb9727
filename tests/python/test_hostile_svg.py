"""SVG paths under hostile numbers (issue 13): arcs whose radii are near 1e300 or 1e-300 next to
their chord, and areas of polygons far from the origin; references svgpathtools and closed
forms."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from lisse import svg


def _flat(d, tolerance=1e-6):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return svg.flatten_path(svg.parse_path(d), tolerance)[0]


def test_arcs_whose_radii_are_scaled_up_from_1e_300():
    # the scale-up factor sqrt(lam) overflowed: "control_points: values must be finite"
    p = _flat("M 0 0 A 1e-300 1e-300 0 1 1 1 1")
    # radii too small are scaled up until the arc fits: a half circle on the chord (F.6.6)
    np.testing.assert_allclose(np.hypot(*(p - 0.5).T), np.sqrt(0.5), rtol=1e-12)
    assert len(p) > 10


@pytest.mark.parametrize("r", [1e6, 1e150, 1e300])
def test_short_arcs_on_huge_radii_stay_on_their_chord(r):
    # the middle control points were computed from a centre 1e300 away: (0.25, 7e283)
    p = _flat(f"M 0 0 A {r} {r} 0 0 1 1 1")
    sagitta = 1 / (4 * r)        # chord sqrt(2): sagitta = chord^2 / (8 r)
    assert np.abs(p[:, 0] - p[:, 1]).max() <= np.sqrt(2) * sagitta + 1e-12
    assert p.min() >= -1e-12 and p.max() <= 1 + 1e-12


def test_large_arcs_on_huge_radii_go_around():
    # the end angles rounded to one value and the large arc collapsed to its chord
    p = svg.parse_path("M 0 0 A 1e300 1e300 0 1 1 1 1")
    q = _flat("M 0 0 A 1e300 1e300 0 1 1 1 1", 1e285)
    assert np.abs(q).max() > 1e300           # a circle of radius 1e300
    assert len(p) == 1 and np.allclose(q[-1], [1, 1])


def test_arcs_match_svgpathtools():
    import svgpathtools as spt
    rng = np.random.default_rng(1)
    for _ in range(60):
        rx, ry = (float(v) for v in 10 ** rng.uniform(-2, 2, 2))
        phi, (x, y) = float(rng.uniform(-360, 360)), (float(v) for v in rng.normal(size=2) * 3)
        large, sweep = (int(v) for v in rng.integers(0, 2, 2))
        d = f"M 0 0 A {rx!r} {ry!r} {phi!r} {large} {sweep} {x!r} {y!r}"
        ref = spt.parse_path(d)[0]
        pts = _flat(d)
        c, R, t = ref.center, ref.radius, np.radians(ref.rotation)
        q = (pts - [c.real, c.imag]) @ np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        np.testing.assert_allclose(np.hypot(q[:, 0] / R.real, q[:, 1] / R.imag), 1, atol=1e-9)
        mid = ref.point(0.5)   # the same arc of the ellipse, not its complement
        assert np.hypot(*(pts - [mid.real, mid.imag]).T).min() < 1e-3 * max(R.real, R.imag)


def test_polygon_area_far_from_the_origin():
    # the shoelace on absolute coordinates cancelled every digit: a unit square at 1e8 had area 0
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert svg.polygon_area([square + 1e8]) == 1.0
    assert svg.polygon_area([square * 2 + [3e12, -7e12], square[::-1] + 1e15]) == 4.0 - 1.0


def test_a_command_after_z_starts_the_next_subpath_at_the_closed_ones_start():
    # SVG 1.1 8.3.3; refused before ("path data must start with a move")
    import svgpathtools as spt
    d = "M 10 10 l 1 0 l 0 1 z l 5 5 z z L 0 3"
    ours = [p for sub in svg.flatten_path(svg.parse_path(d), 1e-9) for p in sub]
    ref = spt.parse_path(d)
    corners = [(s.start.real, s.start.imag) for s in ref] + [(ref[-1].end.real, ref[-1].end.imag)]
    # the same corner sequence (each subpath's closing line ends where the next one starts)
    dedup = [tuple(p) for i, p in enumerate(np.asarray(ours)) if i == 0 or tuple(p) != tuple(ours[i - 1])]
    assert dedup == [c for i, c in enumerate(corners) if i == 0 or c != corners[i - 1]]
    with pytest.raises(ValueError, match="must start with a move"):
        svg.parse_path("l 1 1")


def test_large_arcs_around_a_centre_beyond_doubles_are_refused():
    # rather than drawn as their chord or as a small arc
    with pytest.raises(ValueError, match="beyond the range of doubles"):
        svg.parse_path("M 0 0 A 1.7e308 1.7e308 0 1 1 1 1")
    assert svg.write_path(svg.parse_path("M 0 0 A 1.7e308 1.7e308 0 0 1 1 1")) == "M0 0 L1 1"
