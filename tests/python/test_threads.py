"""Results must not depend on the thread count: implicit meshing and curve evaluation, run on one
core and on all cores, give bit-identical arrays (subdivision and the other schemes have theirs
in test_subdiv.py and test_schemes.py)."""
import numpy as np

from conftest import on_one_core_and_on_all

SCRIPT = r"""
import sys, numpy as np, lisse
out = {}
m = lisse.implicit.surface("x^2 + y^2 + z^2 - 0.8", box=(-1, 1, -1, 1, -1, 1), resolution=96)
out["mc_points"], out["mc_faces"] = np.asarray(m.points), np.asarray(m.face_vertices)
m = lisse.implicit.surface("x^2 + y^2 + z^2 - 0.8", box=(-1, 1, -1, 1, -1, 1), method="interval",
                           resolution=96)
out["iv_points"] = np.asarray(m.points)
rng = np.random.default_rng(0)
c = lisse.curves.BSpline(rng.random((60, 3)), np.r_[[0.0] * 3, np.linspace(0, 1, 58), [1.0] * 3], 3)
out["bspline"] = c.evaluate(np.linspace(0, 1, 200_000))
np.savez(sys.argv[1], **out)
"""


def test_same_results_on_one_core_and_on_all(tmp_path):
    one, every = on_one_core_and_on_all(SCRIPT, tmp_path, ".npz")
    assert sorted(one.files) == sorted(every.files)
    for key in one.files:
        np.testing.assert_array_equal(one[key], every[key], err_msg=key)
