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


# ---- OFF / PLY / STL: headers and counts that were read as something else -----------------------

def _off_text(header="OFF", nf=None, tail=""):
    faces = "".join(f"4 {' '.join(map(str, q))}\n" for q in QUADS)
    return (f"{header}\n8 {len(QUADS) if nf is None else nf} 0\n"
            + "".join(f"{x} {y} {z}\n" for x, y, z in CUBE) + faces + tail)


def _ply_head(fmt="ascii", nf=len(QUADS), extra=""):
    return (f"ply\nformat {fmt} 1.0\nelement vertex 8\nproperty double x\nproperty double y\n"
            f"property double z\n{extra}element face {nf}\nproperty list uchar int vertex_indices\n"
            "end_header\n").encode()


def _ply_ascii(nf=len(QUADS), extra_head="", body_head="", tail=""):
    return _ply_head(nf=nf, extra=extra_head) + (body_head + "".join(
        f"{x} {y} {z}\n" for x, y, z in CUBE) + "".join(
        f"4 {' '.join(map(str, q))}\n" for q in QUADS) + tail).encode()


def _ply_binary(nf=len(QUADS), tail=b""):
    import struct
    return _ply_head("binary_little_endian", nf) + b"".join(
        struct.pack("<3d", *p) for p in CUBE) + b"".join(
        struct.pack("<B4i", 4, *q) for q in QUADS) + tail


@pytest.mark.parametrize("header, words", [
    ("4OFF", "homogeneous"),  # x y z w read as x y z: every point off by its w
    ("nOFF", "n-dimensional"),
    ("GARBAGEOFF", r"expected an 'OFF' header \(\[ST\]\[C\]\[N\]OFF\), got 'GARBAGEOFF'"),
])
def test_off_headers_lisse_cannot_read_as_off_are_refused(tmp_path, header, words):
    text = _off_text(header)
    if header == "4OFF":
        text = text.replace("\n0 0 0\n", "\n0 0 0 2\n")
    path = tmp_path / "m.off"
    path.write_text(text)
    with pytest.raises(OSError, match=rf"m\.off:1: .*{words}"):
        lisse.read(str(path))


def test_off_variant_headers_still_read(tmp_path):
    for header in ("OFF", "COFF", "NOFF", "STOFF", "STCNOFF"):
        path = tmp_path / f"{header}.off"
        path.write_text(_off_text(header))
        assert lisse.read(str(path)).n_faces == 6


@pytest.mark.parametrize("name, data, where", [
    # the header's face count one short: five faces read, the sixth dropped without a word
    ("low.off", _off_text(nf=5).encode(), r"low\.off:16: more data after the 8 vertices and 5 faces"),
    ("extra.off", _off_text(tail="3 0 1 2\n").encode(), r"extra\.off:17: more data"),
    ("low.ply", _ply_ascii(nf=5), r"low\.ply:23: more data after the elements the header declares"),
    ("garbage.ply", _ply_ascii(tail="hello\n"), r"garbage\.ply:24: more data"),
    ("low_binary.ply", _ply_binary(nf=5), r"low_binary\.ply: byte offset \d+: 17 bytes after the elements"),
])
def test_data_after_the_declared_elements_is_refused(tmp_path, name, data, where):
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(OSError, match=where):
        lisse.read(str(path))


@pytest.mark.parametrize("name, data", [
    ("spaces.off", _off_text(tail="\n\n  # a comment\n").encode()),
    ("spaces.ply", _ply_ascii(tail="\n \n")),
    ("newline_binary.ply", _ply_binary(tail=b"\r\n")),
])
def test_white_space_after_the_elements_is_fine(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    m = lisse.read(str(path))
    np.testing.assert_array_equal(np.asarray(m.points), np.array(CUBE, float))
    assert np.asarray(m.face_vertices).reshape(-1, 4).tolist() == [list(q) for q in QUADS]


@pytest.mark.parametrize("element", ["vertex", "face"])
def test_ply_vertex_or_face_declared_twice_is_refused(tmp_path, element):
    # a second 'vertex' overwrote the first one's points (silently, when it came first and was
    # shorter), a second 'face' added its faces
    extra = ("element vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
             if element == "vertex" else "element face 0\nproperty list uchar int vertex_indices\n")
    path = tmp_path / "twice.ply"
    path.write_bytes(_ply_ascii(extra_head=extra, body_head="9 9 9\n9 9 9\n" if element == "vertex" else ""))
    with pytest.raises(OSError, match=rf"twice\.ply:\d+: element '{element}' declared twice"):
        lisse.read(str(path))


def _stl_ascii(case=str.lower, bom=b""):
    tris = [t for q in QUADS for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
    lines = ["solid cube"]
    for t in tris:
        lines += ["facet normal 0 0 0", "outer loop"] + [
            "vertex %r %r %r" % tuple(map(float, CUBE[i])) for i in t] + ["endloop", "endfacet"]
    lines.append("endsolid cube")
    return bom + "\n".join(case(l) for l in lines).encode() + b"\n"


@pytest.mark.parametrize("case, bom", [(str.upper, b""), (str.lower, b"\xef\xbb\xbf")])
def test_ascii_stl_in_capitals_or_after_a_byte_order_mark_reads(tmp_path, case, bom):
    # both were taken for binary files: "truncated binary STL: the header ... says 1480938578
    # triangles"
    ref, path = tmp_path / "ref.stl", tmp_path / "odd.stl"
    ref.write_bytes(_stl_ascii())
    path.write_bytes(_stl_ascii(case, bom))
    a, b = lisse.read(str(ref)), lisse.read(str(path))
    np.testing.assert_array_equal(np.asarray(a.points), np.asarray(b.points))
    np.testing.assert_array_equal(np.asarray(a.face_vertices), np.asarray(b.face_vertices))
    assert a.n_vertices == 8 and a.n_faces == 12


def test_ascii_stl_with_a_nul_byte_says_so(tmp_path):
    data = _stl_ascii()
    at = data.index(b"endsolid")
    path = tmp_path / "nul.stl"
    path.write_bytes(data[:at] + b"\0" + data[at:])
    with pytest.raises(OSError, match=rf"nul\.stl: begins with 'solid' but holds a NUL byte at "
                                      rf"byte offset {at}, so it is not ASCII STL; truncated binary"):
        lisse.read(str(path))


# ---- paths: FIFOs at the open itself, temporary names, concurrent writes, batch outputs ----------

def test_the_reader_itself_refuses_a_fifo_without_blocking(tmp_path):
    # lisse.read refuses it by name before reading; the C++ reader (C++ callers, a path swapped
    # in between) blocked in open() for a writer that never came
    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    code = f"import lisse\ntry:\n    lisse._lisse.io.read({str(fifo)!r})\nexcept OSError as e:\n    print(e)\n"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert f"cannot read '{fifo}': a FIFO, not a regular file" in run.stdout, run.stderr[-300:]


def test_an_output_name_near_the_longest_a_folder_takes_is_written(tmp_path):
    # the temporary name was "<name>.tmp-<pid>": 10 bytes longer, beyond NAME_MAX (255) for a
    # name of 250 bytes, so the write failed with "File name too long" for a valid name
    name = "m" * (250 - len(".obj")) + ".obj"
    path = tmp_path / name
    mesh = lisse.Mesh(np.array(CUBE, float), np.array(QUADS))
    lisse.write(str(path), mesh)
    assert lisse.read(str(path)).n_faces == mesh.n_faces
    assert sorted(os.listdir(tmp_path)) == [name]


def test_threads_writing_one_path_leave_one_whole_file(tmp_path):
    # the threads shared one temporary name (one pid): one truncated what another was writing,
    # and the file renamed into place could hold parts of several meshes (or a rename failed)
    from concurrent.futures import ThreadPoolExecutor
    base = lisse.Mesh(np.array(CUBE, float), np.array(QUADS))
    meshes = [lisse.subdivide(base, levels=5) for _ in range(6)]
    for k, m in enumerate(meshes):
        m.points = np.asarray(m.points) + k  # six different files of equal length
    path = str(tmp_path / "one.obj")
    for _ in range(5):
        with ThreadPoolExecutor(6) as pool:
            list(pool.map(lambda m: lisse.write(path, m), meshes))
        got = np.asarray(lisse.read(path).points)
        assert any(np.array_equal(got, np.asarray(m.points)) for m in meshes)
        assert os.listdir(tmp_path) == ["one.obj"]  # no temporary file left


def test_batch_output_that_is_its_own_input_is_refused(tmp_path, capsys):
    # `lisse convert a.obj b.obj -o <their folder>` wrote each result over its own input
    from lisse.cli import main
    paths = []
    for k in range(2):
        p = tmp_path / f"m{k}.obj"
        lisse.write(str(p), lisse.Mesh(np.array(CUBE, float) + k, np.array(QUADS)))
        p.write_text("# my notes\n" + p.read_text())
        paths.append(str(p))
    before = [open(p).read() for p in paths]
    status = main(["subdivide", *paths, "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert status == 1 and f"{paths[0]}: its output {paths[0]} is the input itself" in err
    assert [open(p).read() for p in paths] == before


@needs_usd
def test_usd_output_name_near_the_longest_a_folder_takes_is_written(tmp_path):
    # the temporary name was ".<stem>.<pid>.tmp<ext>": past NAME_MAX for a valid 250-byte name
    name = "u" * (250 - len(".usda")) + ".usda"
    path = tmp_path / name
    lisse.write(str(path), lisse.Mesh(np.array(CUBE, float), np.array(QUADS)))
    assert lisse.read(str(path)).n_faces == 6
    assert sorted(os.listdir(tmp_path)) == [name]
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~_umask()


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("ext", ["obj", "ply", "stl"] + (["usda"] if HAVE_USD else []))
def test_writing_over_a_fifo_or_device_is_refused_not_replaced(tmp_path, ext):
    # the temporary file was renamed over the target, whatever it was: a FIFO became a regular
    # file, and `-o /dev/null` run as root replaced /dev/null itself
    fifo = tmp_path / f"pipe.{ext}"
    os.mkfifo(fifo)
    link = tmp_path / f"null.{ext}"
    os.symlink("/dev/null", link)
    mesh = lisse.Mesh(np.array(CUBE, float), np.array(QUADS))
    for target, kind in ((fifo, "a FIFO"), (link, "a character device")):
        with pytest.raises(OSError, match=rf"cannot write '{re.escape(str(target))}': {kind}, "
                                          r"not a regular file"):
            lisse.write(str(target), mesh)
    assert os.path.islink(link) and os.readlink(link) == "/dev/null"
    import stat
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(os.listdir(tmp_path)) == sorted([fifo.name, link.name])


def _clip_stage(clips):
    clips = ("\n" + " " * 20).join(line.strip() for line in clips.splitlines())  # for dedent
    return textwrap.dedent(f"""\
        #usda 1.0
        (
            startTimeCode = 0
            endTimeCode = 1
        )
        def Mesh "mesh" (
            clips = {{
                dictionary default = {{
                    {clips}
                    string primPath = "/mesh"
                    double2[] active = [(0, 0)]
                    double2[] times = [(0, 0)]
                }}
            }}
        )
        {{
            int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]
            int[] faceVertexIndices = [{", ".join(str(i) for q in QUADS for i in q)}]
        }}
        """)


@needs_usd
@pytest.mark.parametrize("clips, fifo_name", [
    ("asset[] assetPaths = [@./clip.usda@]", "clip.usda"),
    ('string templateAssetPath = "./clip.#.usda"\n double templateStartTime = 1\n'
     ' double templateEndTime = 1\n double templateStride = 1', "clip.1.usda"),
])
def test_usd_value_clips_that_are_fifos_are_refused_before_opening(tmp_path, clips, fifo_name):
    # USD opens value clips while composing the stage: Usd.Stage.Open waited on the FIFO forever
    os.mkfifo(tmp_path / fifo_name)
    path = _write(tmp_path, _clip_stage(clips))
    code = f"import lisse\ntry:\n    lisse.read({path!r})\nexcept OSError as e:\n    print(e)\n"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert f"cannot read '{tmp_path / fifo_name}': a FIFO, not a regular file" in run.stdout, \
        run.stderr[-500:]


@needs_usd
def test_usd_value_clips_that_are_files_still_give_the_points(tmp_path):
    (tmp_path / "clip.usda").write_text(
        '#usda 1.0\ndef Mesh "mesh" {\n    point3f[] points.timeSamples = { 0: [' +
        ", ".join("(%g, %g, %g)" % p for p in CUBE) + "] }\n}\n")
    path = _write(tmp_path, _clip_stage("asset[] assetPaths = [@./clip.usda@]"))
    m = lisse.usd.read(path, time=0)
    np.testing.assert_array_equal(np.asarray(m.points), np.array(CUBE, float))


@needs_usd
def test_usd_paths_given_as_bytes_read_and_write(tmp_path):
    # b"scene.usda" went to the C++ readers: "unknown mesh file extension '.usda'"
    path = os.fsencode(tmp_path / "scene.usda")
    lisse.write(path, lisse.Mesh(np.array(CUBE, float), np.array(QUADS)))
    m = lisse.read(path)
    assert (m.n_vertices, m.n_faces) == (8, 6)
    assert lisse.usd.read(path).n_faces == 6


@pytest.mark.skipif(not os.access("/proc/self/pagemap", os.R_OK), reason="no /proc/self/pagemap")
def test_a_file_that_gives_bytes_without_end_is_refused(tmp_path):
    # /proc/self/pagemap behind a mesh name: a "regular file" of size 0 that gives 8 bytes per
    # page of the address space; the reader took them until memory ran out (std::bad_alloc).
    # In a child capped at 2 GB, so that the unfixed reader cannot take the machine's memory.
    link = tmp_path / "pagemap.obj"
    os.symlink("/proc/self/pagemap", link)
    code = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, resource.RLIM_INFINITY))
        import lisse
        try:
            lisse.read({str(link)!r})
        except BaseException as e:
            print(type(e).__name__, e)
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.startswith(f"OSError cannot read '{link}': it gives more than the 0 bytes "
                                 "its size says"), (run.stdout, run.stderr[-300:])


def test_a_face_listing_its_vertices_many_times_tessellates_in_bounded_memory(tmp_path):
    # `f 1 2 3 1 2 3 ...`: one face of 30,000 corners on 3 vertices (60 KB). The evaluator took
    # each listed corner's faces again when it gathered the face's one-ring: tessellate(4) took
    # 6.4 s and 2.1 GB (k = 20,000: std::bad_alloc). In a child whose address space is what it
    # holds after importing lisse plus 1 GB (as fuzz/hostile_battery.py).
    path = tmp_path / "repeating.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf " + " ".join(["1 2 3"] * 10000) + "\n")
    code = textwrap.dedent(f"""
        import resource, re
        import numpy as np, lisse
        held = int(re.search(r"VmSize:\\s+(\\d+)", open("/proc/self/status").read()).group(1))
        resource.setrlimit(resource.RLIMIT_AS, (held * 1024 + (1 << 30), resource.RLIM_INFINITY))
        mesh, normals = lisse.SubdivisionSurface(lisse.read({str(path)!r})).tessellate(4)
        p = np.asarray(mesh.points)
        t = np.linspace(0, 2 * np.pi, 30000, endpoint=False)
        ngon = lisse.Mesh(np.c_[np.cos(t), np.sin(t), 0 * t], [list(range(30000))])
        print(len(p), bool(np.isfinite(p).all()), ngon.n_faces and
              lisse.SubdivisionSurface(ngon).tessellate(4)[0].n_vertices)
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-500:]
    count, finite, ngon = run.stdout.split()
    # as many points as the tessellation of a 30,000-gon of distinct vertices, less the 29,997
    # corners that are the same 3 vertices; all finite
    assert finite == "True" and int(count) == int(ngon) - 29997, run.stdout


def test_a_face_listing_its_vertices_again_matches_opensubdiv():
    # The same shape small enough for OpenSubdiv's Bfr (at most 368 corners): both backends'
    # tessellations agree (so the one-ring gathered once per vertex is the whole one-ring).
    m = lisse.Mesh(np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0.5)], float), [[0, 1, 2] * 40])
    s = lisse.SubdivisionSurface(m)
    ours, theirs = s.tessellate(4)[0], s.tessellate(4, backend="opensubdiv")[0]
    np.testing.assert_allclose(np.asarray(ours.points), np.asarray(theirs.points), atol=1e-12)
