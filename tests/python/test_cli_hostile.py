"""The `lisse` command under hostile options and paths (issue 13; fuzz/cli_sweep.py sweeps them
all in watched processes): each case once gave a traceback, a hang, gigabytes, or a message
naming neither the option nor the file. Now: exit 1 and one line `lisse CMD: error: ...`, and
no output file left behind."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import lisse
from lisse.cli import main
from conftest import CORPUS

CUBE = str(CORPUS / "catmark_cube.obj")


def _error_line(capsys, command):
    err = capsys.readouterr().err
    lines = [l for l in err.splitlines() if l.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"lisse {command}: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
@pytest.mark.parametrize("ext", [".obj", ".ply", ".stl", ".off"])
def test_devices_behind_a_mesh_name_are_refused_before_reading(tmp_path, capsys, device, ext):
    # /dev/zero behind zero.obj: 550 MB then std::bad_alloc; /dev/urandom: a read that never
    # ended (the readers slurp the file); now refused by a stat before any byte is read
    link = tmp_path / ("dev" + ext)
    link.symlink_to(device)
    out = tmp_path / "out.obj"
    t0 = time.perf_counter()
    for argv, cmd in ((["info", str(link)], "info"), (["convert", str(link), str(out)], "convert"),
                      (["subdivide", str(link), "-o", str(out)], "subdivide"),
                      (["limit", str(link), "-o", str(out)], "limit")):
        assert main(argv) == 1
        line = _error_line(capsys, cmd)
        assert f"dev{ext}" in line and "character device, not a regular file" in line
    assert time.perf_counter() - t0 < 5
    assert not out.exists()
    with pytest.raises(OSError, match="not a regular file"):
        lisse.read(str(link))


def test_out_of_memory_names_the_file_and_what_to_do(tmp_path, capsys, monkeypatch):
    # a MemoryError the memory limit did not foresee printed "error: std::bad_alloc"
    def refuse(*a, **k):
        raise MemoryError("std::bad_alloc")
    monkeypatch.setattr(lisse, "read", refuse)
    assert main(["info", CUBE]) == 1
    line = _error_line(capsys, "info")
    assert f"out of memory while working on {CUBE} (std::bad_alloc)" in line
    assert "LISSE_MEMORY_LIMIT" in line


def test_a_refused_request_keeps_lisse_words(tmp_path, capsys):
    assert main(["subdivide", CUBE, "-o", str(tmp_path / "r.obj"), "--levels", "40"]) == 1
    assert "levels" in _error_line(capsys, "subdivide")
    assert not (tmp_path / "r.obj").exists()


def test_ctrl_c_is_one_line_and_status_130(capsys, monkeypatch):
    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(lisse, "read", interrupted)
    assert main(["info", CUBE]) == 130
    assert capsys.readouterr().err.strip() == "lisse info: interrupted"


@pytest.mark.parametrize("value", ["-inf", "-nan", "-Infinity"])
def test_negative_looking_numbers_are_values_not_options(tmp_path, capsys, value):
    # argparse took "-inf" / "-1e308" for unknown options: "unrecognized arguments: -inf 2"
    out = tmp_path / "c.svg"
    assert main(["implicit", "x^2+y^2-1", "--box", "-2", "2", value, "2", "-o", str(out)]) == 1
    assert "box" in _error_line(capsys, "implicit")
    assert not out.exists()


def test_negative_exponents_reach_the_box(tmp_path, capsys):
    out = tmp_path / "c.svg"
    assert main(["implicit", "x^2+y^2-1", "--box", "-2", "2", "-1e308", "2", "-o", str(out)]) == 0
    assert "-> " in capsys.readouterr().out  # a value (was: "unrecognized arguments: -1e308 2")
    assert main(["implicit", "x^2+y^2-1", "--box", "-2e0", "2e0", "-2E0", "2", "-o", str(out)]) == 0
    assert "1 polylines (1 closed)" in capsys.readouterr().out
    assert out.read_text().count("<polyline") == 1


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "-1e308"])
def test_crease_angle_errors_name_the_option(tmp_path, capsys, value):
    # said "degrees: expected a finite number" (the Python argument's name, not the option's)
    assert main(["subdivide", CUBE, "-o", str(tmp_path / "r.obj"), "--crease-angle", value]) == 1
    assert _error_line(capsys, "subdivide").startswith("lisse subdivide: error: --crease-angle: ")
    assert not (tmp_path / "r.obj").exists()


def test_python_os_errors_read_as_one_lisse_line(tmp_path, capsys):
    # os.makedirs' "[Errno 17] File exists: '...'" becomes "<path>: file exists"
    afile = tmp_path / "afile"
    afile.write_text("not a folder\n")
    ico = tmp_path / "ico.obj"
    lisse.write(str(ico), lisse.shapes.icosahedron())
    assert main(["convert", CUBE, str(ico), "-o", str(afile)]) == 1
    assert _error_line(capsys, "convert") == f"lisse convert: error: {afile}: file exists"


def test_messages_are_one_line(tmp_path, capsys, monkeypatch):
    def multi(*a, **k):
        raise ValueError("first line\n\tsecond line")
    monkeypatch.setattr(lisse, "read", multi)
    assert main(["info", CUBE]) == 1
    assert _error_line(capsys, "info") == "lisse info: error: first line second line"


def test_non_utf8_paths_are_named(tmp_path):
    # a path that is not UTF-8 reaches the message intact (as surrogate escapes, printed with
    # backslashes) in a real process, where argv is bytes
    bad = os.fsencode(str(tmp_path)) + b"/\xff-missing.obj"
    exe = Path(sys.executable).with_name("lisse")
    res = subprocess.run([str(exe), "info", bad], capture_output=True)
    assert res.returncode == 1
    err = res.stderr.decode("utf-8", "backslashreplace")
    assert err.startswith("lisse info: error: ") and "-missing.obj" in err and "Traceback" not in err


@pytest.mark.parametrize("name", ["c.svg", "c.obj"])
def test_implicit_curve_files_are_written_whole_or_not_at_all(tmp_path, capsys, monkeypatch, name):
    # the curve writers used open(path, "w"): a full disk left a partial file, and the error
    # ("[Errno 28] No space left on device") named no file
    out = tmp_path / name
    argv = ["implicit", "x^2+y^2-1", "--box", "-2", "2", "-2", "2", "-o", str(out)]

    def full(*a, **k):
        raise OSError(28, "No space left on device")
    with monkeypatch.context() as m:
        m.setattr(os, "replace", full)
        assert main(argv) == 1
    line = _error_line(capsys, "implicit")
    assert line == f"lisse implicit: error: cannot write '{out}': No space left on device"
    assert list(tmp_path.iterdir()) == []  # neither the target nor a temporary file
    assert main(argv) == 0
    assert out.stat().st_mode & 0o777 == 0o666 & ~_umask()
    assert list(tmp_path.iterdir()) == [out]


def _umask():
    u = os.umask(0)
    os.umask(u)
    return u


def test_implicit_output_folders_are_named(tmp_path, capsys):
    (tmp_path / "d.svg").mkdir()
    for target, why in ((tmp_path / "d.svg", "Is a directory"),
                        (tmp_path / "no" / "c.svg", "No such file")):
        assert main(["implicit", "x^2+y^2-1", "--box", "-2", "2", "-2", "2", "-o", str(target)]) == 1
        line = _error_line(capsys, "implicit")
        assert f"cannot open '{target}' for writing: {why}" in line


@pytest.mark.parametrize("to", [".xyz", "/", "../x", "a/b.obj", "\udcff"])
def test_batch_extensions_are_checked_before_the_folder_is_made(tmp_path, capsys, to):
    # every file failed ("unknown mesh file extension") and an empty output folder was left
    ico = tmp_path / "ico.obj"
    lisse.write(str(ico), lisse.shapes.icosahedron())
    assert main(["convert", CUBE, str(ico), "-o", str(tmp_path / "b"), "--to", to]) == 1
    assert "--to: unknown format" in _error_line(capsys, "convert")
    assert not (tmp_path / "b").exists()
    assert main(["convert", CUBE, str(ico), "-o", str(tmp_path / "b"), "--to", "off"]) == 0
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["catmark_cube.off", "ico.off"]


def test_batch_failures_read_like_single_file_ones(tmp_path, capsys):
    # "<file>: error: OSError: cannot open ..." carried the Python type; now lisse's line
    assert main(["convert", CUBE, str(tmp_path / "missing.obj"), "-o", str(tmp_path / "b")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [f"{tmp_path / 'missing.obj'}: error: cannot open '{tmp_path / 'missing.obj'}': "
                   f"No such file or directory", "1 of 2 files failed"]
