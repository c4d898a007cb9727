"""Shared fixtures: the OpenSubdiv regression corpus and small meshes."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lisse
from lisse import shapes


def corpus_dir() -> Path:
    env = os.environ.get("LISSE_CORPUS")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[1] / "data" / "opensubdiv"


CORPUS = corpus_dir()
CORPUS_FILES = sorted(CORPUS.glob("*.obj"))
# Shapes a half-edge mesh cannot hold: edges in more than two faces, or faces repeating a vertex.
NOT_HALF_EDGE = {"catmark_fan", "catmark_nonman_edges", "catmark_nonman_edge100",
                 "catmark_nonman_quadpole8", "catmark_nonman_quadpole64",
                 "catmark_nonman_quadpole360", "catmark_val2_nonman", "loop_nonman_edges",
                 "loop_nonman_edge100", "loop_val2_interior"}


def pytest_configure(config):
    if len(CORPUS_FILES) != 122:
        raise pytest.UsageError(f"expected the 122 OpenSubdiv shapes in {CORPUS} "
                                f"(set LISSE_CORPUS), found {len(CORPUS_FILES)}")


# LISSE_TEST_RSS=1: each test's peak resident memory (this process; Linux), the largest
# printed at the end. The kernel's high-water mark is reset before each test
# (/proc/self/clear_refs), so a test's peak is its own, not the largest so far.
_RSS = {}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    watch = os.environ.get("LISSE_TEST_RSS") and Path("/proc/self/clear_refs").exists()
    if watch:
        Path("/proc/self/clear_refs").write_text("5")
    yield
    if watch:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                _RSS[item.nodeid] = int(line.split()[1]) / 1024  # MiB


def pytest_terminal_summary(terminalreporter):
    if _RSS:
        top = sorted(_RSS.items(), key=lambda kv: -kv[1])[:8]
        terminalreporter.write_line("peak resident memory per test (MiB), largest first:")
        for nodeid, mib in top:
            terminalreporter.write_line(f"  {mib:8.0f}  {nodeid}")


def read_quiet(path):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return lisse.read(str(path))


@pytest.fixture
def cube():
    return shapes.cube()


@pytest.fixture
def grid():
    return shapes.grid(3, 3)


def assert_same_mesh(a, b, exact=True):
    """Same points, faces, sharpness, corners, holes and tags."""
    np.testing.assert_array_equal(a.face_sizes, b.face_sizes)
    np.testing.assert_array_equal(a.face_vertices, b.face_vertices)
    if exact:
        np.testing.assert_array_equal(a.points, b.points)
    else:
        np.testing.assert_allclose(a.points, b.points, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.edge_sharpness, b.edge_sharpness)
    np.testing.assert_array_equal(a.vertex_sharpness, b.vertex_sharpness)
    np.testing.assert_array_equal(a.holes, b.holes)


def on_one_core_and_on_all(script: str, tmp_path, suffix: str = ".npy"):
    """Runs `script` (python -c; it saves its arrays to sys.argv[1]) pinned to one core, then
    free on all; returns the two loaded results, for thread-count independence tests."""
    runs = []
    for name, prefix in (("one", ["taskset", "-c", "0"]), ("all", [])):
        path = tmp_path / f"{name}{suffix}"
        subprocess.run(prefix + [sys.executable, "-c", script, str(path)], check=True)
        runs.append(np.load(path))
    return runs


class ProgressRecorder:
    """A progress= callable that records its reports; check() asserts they are monotone and
    end at done == total."""
    def __init__(self):
        self.calls = []

    def __call__(self, done, total):
        assert isinstance(done, int) and isinstance(total, int)
        self.calls.append((done, total))

    def check(self):
        assert self.calls, "no report at all"
        done = [d for d, _ in self.calls]
        assert done == sorted(done), self.calls          # monotone
        assert all(0 <= d <= t for d, t in self.calls), self.calls
        assert self.calls[-1][0] == self.calls[-1][1] > 0, self.calls  # ends at total
        return self.calls
