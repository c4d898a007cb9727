"""Many files, many processes: `lisse subdivide|convert|limit IN... -o FOLDER --jobs N` (a bad file
reported by name, the others written, exit status 1), and the documented Python recipes on
concurrent.futures and Dask giving results identical to the serial run."""
from __future__ import annotations

import functools
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import lisse
from conftest import CORPUS, read_quiet
from lisse.cli import main

SHAPES = ["catmark_cube_creases1", "catmark_hole_test1", "catmark_pyramid_creases0",
          "catmark_torus_creases0", "catmark_edgeonly", "catmark_square_hedit0"]


@pytest.fixture
def folder(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    for name in SHAPES:
        (src / f"{name}.obj").write_bytes((CORPUS / f"{name}.obj").read_bytes())
    (src / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    return src


def _inputs(folder):
    return sorted(str(p) for p in folder.glob("*.obj"))


def test_subdivide_batch_reports_the_bad_file_and_writes_the_rest(folder, tmp_path, capsys):
    out = tmp_path / "out"
    status = main(["subdivide", *_inputs(folder), "-o", str(out) + "/", "--levels", "2",
                   "--jobs", "2"])
    captured = capsys.readouterr()
    assert status == 1
    assert "broken.obj" in captured.err and "1 of 7 files failed" in captured.err
    assert not (out / "broken.obj").exists()
    for name in SHAPES:
        got = lisse.read(str(out / f"{name}.obj"))
        expected = lisse.subdivide(read_quiet(CORPUS / f"{name}.obj"), levels=2)
        np.testing.assert_array_equal(got.face_vertices, expected.face_vertices)
        np.testing.assert_allclose(got.points, expected.points, rtol=0, atol=1e-12)
        assert f"{name}.obj" in captured.out


def test_batches_on_one_and_on_two_processes_write_the_same_files(folder, tmp_path):
    inputs = [i for i in _inputs(folder) if "broken" not in i]
    for jobs in ("1", "2"):
        assert main(["limit", *inputs, "-o", str(tmp_path / f"limit{jobs}"), "--rate", "3",
                     "--jobs", jobs]) == 0
        assert main(["convert", *inputs, "-o", str(tmp_path / f"usd{jobs}"), "--to", ".usda",
                     "--jobs", jobs]) == 0
    for name in SHAPES:
        assert (tmp_path / "limit1" / f"{name}.obj").read_bytes() == \
            (tmp_path / "limit2" / f"{name}.obj").read_bytes()
        a = lisse.read(str(tmp_path / "usd1" / f"{name}.usda"))
        b = lisse.read(str(tmp_path / "usd2" / f"{name}.usda"))
        np.testing.assert_array_equal(a.points, b.points)
        np.testing.assert_array_equal(a.face_vertices, read_quiet(CORPUS / f"{name}.obj").face_vertices)


def test_batch_errors(folder, tmp_path, capsys):
    inputs = _inputs(folder)
    assert main(["subdivide", *inputs, "-o", str(tmp_path / "o"), "--jobs", "0"]) == 1
    assert "--jobs" in capsys.readouterr().err
    # the classic two-argument convert still works, and a single file is not a batch
    good = [i for i in inputs if "broken" not in i]
    with pytest.warns(UserWarning):  # OFF cannot keep the creases: said, as ever
        assert main(["convert", good[0], str(tmp_path / "one.off")]) == 0
    assert (tmp_path / "one.off").exists()
    assert main(["convert", *inputs[:3]]) == 1
    assert "-o FOLDER" in capsys.readouterr().err


# ---- the recipes (README: "Batches"), each compared with the serial loop -----------------------

refine = functools.partial(lisse.subdivide, levels=2)


def _serial(paths):
    return [refine(read_quiet(p)) for p in paths]


def _assert_same(results, expected):
    assert len(results) == len(expected)
    for a, b in zip(results, expected):
        np.testing.assert_array_equal(a.points, b.points)
        np.testing.assert_array_equal(a.face_vertices, b.face_vertices)
        np.testing.assert_array_equal(a.edges, b.edges)
        np.testing.assert_array_equal(a.edge_sharpness, b.edge_sharpness)


def _paths():
    return [str(CORPUS / f"{name}.obj") for name in SHAPES]


def test_process_pool_recipe_equals_serial():
    paths = _paths()
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        meshes = list(pool.map(lisse.read, paths))        # meshes come back pickled
        refined = list(pool.map(refine, meshes))          # and go out pickled
    _assert_same(refined, _serial(paths))


def test_dask_bag_recipe_equals_serial():
    import dask.bag as db
    paths = _paths()
    refined = db.from_sequence(paths, npartitions=3).map(lisse.read).map(refine) \
        .compute(scheduler="processes", num_workers=2)
    _assert_same(refined, _serial(paths))


def test_dask_distributed_recipe_equals_serial():
    import dask.distributed as distributed
    paths = _paths()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        futures = client.map(refine, client.map(lisse.read, paths))
        refined = client.gather(futures)
    _assert_same(refined, _serial(paths))


def test_the_console_script_batch_forks_and_reports(folder, tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    lisse_cmd = Path(sys.executable).with_name("lisse")
    out = tmp_path / "cli"
    r = subprocess.run([str(lisse_cmd), "subdivide", *_inputs(folder), "-o", str(out),
                        "--jobs", "2"], capture_output=True, text=True)
    assert r.returncode == 1
    assert "broken.obj" in r.stderr and "1 of 7 files failed" in r.stderr
    for name in SHAPES:
        got = lisse.read(str(out / f"{name}.obj"))
        expected = lisse.subdivide(read_quiet(CORPUS / f"{name}.obj"), levels=1)
        np.testing.assert_allclose(got.points, expected.points, rtol=0, atol=1e-12)
