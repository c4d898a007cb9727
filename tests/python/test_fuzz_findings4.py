"""Findings of the long fuzzing runs (issue 13: each libFuzzer target about 5 minutes instead of
CI's 15 s, with invariants beyond "no crash": read data valid and read back as written, parsed SVG
paths finite and continuous). Each test states the symptom it had; the minimised inputs are seeds
under fuzz/seeds/."""
from __future__ import annotations

import numpy as np
import pytest

from lisse import svg


@pytest.mark.parametrize("d", [
    "M 0 0 A 0 0 0 0 0 1 1 A 1e300 1e-300 90 1 1 2 2",  # fuzz/seeds/svg_path/arc_radii_scaled_to_inf
    "M 0 0 A 1e-300 1e300 0 0 1 1 0",
])
def test_arcs_whose_radii_scale_up_past_the_doubles_are_refused(d):
    # the radius across the chord, scaled up until the arc reaches its end (F.6.6), is 5e599: the
    # half ellipse leaves the doubles. parse_path returned arc pieces with control points -inf
    # (then flatten_path: "control_points: values must be finite"), a silent wrong path
    with pytest.raises(ValueError, match="beyond the range of doubles"):
        svg.parse_path(d)


def test_arcs_whose_chord_is_beyond_the_doubles_are_drawn():
    # the chord from -1e308 to 1e308 is 2e308 long; halved first, the half circle of radius 1e308
    # about the origin is within the doubles
    p = svg.flatten_path(svg.parse_path("M -1e308 0 A 1e308 1e308 0 0 1 1e308 0"), 1e300)[0]
    assert np.isfinite(p).all()
    np.testing.assert_allclose(np.hypot(p[:, 0] / 1e308, p[:, 1] / 1e308), 1, rtol=1e-12)
    assert p[:, 1].min() < -0.99e308   # sweep 1 from (-r, 0) to (r, 0) passes through (0, -r)


@pytest.mark.parametrize("r", [1e-320, 5e-324])
def test_arcs_on_subnormal_radii_are_half_circles_on_their_chord(r):
    # the ratio chord / radius overflowed to inf and so did the scaled radii: control points
    # NaN (flatten_path: "values must be finite"); the radii scale up to the half chord (F.6.6)
    p = svg.flatten_path(svg.parse_path(f"M 3 3 A {r} {r} 0 1 1 4 4"), 1e-9)[0]
    np.testing.assert_allclose(np.hypot(*(p - 3.5).T), np.sqrt(0.5), rtol=1e-12)
    assert len(p) > 10 and tuple(p[-1]) == (4.0, 4.0)


def test_obj_tags_ending_in_a_backslash_are_written_so_that_they_read_back(tmp_path):
    # an unknown tag is kept verbatim and written back; one whose last word ends in '\' then
    # continued onto the next line when read: the next tag was swallowed (OSError "tag 'a'
    # declares 0/0/1 arguments but has 5") and the last one lost its backslash
    import lisse
    src = tmp_path / "tags.obj"
    src.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                   "t a 0/0/1 x\\ \nt b 0/0/1 y\\ \n")
    with pytest.warns(UserWarning, match="kept verbatim"):
        first = lisse.read(str(src))
    out1, out2 = tmp_path / "once.obj", tmp_path / "twice.obj"
    lisse.write(str(out1), first)
    with pytest.warns(UserWarning, match="kept verbatim"):
        again = lisse.read(str(out1))
    lisse.write(str(out2), again)
    assert out2.read_bytes() == out1.read_bytes()
    assert b"t a 0/0/1 x\\" in out1.read_bytes() and b"t b 0/0/1 y\\" in out1.read_bytes()
    np.testing.assert_array_equal(np.asarray(again.points), np.asarray(first.points))


def _gaps(d):
    segs = [s for sp in svg.parse_path(d).subpaths for s in sp.segments]
    return [(a.control_points[-1].tolist(), b.control_points[0].tolist())
            for a, b in zip(segs, segs[1:]) if tuple(a.control_points[-1]) != tuple(b.control_points[0])]


def test_arc_pieces_start_exactly_where_the_last_ended():
    # a piece's start was recomputed at t1 + i step, the last one's end at t1 + (i-1) step + step:
    # an ulp apart (1.1248444488869593 then ...596), a path with gaps
    assert _gaps("M0 0a1 1 0 11-0 1a1 1 0 00-10 0") == []   # fuzz/seeds/svg_path/arc_piece_gap
    rng = np.random.default_rng(4)
    for _ in range(200):
        rx, ry, phi, x, y = (float(v) for v in np.concatenate(
            [10 ** rng.uniform(-3, 3, 2), rng.uniform(-720, 720, 1),
             rng.normal(size=2) * 10 ** rng.uniform(-3, 3)]))
        for large in (0, 1):
            d = f"M 0 0 A {rx!r} {ry!r} {phi!r} {large} 1 {x!r} {y!r} a 1 2 0 {large} 0 3 -1"
            assert _gaps(d) == [], d


def test_arcs_rotated_by_quarter_turns_read_back_as_written():
    # radii 1 and 1e-300 scale to 5e299 and 0.5; rotated 90 degrees with cos = 6e-17, the minor
    # axis moved 3e283 and each written piece read back as another arc (its middle control point
    # at half the distance). Quarter turns are now exact.
    d = "M 0 0 A 0 0 0 0 0 1 1 A 1 1e-300 90 1 1 2 2"   # fuzz/seeds/svg_path/arc_eccentric_round_trip
    for phi in (90, 180, 270, -90, 450):
        p = svg.parse_path(d.replace(" 90 ", f" {phi} "))
        q = svg.parse_path(svg.write_path(p))
        a = np.array([s.control_points for s in p.subpaths[0].segments[1:]])
        b = np.array([s.control_points for s in q.subpaths[0].segments[1:]])
        assert a.shape == b.shape
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-300)
