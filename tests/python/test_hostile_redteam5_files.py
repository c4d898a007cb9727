"""Red-team pass 5 over what takes files, bytes and paths (issue 13): what the earlier passes
(test_hostile*.py, test_cli_hostile.py, fuzz/hostile_files.py's battery) did not reach. Each test
failed before its fix: a hang, a silent wrong answer, or an error that named nothing."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lisse

try:
    import pxr  # noqa: F401
    HAVE_USD = True
except ImportError:
    HAVE_USD = False
needs_usd = pytest.mark.skipif(not HAVE_USD, reason="usd-core (pxr) is not installed")

CUBE = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
QUADS = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def _usda(extra="", points=None, counts="int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]",
          indices=None, head="", prim='def Mesh "mesh"'):
    idx = indices or "int[] faceVertexIndices = [" + ", ".join(str(i) for q in QUADS for i in q) + "]"
    pts = points or "point3f[] points = [" + ", ".join("(%g, %g, %g)" % p for p in CUBE) + "]"
    body = "\n".join("    " + line for line in [counts, idx, pts, *extra.splitlines()] if line)
    return f"#usda 1.0\n{head}\n{prim} {{\n{body}\n}}\n"


def _write(tmp_path, text, name="m.usda"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# ---- USD: attributes of the wrong type were converted without a word --------------------------

@needs_usd
@pytest.mark.parametrize("kwargs, name, got", [
    # 4.5 read as a quad, 0.7 as vertex 0, 0.9 as hole 0: silent wrong meshes before
    (dict(counts="float[] faceVertexCounts = [4.5, 4, 4, 4, 4, 4]"), "faceVertexCounts", "float[]"),
    (dict(indices="float[] faceVertexIndices = [0.7" + ", 1" * 23 + "]"), "faceVertexIndices",
     "float[]"),
    (dict(extra="float[] holeIndices = [0.9]"), "holeIndices", "float[]"),
    (dict(extra="float[] cornerIndices = [0.5]\nfloat[] cornerSharpnesses = [1]"), "cornerIndices",
     "float[]"),
    (dict(extra="int[] creaseIndices = [0, 1]\nfloat[] creaseLengths = [2.9]\n"
                "float[] creaseSharpnesses = [1]"), "creaseLengths", "float[]"),
    (dict(counts="int faceVertexCounts = 4"), "faceVertexCounts", "int"),
    (dict(counts="bool[] faceVertexCounts = [true]"), "faceVertexCounts", "bool[]"),
    # a flat float[] of 24 numbers was reshaped into the 8 points
    (dict(points="float[] points = [" + ", ".join("%g, %g, %g" % p for p in CUBE) + "]"), "points",
     "float[]"),
    # these raised numpy's words without the file ("cannot reshape array of size 16 ...")
    (dict(points="float2[] points = [" + ", ".join("(%g, %g)" % p[:2] for p in CUBE) + "]"),
     "points", "float2[]"),
    (dict(points='string[] points = ["a"]'), "points", "string[]"),
    (dict(extra='int[] creaseIndices = [0, 1]\nint[] creaseLengths = [2]\n'
                'string[] creaseSharpnesses = ["x"]'), "creaseSharpnesses", "string[]"),
])
def test_usd_attributes_of_the_wrong_type_are_refused_by_name(tmp_path, kwargs, name, got):
    path = _write(tmp_path, _usda(**kwargs))
    with pytest.raises(ValueError, match=rf"m\.usda:/mesh: {name}: expected .*, got {re.escape(got)}$"):
        lisse.read(path)


@needs_usd
def test_usd_scalar_st_is_named(tmp_path):
    # TypeError "len() of unsized object" before
    path = _write(tmp_path, _usda('float primvars:st = 1 (interpolation = "constant")'))
    with pytest.raises(ValueError, match=r"m\.usda:/mesh: primvars:st: expected numeric values, got float"):
        lisse.read(path)


@needs_usd
@pytest.mark.parametrize("extra, words", [
    # a token that is not UTF-8: pxr printed a UnicodeDecodeError and returned None, read as
    # "not authored": USD's default edgeAndCorner, silently
    ('token interpolateBoundary = "\\xff"', "interpolateBoundary: its value cannot be read"),
    # any orientation but leftHanded was rightHanded
    ('uniform token orientation = "sideways"', "orientation: unknown value 'sideways'"),
    ("int orientation = 1", "orientation: unknown value '1'"),
])
def test_usd_tokens_that_are_not_words_of_the_schema_are_refused(tmp_path, extra, words):
    path = _write(tmp_path, _usda(extra))
    with pytest.raises(ValueError, match=rf"m\.usda:/mesh: {words}"):
        lisse.read(path)


@needs_usd
def test_usd_attribute_authored_only_at_time_samples_says_to_pass_a_time(tmp_path):
    pts = ", ".join("(%g, %g, %g)" % p for p in CUBE)
    path = _write(tmp_path, _usda(points=f"point3f[] points.timeSamples = {{ 1: [{pts}], 5: [{pts}] }}"))
    # "faceVertexIndices[0] = 0 is outside the 0 points" before
    with pytest.raises(ValueError, match=r"points has no default value, only time samples "
                                         r"\(1 \.\. 5\); pass time="):
        lisse.read(path)
    m = lisse.usd.read(path, time=5)
    np.testing.assert_array_equal(np.asarray(m.points), np.array(CUBE, float))


@needs_usd
def test_usd_mesh_under_an_instance_is_found(tmp_path):
    # "the stage holds no UsdGeomMesh" before: Traverse() does not enter instances
    text = _usda(prim='class Xform "proto" {\n def Mesh "mesh"')
    text = text.rstrip() + "\n}\n" + 'def Xform "a" (instanceable = true\n inherits = </proto>) {\n}\n'
    path = _write(tmp_path, text)
    m = lisse.read(path)
    assert (m.n_vertices, m.n_faces) == (8, 6)
    assert [p for p, _ in lisse.usd.meshes(path)] == ["/a/mesh"]


@needs_usd
@pytest.mark.parametrize("arc", ["sublayer", "reference", "payload"])
def test_usd_layers_that_are_fifos_or_devices_are_refused_before_opening(tmp_path, arc):
    # a FIFO sublayer or reference: Usd.Stage.Open waited forever for a writer
    fifo = tmp_path / "pipe.usda"
    os.mkfifo(fifo)
    zero = tmp_path / "zero.usda"
    os.symlink("/dev/zero", zero)
    for target in (fifo, zero):
        head = f"(\n    subLayers = [@{target}@]\n)" if arc == "sublayer" else ""
        prim = 'def Mesh "mesh"' if arc == "sublayer" else \
            f'def Mesh "mesh" ({"references" if arc == "reference" else "payload"} = @{target}@)'
        path = _write(tmp_path, _usda(head=head, prim=prim))
        code = textwrap.dedent(f"""
            import lisse
            try:
                lisse.read({path!r})
            except OSError as exc:
                print("OSError:", exc)
        """)
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=60)
        assert f"OSError: {path}: layer {path} refers to @{target}@: cannot read '{target}'" \
               in run.stdout, (run.stdout, run.stderr[-500:])
        assert "a FIFO" in run.stdout or "a character device" in run.stdout


@needs_usd
def test_usd_stage_that_does_not_compose_is_refused(tmp_path):
    # a reference to a missing file was a warning on stderr, and the stage composed without it:
    # here the mesh's points come from it, so the "mesh" read was a cube with its points lost
    (tmp_path / "points.usda").write_text(
        '#usda 1.0\ndef Mesh "p" {\n    point3f[] points = [' +
        ", ".join("(%g, %g, %g)" % p for p in CUBE) + "]\n}\n")
    good = _write(tmp_path, _usda(points=" ", prim='def Mesh "mesh" (references = @./points.usda@</p>)'))
    assert lisse.read(good).n_vertices == 8
    bad = _write(tmp_path, _usda(points=" ", prim='def Mesh "mesh" (references = @./gone.usda@</p>)'),
                 name="bad.usda")
    with pytest.raises(OSError, match=r"bad\.usda: cannot compose the stage: Could not open asset "
                                      r"@\S*/gone\.usda@"):
        lisse.read(bad)


@needs_usd
def test_usd_directory_is_not_called_missing(tmp_path):
    folder = tmp_path / "scene.usda"
    folder.mkdir()
    with pytest.raises(IsADirectoryError, match="a directory, not a USD file"):
        lisse.usd.read(str(folder))
