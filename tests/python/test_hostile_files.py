"""Issue 13's acceptance battery on every reader: hostile files under 1 MB (huge and overflowing
header counts, negative and wrapping indices, truncated binaries, NaN / inf coordinates, deep
nesting, non-UTF-8 bytes, CRLF; fuzz/hostile_files.py makes them) through lisse.read,
`lisse info`, subdivide(levels=3), limit_points and tessellate(4), in a watched worker: no crash,
no step over 5 s, no allocation over 1 GB, lisse's own error naming the file, or the right mesh
(the clean twin's, for CRLF and relative indices; a refusal where an index would wrap)."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[2] / "fuzz"
sys.path.insert(0, str(FUZZ))
import hostile_battery  # noqa: E402
import hostile_files  # noqa: E402

try:
    import pxr  # noqa: F401
    HAVE_USD = True
except ImportError:
    HAVE_USD = False

FILES = hostile_files.files()


@pytest.fixture(scope="module")
def battery(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    hostile_files.write_all(folder)
    b = hostile_battery.Battery()
    clean = {}
    for name in FILES:
        if name.startswith("clean") and (HAVE_USD or not name.endswith(".usda")):
            out = b.run(folder / name)
            assert hostile_battery.judge(name, "any", out, {}) == [], (name, out)
            assert out["read"][0] == "ok", (name, out)
            clean[name] = out["summary"]
    yield folder, b, clean
    b.close()


def _cases():
    for name, (_, expect) in FILES.items():
        marks = []
        if name.endswith(".usda") and not HAVE_USD:
            marks.append(pytest.mark.skip(reason="usd-core (pxr) is not installed"))
        yield pytest.param(name, expect, marks=marks, id=name)


@pytest.mark.parametrize("name,expect", list(_cases()))
def test_hostile_file(battery, name, expect):
    folder, b, clean = battery
    out = b.run(folder / name)
    assert hostile_battery.judge(name, expect, out, clean) == [], out


def test_every_file_is_under_one_megabyte_and_every_reader_is_covered():
    sizes = {name: len(data) for name, (data, _) in FILES.items()}
    assert max(sizes.values()) < 1 << 20
    kinds = {name.split("_")[0] for name in FILES}
    assert {"obj", "off", "ply", "stl", "usd"} <= kinds
    assert any(e == "error" for _, e in FILES.values())
    assert any(e.startswith("same:") for _, e in FILES.values())


def test_the_battery_sees_a_wrong_answer(tmp_path):
    """The judge is not blind: an index that a reader narrowed to 32 bits would read as the
    clean cube, and `error` expects a refusal."""
    out = {"read": ["ok", "", 0.1], "summary": [8, 6, "x"], "rss_mb": 10, "info": ["ok", "", 0.1],
           "info_status": 0}
    assert hostile_battery.judge("obj_index_wraps_2_32.obj", "error", out, {})
    assert hostile_battery.judge("a.obj", "same:clean.obj", out, {"clean.obj": [8, 6, "y"]})
    assert hostile_battery.judge("a.obj", "any", {"fatal": "crash (exit -11)"}, {})
    slow = dict(out, subdivide=["ok", "", 6.0])
    assert hostile_battery.judge("a.obj", "any", slow, {})


def test_the_battery_reads_lines_that_arrive_together():
    """Two lines in one write (a fast file's "started" and its result) from a worker that goes
    on running are both read at once: a buffered readline() took both and the next select()
    waited out its timeout for the second, reporting a finished file as a hang. The end of the
    pipe reads as "", not as a timeout."""
    b = hostile_battery.Battery()
    b.proc = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; sys.stdout.write('a\\nb\\n'); sys.stdout.flush(); "
         "time.sleep(60)"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    b.pending = b""
    t0 = time.monotonic()
    assert (b._readline(20), b._readline(20)) == ("a\n", "b\n")
    assert time.monotonic() - t0 < 10
    b.proc.kill()
    assert b._readline(20) == ""
    b.proc.wait()
