"""The `lisse` command: info, convert, subdivide, demo, and its errors."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lisse
from lisse.cli import main
from conftest import CORPUS


def test_info_reports_counts_and_sharpness(capsys):
    assert main(["info", str(CORPUS / "catmark_torus_creases0.obj")]) == 0
    out = capsys.readouterr().out
    m = lisse.read(str(CORPUS / "catmark_torus_creases0.obj"))
    assert f"vertices        {m.n_vertices}" in out
    assert f"faces           {m.n_faces}" in out
    assert "genus           1" in out
    assert f"creases         {int((np.asarray(m.edge_sharpness) > 0).sum())} edges" in out


def test_info_reports_non_manifold_parts(capsys):
    path = CORPUS / "catmark_nonman_edges.obj"
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    m = lisse.read(str(path))
    edges, verts = m.non_manifold_edges(), m.non_manifold_vertices()
    assert len(edges) > 0 and len(verts) > 0
    assert "manifold        False" in out
    assert f"non-manifold    {len(edges)} edges  ({', '.join(str(e) for e in edges[:8])}" in out
    assert f"{len(verts)} vertices  ({', '.join(str(v) for v in verts[:8])}" in out
    assert "genus           undefined (" in out  # the half-edge error is quoted
    main(["info", str(CORPUS / "catmark_cube.obj")])
    assert "non-manifold    0 edges, 0 vertices" in capsys.readouterr().out


def test_convert_between_formats(tmp_path):
    src = CORPUS / "catmark_pawn.obj"
    for name in ("pawn.ply", "pawn.off", "pawn.obj"):
        if name.endswith(".obj"):
            assert main(["convert", str(src), str(tmp_path / name)]) == 0
        else:  # the pawn's creases cannot go into PLY/OFF: said, not silently dropped
            with pytest.warns(UserWarning, match="cannot store creases"):
                assert main(["convert", str(src), str(tmp_path / name)]) == 0
        back = lisse.read(str(tmp_path / name))
        np.testing.assert_array_equal(back.face_vertices, lisse.read(str(src)).face_vertices)
    with pytest.warns(UserWarning):
        assert main(["convert", str(src), str(tmp_path / "b.ply"), "--binary"]) == 0
    assert (tmp_path / "b.ply").read_bytes()[:60].find(b"binary_little_endian") > 0


def test_errors_exit_1_with_a_message(tmp_path, capsys):
    assert main(["info", str(tmp_path / "missing.obj")]) == 1
    assert "cannot open" in capsys.readouterr().err
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    assert main(["convert", str(bad), str(tmp_path / "out.obj")]) == 1
    assert "bad.obj:2" in capsys.readouterr().err
    assert not (tmp_path / "out.obj").exists()


def test_demo_writes_the_gallery(tmp_path):
    out = tmp_path / "gallery"
    assert main(["demo", "-o", str(out)]) == 0
    index = (out / "index.html").read_text()
    pngs = sorted(out.glob("*.png"))
    assert len(pngs) >= 4
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert f'src="{png.name}"' in index


def test_console_script_is_installed():
    exe = Path(sys.executable).with_name("lisse")
    res = subprocess.run([str(exe), "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and "subdivide" in res.stdout
