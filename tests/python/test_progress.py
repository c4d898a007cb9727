"""progress= on the long calls (issue 13): a callable sees monotone reports that end at done ==
total, True draws a tqdm bar, an exception raised by the callable stops the call, and any other
value is refused in lisse's words."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import shapes
from conftest import ProgressRecorder as Recorder


@pytest.fixture(scope="module")
def torus():
    return shapes.torus(24, 24)


def _calls(torus, tmp_path):
    """Every call that takes progress=, each with its recorder."""
    surface = lisse.SubdivisionSurface(torus)
    plan = lisse.SubdivisionPlan(torus, levels=3)
    path = tmp_path / "big.obj"
    lisse.write(str(path), lisse.subdivide(torus, levels=3))
    points = np.random.default_rng(1).normal(size=(2000, 3))
    return {
        "subdivide": lambda p: lisse.subdivide(torus, levels=3, progress=p),
        "subdivide-scheme": lambda p: lisse.subdivide(torus, "doo-sabin", levels=2, progress=p),
        "plan": lambda p: lisse.SubdivisionPlan(torus, levels=3, progress=p),
        "refine": lambda p: plan.refine(np.asarray(torus.points), progress=p),
        "refine-out": lambda p: plan.refine(np.asarray(torus.points),
                                            np.empty((plan.n_vertices, 3)), progress=p),
        "matrix": lambda p: plan.matrix(progress=p),
        "tessellate": lambda p: surface.tessellate(16, progress=p),
        "closest_point": lambda p: surface.closest_point(points, progress=p),
        "read": lambda p: lisse.read(str(path), progress=p),
    }


def test_callable_reports_are_monotone_and_end_at_total(torus, tmp_path):
    for name, call in _calls(torus, tmp_path).items():
        r = Recorder()
        call(r)
        r.check()


def test_results_do_not_change_with_progress(torus):
    plain = lisse.SubdivisionSurface(torus).tessellate(8)
    watched = lisse.SubdivisionSurface(torus).tessellate(8, progress=Recorder())
    np.testing.assert_array_equal(np.asarray(plain[0].points), np.asarray(watched[0].points))
    np.testing.assert_array_equal(plain[1], watched[1])


def test_long_calls_report_while_running():
    # a call of about a second reports several times before its end (at most every 0.1 s, on
    # the calling thread), counting the points evaluated. (tessellate(48) of this torus took a
    # second once; it now ends in 0.1-0.3 s, sometimes before a second report.)
    surface = lisse.SubdivisionSurface(shapes.torus(32, 32))
    queries = np.random.default_rng(0).uniform(-1.5, 1.5, (100_000, 3))
    r = Recorder()
    surface.closest_point(queries, progress=r)
    calls = r.check()
    assert len(calls) >= 2 and calls[0][0] < calls[-1][0], calls
    assert calls[-1][1] >= len(queries)


def test_tqdm_bar(torus, capsys):
    pytest.importorskip("tqdm")
    lisse.SubdivisionSurface(torus).tessellate(16, progress=True)
    err = capsys.readouterr().err
    assert "tessellate" in err, err


def test_callable_that_raises_stops_the_call():
    # (a call of about a second, as above: tessellate(64) sometimes ended before its first
    # report, which was then its last)
    surface = lisse.SubdivisionSurface(shapes.torus(32, 32))
    queries = np.random.default_rng(0).uniform(-1.5, 1.5, (100_000, 3))

    class Stop(Exception):
        pass

    seen = []

    def stop(done, total):
        seen.append((done, total))
        raise Stop

    with pytest.raises(Stop):
        surface.closest_point(queries, progress=stop)
    assert len(seen) == 1 and seen[0][0] < seen[0][1], seen  # stopped at the first report


def test_bad_progress_values_are_refused(torus):
    for bad in ("yes", 1.5, [1]):
        with pytest.raises(TypeError, match="progress: expected True, False, None or a callable"):
            lisse.subdivide(torus, progress=bad)
    lisse.subdivide(torus, progress=False)
    lisse.subdivide(torus, progress=None)
