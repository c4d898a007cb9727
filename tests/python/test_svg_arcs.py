"""Elliptical arcs (SVG A) through parse_path -> write_path -> parse_path.

The reference is the SVG 1.1 implementation notes' endpoint-to-centre conversion (F.6.5, with
the out-of-range radii scale-up of F.6.6), computed here with numpy from the arc's numbers, and
evaluated at the angles of its sweep; the path's segments are evaluated here too (Bernstein
form, weights). Before write_path emitted each A command whole, every piece was rewritten as an
arc of its own, whose centre the reader recomputed from rounded control points: of 600 random
arcs, 12 read back farther than 1e-9 of their size at radii ratio 1e4, 556 at 1e8, 600 at 1e12.
"""
import math

import numpy as np
import pytest

import lisse

FIELDS = lisse.svg._FIELDS  # the flat arrays, in their order


# ---- the reference (F.6.5 / F.6.6), independent of lisse ------------------------------------

def reference_arc(p0, rx, ry, phi_deg, large, sweep, p1):
    """(f, theta1, dtheta): f(theta) -> points (n, 2) of the ellipse, the arc theta1 + [0, dtheta];
    None when F.6.2 makes the arc a line (a zero radius), "empty" when the ends coincide."""
    x0, y0 = p0
    x1, y1 = p1
    if (x0, y0) == (x1, y1):
        return "empty"
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0:
        return None
    phi = math.radians(phi_deg % 360.0)
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (x0 - x1) / 2, (y0 - y1) / 2
    x1p, y1p = c * dx + s * dy, -s * dx + c * dy                      # (F.6.5.1)
    lam = (x1p / rx) ** 2 + (y1p / ry) ** 2                            # (F.6.6.2)
    if lam > 1:
        rx, ry = math.sqrt(lam) * rx, math.sqrt(lam) * ry              # (F.6.6.3)
        coef = 0.0
    else:
        num = rx * rx * ry * ry - rx * rx * y1p * y1p - ry * ry * x1p * x1p
        coef = math.sqrt(max(0.0, num / (rx * rx * y1p * y1p + ry * ry * x1p * x1p)))
        if large == sweep:
            coef = -coef
    cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx             # (F.6.5.2)
    cx = c * cxp - s * cyp + (x0 + x1) / 2                             # (F.6.5.3)
    cy = s * cxp + c * cyp + (y0 + y1) / 2

    def angle(ux, uy, vx, vy):  # (F.6.5.4's signed angle, by atan2: acos near +-1 loses 1e-8)
        return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

    ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
    vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
    theta1 = angle(1.0, 0.0, ux, uy)
    dtheta = angle(ux, uy, vx, vy) % (2 * math.pi)                     # (F.6.5.6)
    if not sweep:
        dtheta -= 2 * math.pi
    # (F.6.5.6 leaves the modulo's 0 / 2 pi to the flags when the ends straddle the centre)
    if dtheta == 0 and large:
        dtheta = 2 * math.pi if sweep else -2 * math.pi

    def f(theta):
        ct, st = np.cos(theta), np.sin(theta)
        return np.stack([cx + c * rx * ct - s * ry * st, cy + s * rx * ct + c * ry * st], axis=-1)

    return f, theta1, dtheta


def distance_to_curve(points, f, t0, t1, n=8192):
    """Distance of each point to the curve f([t0, t1]): the nearest of n samples, refined by a
    ternary search within a sample spacing of the three nearest samples."""
    ts = np.linspace(t0, t1, n)
    samples = f(ts)
    d = np.linalg.norm(points[:, None, :] - samples[None, :, :], axis=2)
    h = (t1 - t0) / (n - 1)
    best = np.full(len(points), np.inf)
    for k in np.argsort(d, axis=1)[:, :3].T:
        lo = np.clip(ts[k] - h, min(t0, t1), max(t0, t1))
        hi = np.clip(ts[k] + h, min(t0, t1), max(t0, t1))
        for _ in range(90):
            a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
            da = np.linalg.norm(points - f(a), axis=1)
            db = np.linalg.norm(points - f(b), axis=1)
            lo, hi = np.where(da < db, lo, a), np.where(da < db, b, hi)
        best = np.minimum(best, np.linalg.norm(points - f((lo + hi) / 2), axis=1))
    return best


def segment_points(P, w, t):
    """A (rational) Bézier segment at parameters t, in Bernstein form."""
    P = np.asarray(P, float)
    d = len(P) - 1
    w = np.ones(d + 1) if w is None else np.asarray(w, float)
    B = np.stack([math.comb(d, i) * t ** i * (1 - t) ** (d - i) for i in range(d + 1)], axis=1) * w
    return B @ P / B.sum(axis=1, keepdims=True)


def path_points(path, n=33):
    return np.vstack([segment_points(s.control_points, s.weights, np.linspace(0, 1, n))
                      for sp in path.subpaths for s in sp.segments])


def arrays(path):
    return dict(zip(FIELDS, path._flat()))


def assert_same_arrays(a, b):
    for k in FIELDS:
        assert a[k].shape == b[k].shape and np.array_equal(a[k], b[k]), k


def arc_text(p0, rx, ry, phi, large, sweep, p1):
    return f"M{p0[0]!r} {p0[1]!r} A{rx!r} {ry!r} {phi!r} {int(large)} {int(sweep)} {p1[0]!r} {p1[1]!r}"


def random_arcs(ratio, count, seed):
    """Arcs of radii ratio `ratio` (either radius the larger), random rotation, flags and ends:
    half with ends on an ellipse 1.2-3 times smaller than the radii (F.6.5 applies), half with
    random ends (mostly radii too small for the chord: F.6.6 scales them up)."""
    rng = np.random.default_rng(seed)
    for i in range(count):
        big = float(10 ** rng.uniform(-1, 2))
        rx, ry = (big, big / ratio) if rng.random() < 0.5 else (big / ratio, big)
        phi = float(rng.uniform(-720, 720))
        large, sweep = bool(rng.integers(2)), bool(rng.integers(2))
        if i % 2 == 0:
            shrink = rng.uniform(1.2, 3.0)
            c = rng.uniform(-100, 100, 2)
            ta, tb = rng.uniform(0, 2 * math.pi, 2)
            cp, sp = math.cos(math.radians(phi)), math.sin(math.radians(phi))
            ends = [c + np.array([cp * rx * math.cos(t) - sp * ry * math.sin(t),
                                  sp * rx * math.cos(t) + cp * ry * math.sin(t)]) / shrink
                    for t in (ta, tb)]
            p0, p1 = (tuple(map(float, e)) for e in ends)
        else:
            p0, p1 = (tuple(map(float, rng.uniform(-100, 100, 2))) for _ in range(2))
        yield p0, rx, ry, phi, large, sweep, p1


def check_against_reference(path, arc, rel):
    """The path (one subpath from arc's p0) runs from p0 to p1 on the reference arc, within
    rel times the arc's size."""
    p0, p1 = arc[0], arc[-1]
    ref = reference_arc(*arc)
    segs = path.subpaths[0].segments
    if ref == "empty":
        assert segs == []
        return
    assert np.array_equal(segs[0].control_points[0], p0)
    assert np.array_equal(segs[-1].control_points[-1], p1)
    pts = path_points(path)
    if ref is None:  # a line
        assert [s.degree for s in segs] == [1]
        return
    f, t1, dt = ref
    size = np.ptp(f(np.linspace(t1, t1 + dt, 4097)), axis=0).max()
    err = distance_to_curve(pts, f, t1, t1 + dt).max()
    assert err <= rel * size, (err / size, arc_text(*arc))


# ---- the round trip -------------------------------------------------------------------------

@pytest.mark.parametrize("ratio", [1.0, 1e4, 1e8, 1e12])
def test_random_arcs_round_trip_to_the_same_segments_on_the_reference_arc(ratio):
    for arc in random_arcs(ratio, 60, seed=int(math.log10(ratio)) + 7):
        d = arc_text(*arc)
        first = lisse.svg.parse_path(d)
        again = lisse.svg.parse_path(lisse.svg.write_path(first))
        assert_same_arrays(arrays(first), arrays(again))
        # F.6.5 in doubles is itself ill-conditioned for eccentric arcs (an ulp of an end
        # point moves the arc's frame coordinates by eps times the radii ratio): the parse and
        # the reference, rounding differently, agree to about that
        check_against_reference(again, arc, max(1e-9, 64 * np.finfo(float).eps * ratio))


@pytest.mark.parametrize("large", [False, True])
@pytest.mark.parametrize("sweep", [False, True])
@pytest.mark.parametrize("ratio", [1.0, 1e8])
def test_each_flag_combination_reads_back_as_its_own_arc(large, sweep, ratio):
    # ends on an ellipse half the radii: the four flag combinations are four different arcs
    rx, ry, phi = 40.0, 40.0 / ratio, 25.0
    cp, sp = math.cos(math.radians(phi)), math.sin(math.radians(phi))
    ends = [(3 + (cp * rx * math.cos(t) - sp * ry * math.sin(t)) / 2,
             -5 + (sp * rx * math.cos(t) + cp * ry * math.sin(t)) / 2) for t in (0.4, 2.9)]
    arc = (ends[0], rx, ry, phi, large, sweep, ends[1])
    again = lisse.svg.parse_path(lisse.svg.write_path(lisse.svg.parse_path(arc_text(*arc))))
    check_against_reference(again, arc, 1e-9)
    f, t1, dt = reference_arc(*arc)
    assert (abs(dt) > math.pi) == large and (dt > 0) == sweep  # (the reference itself)


@pytest.mark.parametrize("arc", [
    ((0.0, 0.0), 0.0, 5.0, 10.0, True, True, (3.0, 4.0)),     # rx = 0: a line (F.6.2)
    ((0.0, 0.0), 5.0, 0.0, 10.0, False, True, (3.0, 4.0)),    # ry = 0
    ((0.0, 0.0), 0.0, 0.0, 0.0, True, False, (-3.0, 4.0)),
    ((1.0, 2.0), 5.0, 1e-9, 0.0, True, True, (1.0, 2.0)),     # ends coincide: nothing drawn
    ((0.0, 0.0), -3.0, -1e-6, 45.0, True, False, (7.0, 1.0)),  # negative radii: their sizes
])
def test_degenerate_radii(arc):
    again = lisse.svg.parse_path(lisse.svg.write_path(lisse.svg.parse_path(arc_text(*arc))))
    check_against_reference(again, arc, 1e-9)


@pytest.mark.parametrize("ratio", [1.0, 1e4, 1e8, 1e12])
def test_radii_too_small_are_scaled_up_to_a_half_ellipse(ratio):
    rng = np.random.default_rng(3)
    for _ in range(20):
        p0, p1 = (tuple(map(float, rng.uniform(-50, 50, 2))) for _ in range(2))
        arc = (p0, 1e-3, 1e-3 / ratio, float(rng.uniform(0, 360)), bool(rng.integers(2)),
               bool(rng.integers(2)), p1)
        assert reference_arc(*arc)[2] in (math.pi, -math.pi) or \
            abs(abs(reference_arc(*arc)[2]) - math.pi) < 1e-6  # F.6.6: half an ellipse
        first = lisse.svg.parse_path(arc_text(*arc))
        again = lisse.svg.parse_path(lisse.svg.write_path(first))
        assert_same_arrays(arrays(first), arrays(again))
        check_against_reference(again, arc, 1e-9)


def test_the_object_route_writes_what_the_array_route_writes():
    d = " ".join(arc_text(*a) for a in random_arcs(1e8, 10, seed=5)) + " z"
    flat = lisse.svg.parse_path(d)
    objects = lisse.svg.parse_path(d)
    objects.subpaths  # noqa: B018 (builds the Bezier objects; write_path packs them)
    assert lisse.svg.write_path(objects) == lisse.svg.write_path(flat)
    assert_same_arrays(arrays(lisse.svg.parse_path(lisse.svg.write_path(objects))), arrays(flat))


# ---- pieces without (or with stale) provenance ----------------------------------------------

def conic_distance(points, P, w):
    """Distance of points to the rational quadratic (P0, P1, P2; 1, w, 1)."""
    return distance_to_curve(points, lambda t: segment_points(P, [1, w, 1], np.atleast_1d(t).ravel())
                             .reshape(np.shape(t) + (2,)), 0.0, 1.0, n=256)


def check_within(path, originals, starts, rel):
    """Every read-back point within rel of the path's size from one of the original pieces, and
    each original piece's ends at the end of a read-back segment (no piece lost: the read-back
    is one chain from the first start to the last end)."""
    pts = path_points(path, 17)
    every = np.vstack([segment_points(P, w, np.linspace(0, 1, 17)) for P, w in originals] + [starts])
    size = np.ptp(every, axis=0).max()
    d = np.min([conic_distance(pts, P, w[1]) if w is not None else
                distance_to_curve(pts, lambda t, P=P: segment_points(P, None, np.atleast_1d(t).ravel())
                                  .reshape(np.shape(t) + (2,)), 0.0, 1.0, n=256)
                for P, w in originals], axis=0)
    assert d.max() <= rel * size, d.max() / size
    ends = np.array([s.control_points[-1] for sp in path.subpaths for s in sp.segments])
    for P, _ in originals:
        assert np.linalg.norm(ends - P[-1], axis=1).min() <= rel * size


@pytest.mark.parametrize("ratio", [1.0, 1e4, 1e8, 1e12])
def test_pieces_without_their_command_read_back_within_1e_12(ratio):
    for arc in list(random_arcs(ratio, 8, seed=11)):
        path = lisse.svg.parse_path(arc_text(*arc))
        originals = []
        for s in path.subpaths[0].segments:
            if hasattr(s, "svg_source"):
                del s.svg_source  # a path built from pieces: no A command to emit
            originals.append((s.control_points.copy(), None if s.weights is None else s.weights.copy()))
        written = lisse.svg.write_path(path)
        assert len(written) < 20000
        again = lisse.svg.parse_path(written)
        check_within(again, originals, path.subpaths[0].start[None], 1e-12)


def test_an_edited_piece_is_not_written_as_its_stale_command():
    arc = ((-37.5, 12.25), 80.125, 8.0125e-7, 33.3, True, False, (41.5, -63.75))
    path = lisse.svg.parse_path(arc_text(*arc))
    segs = path.subpaths[0].segments
    assert len(segs) >= 2 and all(s.svg_source[3] == i + 1 for i, s in enumerate(segs))
    segs[1].control_points[1] += (0.5, -2.0)  # the middle control point of one piece moved
    originals = [(s.control_points.copy(), s.weights.copy()) for s in segs]
    again = lisse.svg.parse_path(lisse.svg.write_path(path))
    check_within(again, originals, path.subpaths[0].start[None], 1e-12)


def test_a_translated_path_is_not_written_as_its_stale_commands():
    arc = ((5.0, -7.0), 1e-7, 60.0, -20.0, False, True, (-30.0, 44.0))
    path = lisse.svg.parse_path(arc_text(*arc))
    sp = path.subpaths[0]
    shift = np.array([1e3 / 3, -0.1])
    sp.start = sp.start + shift
    for s in sp.segments:
        s.control_points[:] += shift
    originals = [(s.control_points.copy(), s.weights.copy()) for s in sp.segments]
    again = lisse.svg.parse_path(lisse.svg.write_path(path))
    check_within(again, originals, sp.start[None], 1e-12)
    moved = (tuple(np.add(arc[0], shift)),) + arc[1:-1] + (tuple(np.add(arc[-1], shift)),)
    check_against_reference(again, moved, 1e-9)


def test_pieces_svg_cannot_express_are_refused_by_name():
    path = lisse.svg.parse_path("M0 0 A 10 1e-6 0 0 1 5 5 L 9 9")
    segs = path.subpaths[0].segments
    segs[-1].control_points[0] += (1.0, 0.0)  # a gap before the line
    with pytest.raises(ValueError, match=r"segment \d+ does not start where"):
        lisse.svg.write_path(path)
    path = lisse.svg.parse_path("M0 0 A 10 5 0 0 1 5 5")
    s = path.subpaths[0].segments[0]
    del s.svg_source
    s.weights[1] = 1.5  # a hyperbola: no elliptic arc
    with pytest.raises(ValueError, match="arc piece 0 has weight 1.5"):
        lisse.svg.write_path(path)
