"""Five defects of the last hostile-input review, each failing here before its fix: Ctrl-C
stopped a lisse call in a program that ignores SIGINT; pxr's UnicodeDecodeError leaked onto
stderr beside lisse's own error; point_in_polygon read any even-sized array as points; the curve
schemes ignored a degree (ratio, tension) they do not take; the limit normals of a cage near
1e308 were recovered only in Python (the kernels had none)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lisse
from lisse import _lisse, implicit, schemes

try:
    import pxr  # noqa: F401
    HAVE_USD = True
except ImportError:
    HAVE_USD = False
needs_usd = pytest.mark.skipif(not HAVE_USD, reason="usd-core (pxr) is not installed")


# ---- 1. SIGINT ignored stays ignored -----------------------------------------------------------

# The child sends itself SIGINT from inside a long call (its first progress report before the
# end: the call is surely running, with lisse's scope in place), first with SIGINT ignored,
# then, to show the signal does reach such a call, with Python's default handler.
_IGNORED = textwrap.dedent(r"""
    import json, os, signal, time
    import numpy as np
    import lisse
    surface = lisse.SubdivisionSurface(lisse.shapes.torus(32, 32))
    expected = surface.tessellate(64)[1]
    def run():
        sent = []
        def report(done, total):
            if done < total and not sent:
                sent.append(done)
                os.kill(os.getpid(), signal.SIGINT)
        try:
            normals = surface.tessellate(64, progress=report)[1]
            time.sleep(0.2)                     # (a late Ctrl-C would be raised by now)
            return {"sent": bool(sent), "same": bool(np.array_equal(normals, expected))}
        except KeyboardInterrupt:
            return {"sent": bool(sent), "interrupted": True}
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    ignored = run()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    print(json.dumps({"ignored": ignored, "default": run()}))
""")


def test_ctrl_c_is_ignored_by_a_program_that_ignores_it():
    out = subprocess.run([sys.executable, "-c", _IGNORED], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    # SIG_IGN: the call ran to its end with the answer of an undisturbed call
    assert r["ignored"] == {"sent": True, "same": True}, r
    # the same signal at the same point with a handler: KeyboardInterrupt (the test can fail)
    assert r["default"] == {"sent": True, "interrupted": True}, r


# ---- 2. pxr's own UnicodeDecodeError kept off stderr -------------------------------------------

_CUBE = ('    int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]\n'
         '    int[] faceVertexIndices = [0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, '
         '1, 3, 7, 5]\n'
         '    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1), (1, 0, 1), '
         '(0, 1, 1), (1, 1, 1)]\n')


@needs_usd
@pytest.mark.parametrize("line, name", [
    ('token interpolateBoundary = "\\xff"', "interpolateBoundary"),
    ('uniform token orientation = "a\\xfeb"', "orientation"),
    ('uniform token subdivisionScheme = "\\xc3"', "subdivisionScheme"),
])
def test_usd_text_that_is_not_utf8_is_one_error_and_nothing_on_stderr(tmp_path, capfd, line, name):
    path = tmp_path / "bad.usda"
    # (the usda escape \xff makes the token's byte 0xff, which is not UTF-8)
    path.write_text(f'#usda 1.0\n\ndef Mesh "mesh" {{\n{_CUBE}    {line}\n}}\n')
    capfd.readouterr()
    with pytest.raises(ValueError) as e:
        lisse.read(str(path))
    out, err = capfd.readouterr()
    assert err == "" and out == ""
    message = str(e.value)
    assert message.startswith(f"{path}:/mesh: {name}: its value cannot be read"), message
    assert "not UTF-8" in message and "UnicodeDecodeError" in message, message
    with pytest.raises(ValueError, match=name):
        list(lisse.usd.meshes(str(path)))
    assert capfd.readouterr() == ("", "")


# ---- 3. point_in_polygon takes (2,) or (m, 2) points only --------------------------------------

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


@pytest.mark.parametrize("shape", [(3, 4), (8,), (4,), (2, 2, 2), (4, 1), (1, 4), (2, 3)])
def test_point_in_polygon_refuses_points_of_any_other_shape(shape):
    # (3, 4) was read as 6 points, (8,) as 4, without a word
    pts = np.full(shape, 0.5)
    with pytest.raises(ValueError, match=rf"^points: expected shape \(m, 2\) or \(2,\), got "
                                         rf"{__import__('re').escape(str(shape))}$"):
        implicit.point_in_polygon(SQUARE, pts)


@pytest.mark.parametrize("shape", [(8,), (4, 3), (2, 4, 2), (2, 2)])
def test_point_in_polygon_refuses_a_polygon_of_another_shape(shape):
    with pytest.raises(ValueError, match=rf"^polygon: expected \(n >= 3, 2\), got shape "
                                         rf"{__import__('re').escape(str(shape))}$"):
        implicit.point_in_polygon(np.zeros(shape), [[0.5, 0.5]])


def test_point_in_polygon_takes_one_point_or_rows_of_points():
    # the unit square: inside iff 0 < x < 1 and 0 < y < 1 (closed form, off the boundary)
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.5, 1.5, size=(200, 2))
    pts = pts[np.abs(pts - np.round(pts)).min(axis=1) > 1e-6]
    inside = ((pts > 0) & (pts < 1)).all(axis=1)
    np.testing.assert_array_equal(implicit.point_in_polygon(SQUARE, pts), inside)
    for p, want in zip(pts[:10], inside[:10]):
        got = implicit.point_in_polygon(SQUARE, p)           # (2,): one point
        assert got.shape == (1,) and bool(got[0]) == want
    assert implicit.point_in_polygon(SQUARE, np.zeros((0, 2))).shape == (0,)
