"""Rigour of the interval and affine evaluators: every enclosure must contain mpmath.iv's
enclosure (60 digits) of the same expression over the same box, and sampled point values; the
same evaluator without outward rounding must fail (mutation test)."""
import re

import numpy as np
import pytest

import mpmath  # noqa: E402  (a test dependency)
from mpmath import iv, mpf  # noqa: E402

from lisse import implicit as I  # noqa: E402

mpmath.mp.prec = 400  # exact comparisons and sums of doubles in the hand-picked checks

EXPRESSIONS = [
    "x^2 + y^2 - 1",
    "x^4 - 2*x^2 + y^2",
    "(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.1",
    "x*y - x/3 + 0.1*y",
    "x^3 - 3*x*y^2 + 0.7",
    "1/(1 + x^2 + y^2)",
    "(x - y)/(x^2 + 2)",
    "sin(x)*cos(y)",
    "sin(3*x + y) + cos(x*y)",
    "exp(x) - y^2",
    "exp(-x^2 - y^2) - 0.3",
    "log(1 + x^2 + y^2) - 0.2*x",
    "sqrt(x^2 + y^2) - 0.5",
    "sqrt(abs(x) + 1)*y",
    "min(x^2 + y^2 - 1, x - y)",
    "max(min(x, y), -min(x + 0.5, 1 - y))",
    "max(abs(x) - 0.3, abs(y) - 0.7)",
    "tan(x/4) + y",
    "x^5 - y^3 + 0.3*x*y",
    "pow(x^2 + 1, 0.5) - y*pi/e",
]
N_BOXES = 10_000


class _dps60:
    def __enter__(self):
        self.old = iv.dps
        iv.dps = 60

    def __exit__(self, *a):
        iv.dps = self.old


def _iv_min(a, b):
    return iv.mpf([min(a.a, b.a), min(a.b, b.b)])


def _iv_max(a, b):
    return iv.mpf([max(a.a, b.a), max(a.b, b.b)])


def _iv_abs(a):
    if a.a >= 0:
        return a
    if a.b <= 0:
        return -a
    return iv.mpf([0, max(-a.a, a.b)])


def _iv_tan(a):
    # mpmath's iv.tan is not tight; tan is increasing on one branch (|a| < pi/2 here), so the
    # hull of tight endpoint enclosures is the tight range.
    assert -1.5 < a.a and a.b < 1.5
    return iv.mpf([iv.tan(iv.mpf(a.a)).a, iv.tan(iv.mpf(a.b)).b])


def reference(expr):
    """The expression as an mpmath.iv function: decimal literals become exact-decimal
    intervals, ^ becomes **."""
    py = re.sub(r"(?<![A-Za-z_])(\d+\.?\d*(?:[eE][-+]?\d+)?)", r"M('\1')", expr).replace("^", "**")
    env = {"M": iv.mpf, "sin": iv.sin, "cos": iv.cos, "tan": _iv_tan, "exp": iv.exp,
           "log": iv.log, "sqrt": iv.sqrt, "abs": _iv_abs, "min": _iv_min, "max": _iv_max,
           "pow": lambda a, b: iv.exp(b * iv.log(a)), "pi": iv.pi, "e": iv.e}
    code = compile(py, expr, "eval")
    return lambda x, y: eval(code, dict(env, x=x, y=y))


@pytest.fixture(scope="module")
def boxes():
    rng = np.random.default_rng(20240617)
    c = rng.uniform(-2, 2, (N_BOXES, 2))
    w = 10.0 ** rng.uniform(-7, 0.3, (N_BOXES, 2))
    w[: N_BOXES // 10] = 0.0  # point boxes: exactly where unrounded arithmetic is wrong
    return c - w / 2, c + w / 2


def _check(expr, lo, hi, rounded=True):
    f = I.Function(expr, "xy")
    ours_lo, ours_hi = f.interval(lo, hi, rounded=rounded)
    ref = reference(expr)
    bad = 0
    with _dps60():
        for k in range(len(lo)):
            R = ref(iv.mpf([lo[k, 0], hi[k, 0]]), iv.mpf([lo[k, 1], hi[k, 1]]))
            if not (mpf(ours_lo[k]) <= R.a and mpf(ours_hi[k]) >= R.b):
                bad += 1
    return bad, f, ours_lo, ours_hi


@pytest.mark.parametrize("expr", EXPRESSIONS)
def test_interval_contains_mpmath_enclosure(expr, boxes):
    lo, hi = boxes
    bad, f, a, b = _check(expr, lo, hi)
    assert bad == 0, f"{bad} of {len(lo)} enclosures of {expr} miss mpmath's"
    # a few hundred sampled points per box (on a subset of boxes: 300 x 200)
    rng = np.random.default_rng(1)
    for k in rng.choice(len(lo), 300, replace=False):
        p = lo[k] + rng.random((200, 2)) * (hi[k] - lo[k])
        v = f(p)
        assert (v >= a[k]).all() and (v <= b[k]).all(), (expr, lo[k], hi[k])


def test_mutation_unrounded_evaluator_fails_the_suite(boxes):
    """The same evaluator with rounding switched off must be caught by the same checks."""
    lo, hi = boxes
    failures = 0
    for expr in EXPRESSIONS[:6]:
        bad, *_ = _check(expr, lo[:2000], hi[:2000], rounded=False)
        failures += bad
    assert failures > 0
    # and the hand-picked cases from the anchors
    f = I.Function("x + y", "xy")
    p = np.array([[0.1, 0.2]])
    l, h = f.interval(p, p, rounded=False)
    assert l[0] == h[0]  # degenerate: cannot contain 0.1 + 0.2 exactly...
    l, h = f.interval(p, p)
    assert mpf(l[0]) < mpf(0.1) + mpf(0.2) < mpf(h[0])  # ...the rounded one does


def test_hand_picked_cases():
    one = np.array([[0.0, 0.0]])
    third = I.Function("1/3 + 0*x", "xy").interval(one, one)
    assert third[0][0] < third[1][0]
    with _dps60():
        assert mpf(third[0][0]) <= iv.mpf(1) / 3 <= mpf(third[1][0])
    sq = I.Function("x^2", "xy").interval(np.array([[-1.0, 0]]), np.array([[2.0, 0]]))
    assert sq[0][0] == 0.0 and sq[1][0] >= 4.0 and sq[1][0] < 4.0000001
    xx = I.Function("x - x + 0*y", "xy")
    box = (np.array([[0.0, 0]]), np.array([[1.0, 0]]))
    l, h = xx.interval(*box)
    assert l[0] <= -1 and h[0] >= 1  # IA dependency
    la, ha = xx.affine(*box)
    assert -1e-12 < la[0] <= 0 <= ha[0] < 1e-12  # AA cancels it
    l, h, fl = I.Function("sqrt(x) + 0*y", "xy").interval(np.array([[-1.0, 0]]),
                                                          np.array([[4.0, 0]]), flags=True)
    assert l[0] == 0 and 2 <= h[0] < 2.0000001 and fl[0] == 1
    l, h = I.Function("sin(x) + 0*y", "xy").interval(np.array([[0.0, 0]]),
                                                     np.array([[2 * np.pi, 0]]))
    assert l[0] == -1 and h[0] == 1
    l, h = I.Function("exp(x) + 0*y", "xy").interval(np.array([[1.0, 0]]), np.array([[800.0, 0]]))
    assert h[0] == np.inf and l[0] <= np.e
    l, h, fl = I.Function("1/x + y", "xy").interval(np.array([[-1.0, 0]]), np.array([[1.0, 0]]),
                                                    flags=True)
    assert l[0] == -np.inf and h[0] == np.inf and fl[0] == 1
    l, h = I.Function("0.1 + 0*x", "xy").interval(one, one)
    assert l[0] < h[0] and mpf(l[0]) < mpf("0.1") < mpf(h[0])


AFFINE = EXPRESSIONS[:5] + ["(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", "y^2*(y^2 - 0.64) - x^2*(x^2 - 1)"]


@pytest.mark.parametrize("expr", AFFINE)
def test_affine_contains_exact_values(expr, boxes):
    """Affine forms may be tighter than naive intervals (mpmath.iv has the dependency problem),
    so the reference is the exact value (60 digits) at the corners, the centre and random
    points of each box."""
    lo, hi = boxes[0][::10], boxes[1][::10]
    f = I.Function(expr, "xy")
    a, b = f.affine(lo, hi)
    ref = reference(expr)
    rng = np.random.default_rng(2)
    with _dps60():
        for k in range(len(lo)):
            pts = [(lo[k, 0], lo[k, 1]), (hi[k, 0], lo[k, 1]), (lo[k, 0], hi[k, 1]),
                   (hi[k, 0], hi[k, 1])]
            pts += [tuple(lo[k] + rng.random(2) * (hi[k] - lo[k])) for _ in range(3)]
            for px, py in pts:
                R = ref(iv.mpf(px), iv.mpf(py))
                assert mpf(a[k]) <= R.a and mpf(b[k]) >= R.b, (expr, lo[k], hi[k], px, py)


def test_affine_tighter_than_intervals_on_cassini():
    f = I.Function("(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", "xy")
    rng = np.random.default_rng(3)
    c = rng.uniform(-1.5, 1.5, (500, 2))
    lo, hi = c - 0.05, c + 0.05
    ia = np.subtract(*f.interval(lo, hi)[::-1])
    aa = np.subtract(*f.affine(lo, hi)[::-1])
    assert np.median(aa / ia) < 0.8


def test_gradient_against_closed_form():
    f = I.Function("x^3*y - sin(x*y) + exp(y)/(1 + x^2)", "xy")
    rng = np.random.default_rng(5)
    p = rng.uniform(-1, 1, (100, 2))
    x, y = p[:, 0], p[:, 1]
    gx = 3 * x**2 * y - y * np.cos(x * y) - np.exp(y) * 2 * x / (1 + x**2) ** 2
    gy = x**3 - x * np.cos(x * y) + np.exp(y) / (1 + x**2)
    np.testing.assert_allclose(f.gradient(p), np.column_stack([gx, gy]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f(p), x**3 * y - np.sin(x * y) + np.exp(y) / (1 + x**2), rtol=1e-14)


def test_tape_shortening_inside_a_box():
    f = I.Function("min(x^2 + y^2 - 1, (x - 5)^2 + y^2 - 1)", "xy")
    lo, hi = np.array([[-1.0, -1.0]]), np.array([[1.0, 1.0]])
    g = f.shorten(lo, hi)
    assert g.tape_length < f.tape_length
    p = np.random.default_rng(0).uniform(-1, 1, (1000, 2))
    np.testing.assert_array_equal(f(p), g(p))


def test_operators_build_the_same_tape():
    x, y = I.variables("xy")
    f = x**4 - 2 * x**2 + y**2
    g = I.Function("x^4 - 2*x^2 + y^2", "xy")
    p = np.random.default_rng(1).uniform(-2, 2, (50, 2))
    np.testing.assert_array_equal(f(p), g(p))
    assert f.tape_length == g.tape_length


# ---- boundaries: negative bases with integer exponents, zero, overflow beside zero ------------

def _pow_values(x0, x1, y0, y1):
    """mpmath's exact x^y at the points of the box where pow is defined with a real value and
    the extremes sit: the corners, x = 0 and x = +-1, y at every integer of [y0, y1] (the only
    exponents a negative base has) and at the ends. x^n for integer n is exact in mpmath."""
    xs = {x0, x1} | {x for x in (-1.0, 0.0, 1.0) if x0 <= x <= x1}
    ys = {y0, y1} | set(range(int(np.ceil(y0)), int(np.floor(y1)) + 1))
    out = []
    for x in xs:
        for y in ys:
            if x < 0 and y != int(y):
                continue  # not a real number
            if x == 0 and y <= 0:
                continue  # pole / 0^0 handled by the flag
            out.append((x, y, mpf(x) ** (int(y) if y == int(y) else mpf(y))))
    return out


POW_BOXES = [(-2, 2, -2, 2), (-3, -1, 2, 3), (-2, -0.5, -3, -1), (-1.5, 0.5, 0.5, 3.5),
             (-0.25, 0, 1, 4), (-4, 4, 3, 3), (-2, -2, -2, 2), (0, 2, -1, 1), (-8, -0.125, -2, 5)]


@pytest.mark.parametrize("box", POW_BOXES, ids=[str(b) for b in POW_BOXES])
def test_pow_encloses_negative_bases_with_integer_exponents(box):
    """x^y with y a variable: pow gives +-|x|^n at negative x and integer n; the enclosure must
    hold those values (mpmath, exact) and every finite value of the point evaluator."""
    x0, x1, y0, y1 = box
    f = I.Function("x^y", "xy")
    lo, hi, fl = f.interval([[x0, y0]], [[x1, y1]], flags=True)
    if x0 < 0:
        assert fl[0] == 1  # undefined at the box's non-integer exponents of negative bases
    for x, y, v in _pow_values(x0, x1, y0, y1):
        assert mpf(lo[0]) <= v <= mpf(hi[0]), (box, x, y, v, lo[0], hi[0])
    rng = np.random.default_rng(7)
    p = np.column_stack([rng.uniform(x0, x1, 4000),
                         np.round(rng.uniform(y0, y1, 4000))])  # integer exponents
    p[:, 1] = np.clip(p[:, 1], y0, y1)
    v = f(p)
    ok = np.isfinite(v)
    assert ((v[ok] >= lo[0]) & (v[ok] <= hi[0])).all()
    # the affine evaluator takes pow through the same interval rule
    alo, ahi = f.affine([[x0, y0]], [[x1, y1]])
    for x, y, val in _pow_values(x0, x1, y0, y1):
        assert mpf(alo[0]) <= val <= mpf(ahi[0])


def test_zero_times_overflow_is_not_claimed_defined():
    """0*exp(x) is NaN in doubles once exp overflows (x > 709.78): the box that holds such
    points is flagged, and the bounds still hold the exact value 0 (mpmath)."""
    f = I.Function("0*exp(x) + y", "xy")
    for x0, x1 in [(700.0, 720.0), (709.0, 709.5), (-1.0, 1000.0)]:
        lo, hi, fl = f.interval([[x0, 0.0]], [[x1, 0.0]], flags=True)
        with _dps60():
            exact = (iv.mpf(0) * iv.exp(iv.mpf([x0, x1]))).b
        assert mpf(lo[0]) <= exact <= mpf(hi[0])
        overflows = x1 > 709.78
        assert fl[0] == (1 if overflows else 0), (x0, x1)
        assert np.isnan(f([[x1, 0.0]])[0]) == overflows


@pytest.mark.parametrize("expr", ["min(x, y, log(x), 0)", "max(y, sqrt(x))", "min(sqrt(-x), y)",
                                  "max(log(x), sqrt(1 - y))"])
def test_min_and_max_of_an_undefined_operand_are_undefined(expr):
    """Where an operand of min / max is undefined (log or sqrt of a negative),
    the point value is NaN, not the other operand's: the enclosure covers the points where
    every operand is defined, and min(-2, log(x)) = -2 at x < 0 fell outside it (a fuzz
    finding: f(-0.001, -2) = -2, enclosure of [-1e-3, 1e-3] x [-2, 2] below -6.9)."""
    f = I.Function(expr, "xy")
    rng = np.random.default_rng(11)
    for x0, x1, y0, y1 in [(-1e-3, 1e-3, -2, 2), (-2, 2, -2, 2), (-1, 3, -0.5, 1.5)]:
        lo, hi = f.interval([[x0, y0]], [[x1, y1]])
        p = np.column_stack([rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000)])
        p[0] = [x0, y0]
        v = f(p)
        ok = np.isfinite(v)
        assert ((v[ok] >= lo[0]) & (v[ok] <= hi[0])).all(), (expr, lo, hi)
    undefined = [-0.5, 0.5] if "(x)" in expr else [0.5, 0.5]  # log / sqrt of -0.5
    assert np.isnan(f([undefined]))[0]
