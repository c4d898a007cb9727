"""Hostile mesh files of issue 13's classes, each under 1 MB, for every reader: OBJ (with tags),
OFF, PLY ascii / binary, STL ascii / binary, USD (when pxr imports).

Classes: header counts far beyond the file, counts overflowing int64, negative and wrapping
indices (2**32 + k, which a narrowing to int32 would silently read as k), truncated binaries,
NaN / inf coordinates, deep nesting, long lines, non-UTF-8 bytes, CRLF line ends, and the classic
ambiguities (a binary STL whose header begins with "solid").

Each file comes with what a correct reader must do:
- "error": refuse it with lisse's error (OSError / ValueError naming the file);
- "same:NAME": read it as the same mesh as the clean file NAME (CRLF, relative OBJ indices);
- "any": either refuse it cleanly or read it (NaN coordinates: the reader may keep them).

    .venv/bin/python fuzz/hostile_files.py FOLDER     # writes them all, lists name / expectation
"""
from __future__ import annotations

import math
import struct
import sys
from pathlib import Path

CUBE_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
CUBE_F = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
TRI_F = [t for q in CUBE_F for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def _obj(verts=CUBE_V, faces=CUBE_F, extra=b"", nl=b"\n"):
    lines = [b"v %r %r %r" % tuple(float(c) for c in v) for v in verts]
    lines += [b"f " + b" ".join(b"%d" % (i + 1) for i in f) for f in faces]
    return nl.join(lines) + nl + extra


def _off(verts=CUBE_V, faces=CUBE_F, header=None, nl=b"\n"):
    head = header if header is not None else b"OFF%s%d %d 0" % (nl, len(verts), len(faces))
    lines = [head] + [b"%r %r %r" % tuple(float(c) for c in v) for v in verts]
    lines += [b"%d " % len(f) + b" ".join(b"%d" % i for i in f) for f in faces]
    return nl.join(lines) + nl


def _ply_ascii(verts=CUBE_V, faces=CUBE_F, nv=None, nf=None, nl=b"\n", index_type=b"int"):
    head = [b"ply", b"format ascii 1.0", b"element vertex %s" % (nv or b"%d" % len(verts)),
            b"property float x", b"property float y", b"property float z",
            b"element face %s" % (nf or b"%d" % len(faces)),
            b"property list uchar %s vertex_indices" % index_type, b"end_header"]
    body = [b"%r %r %r" % tuple(float(c) for c in v) for v in verts]
    body += [b"%d " % len(f) + b" ".join(b"%d" % i for i in f) for f in faces]
    return nl.join(head + body) + nl


def _ply_binary(verts=CUBE_V, faces=CUBE_F, nv=None, nf=None, fmt="<", index=b"int", pack="i",
                count_type=b"uchar", count_pack="B"):
    order = b"binary_little_endian" if fmt == "<" else b"binary_big_endian"
    head = (b"ply\nformat %s 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
            b"property double z\nelement face %d\nproperty list %s %s vertex_indices\n"
            b"end_header\n" % (order, len(verts) if nv is None else nv,
                               len(faces) if nf is None else nf, count_type, index))
    body = b"".join(struct.pack(fmt + "3d", *map(float, v)) for v in verts)
    body += b"".join(struct.pack(fmt + count_pack, len(f)) + struct.pack(fmt + pack * len(f), *f)
                     for f in faces)
    return head + body


def _stl_ascii(verts=CUBE_V, tris=TRI_F, nl=b"\n", name=b"cube", normal=b"0 0 0"):
    out = [b"solid " + name]
    for t in tris:
        out += [b"  facet normal " + normal, b"    outer loop"]
        out += [b"      vertex %r %r %r" % tuple(float(c) for c in verts[i]) for i in t]
        out += [b"    endloop", b"  endfacet"]
    out.append(b"endsolid " + name)
    return nl.join(out) + nl


def _stl_binary(verts=CUBE_V, tris=TRI_F, count=None, header=b"lisse hostile", coords=None):
    body = b""
    for k, t in enumerate(tris):
        pts = [verts[i] for i in t] if coords is None else coords(k, t)
        body += struct.pack("<12fH", 0, 0, 0, *[float(c) for p in pts for c in p], 0)
    return header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris) if count is None else count) + body


def _usda(counts="[4, 4, 4, 4, 4, 4]", indices=None, points=None, nesting=0):
    idx = indices or "[" + ", ".join(str(i) for f in CUBE_F for i in f) + "]"
    pts = points or "[" + ", ".join("(%g, %g, %g)" % v for v in CUBE_V) + "]"
    opens = "".join(f'def Xform "x{k}" {{\n' for k in range(nesting))
    closes = "}\n" * nesting
    return (f'#usda 1.0\n{opens}def Mesh "mesh" {{\n  int[] faceVertexCounts = {counts}\n'
            f'  int[] faceVertexIndices = {idx}\n  point3f[] points = {pts}\n}}\n{closes}').encode()


def _soup(triangles, vertices, seed, coincident=False):
    """A random non-manifold triangle soup as OBJ: each triangle three distinct random vertex
    ids (so every vertex is non-manifold and almost every edge a boundary), the points random in
    the unit cube (6 decimals) or all at the origin."""
    import numpy as np
    rng = np.random.default_rng(seed)
    tris = rng.integers(0, vertices, (triangles, 3))
    while True:  # redraw the rows that repeat an id
        bad = (tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])
        if not bad.any():
            break
        tris[bad] = rng.integers(0, vertices, (int(bad.sum()), 3))
    points = np.zeros((vertices, 3)) if coincident else rng.random((vertices, 3))
    v = "\n".join("v %.6f %.6f %.6f" % tuple(p) for p in points) if not coincident else \
        "\n".join(["v 0 0 0"] * vertices)
    f = "\n".join("f %d %d %d" % tuple(t) for t in (tris + 1).tolist())
    return (v + "\n" + f + "\n").encode()


def files():
    """name -> (bytes, expectation)."""
    big = 2**63
    f = {
        # ---- clean references
        "clean.obj": (_obj(), "any"), "clean.off": (_off(), "any"),
        "clean_ascii.ply": (_ply_ascii(), "any"), "clean_binary.ply": (_ply_binary(), "any"),
        "clean_ascii.stl": (_stl_ascii(), "any"), "clean_binary.stl": (_stl_binary(), "any"),
        "clean.usda": (_usda(), "any"),
        # ---- OBJ (with tags)
        "obj_crlf.obj": (_obj(nl=b"\r\n"), "same:clean.obj"),
        "obj_cr_only.obj": (_obj(nl=b"\r"), "any"),
        # a UTF-8 byte-order mark glued to the first keyword: the first vertex was skipped as an
        # unknown statement, every index one off (or "out of range" at the last vertex)
        "obj_utf8_bom.obj": (b"\xef\xbb\xbf" + _obj(), "same:clean.obj"),
        "obj_utf8_bom_unused_last.obj": (b"\xef\xbb\xbf" + _obj(verts=CUBE_V + [(9, 9, 9)]), "any"),
        "obj_relative.obj": (b"".join(b"v %r %r %r\n" % tuple(map(float, v)) for v in CUBE_V[:4])
                             + b"f -4 -2 -1 -3\n"
                             + b"".join(b"v %r %r %r\n" % tuple(map(float, v)) for v in CUBE_V[4:])
                             + b"".join(b"f " + b" ".join(b"%d" % (i + 1) for i in q) + b"\n"
                                        for q in CUBE_F[1:]), "same:clean.obj"),
        "obj_index_zero.obj": (_obj(faces=[(0, 1, 2, 3)] + CUBE_F[1:]).replace(b"f 1 2 3 4", b"f 0 2 3 4"), "error"),
        "obj_index_wraps_2_32.obj": (_obj().replace(b"f 1 3 4 2", b"f %d 3 4 2" % (2**32 + 1)), "error"),
        "obj_index_wraps_2_64.obj": (_obj().replace(b"f 1 3 4 2", b"f %d 3 4 2" % (2**64 + 1)), "error"),
        "obj_index_int64_max.obj": (_obj().replace(b"f 1 3 4 2", b"f 9223372036854775807 3 4 2"), "error"),
        "obj_negative_out_of_range.obj": (_obj().replace(b"f 1 3 4 2", b"f -100 3 4 2"), "error"),
        "obj_negative_int64_min.obj": (_obj().replace(b"f 1 3 4 2", b"f -9223372036854775808 3 4 2"), "error"),
        "obj_vt_index_wraps.obj": (_obj(extra=b"vt 0 0\n").replace(b"f 1 3 4 2", b"f 1/%d 3/1 4/1 2/1" % (2**32 + 1)), "error"),
        "obj_tag_count_overflow.obj": (_obj(extra=b"t crease 2/9223372036854775807/9223372036854775807\n"), "error"),
        "obj_tag_count_huge.obj": (_obj(extra=b"t crease 2000000000/1/0 0 1 3.0\n"), "error"),
        "obj_tag_count_negative.obj": (_obj(extra=b"t crease -2/1/0 0 1 3.0\n"), "error"),
        "obj_tag_index_wraps.obj": (_obj(extra=b"t crease 2/1/0 %d 1 3.0\n" % (2**32)), "error"),
        "obj_tag_nan_sharpness.obj": (_obj(extra=b"t crease 2/1/0 0 1 nan\n"), "any"),
        "obj_tag_inf_sharpness.obj": (_obj(extra=b"t corner 1/1/0 0 inf\n"), "any"),
        "obj_tag_non_utf8.obj": (_obj(extra=b"t \xff\xfe 1/1/0 0 1.0\n"), "same:clean.obj"),  # warned
        "obj_nan_coordinate.obj": (_obj().replace(b"v 0.0 0.0 0.0", b"v nan 0.0 0.0"), "any"),
        "obj_inf_coordinate.obj": (_obj().replace(b"v 0.0 0.0 0.0", b"v inf -inf 1e999"), "any"),
        "obj_non_utf8_group.obj": (b"g \xff\xfe\xfd\n" + _obj(), "any"),
        "obj_non_utf8_coordinate.obj": (_obj().replace(b"v 0.0 0.0 0.0", b"v 0.0 \xff 0.0"), "error"),
        "obj_long_line.obj": (_obj() + b"# " + b"x" * 900_000 + b"\n", "same:clean.obj"),
        "obj_huge_polygon.obj": (b"".join(b"v %d 0 0\n" % i for i in range(40000))
                                 + b"f " + b" ".join(b"%d" % (i + 1) for i in range(40000)) + b"\n",
                                 "any"),
        # extraordinary vertices by the thousand where each point near one walked the deepest
        # levels one-ring by one-ring: 12,000 coincident triangles (every normal degenerate, so
        # looked at again 1e-7 from each centre: 6 s) and two 15,000-gons glued (15 s)
        "obj_coincident_fan.obj": (b"v 0 0 0\n" * 12001 + b"".join(
            b"f 1 %d %d\n" % (k + 2, (k + 1) % 12000 + 2) for k in range(12000)), "any"),
        # one triangle listed 120,000 times (0.96 MB): three vertices of valence 120,000 whose
        # rings are the whole mesh at every level (tessellate(4) peaked at 1.5 GB)
        "obj_same_triangle_120000.obj": (b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * 120000,
                                         "any"),
        "obj_pillow.obj": (b"".join(b"v %r %r 0\n" % (math.cos(2 * math.pi * k / 15000),
                                                     math.sin(2 * math.pi * k / 15000))
                                    for k in range(15000))
                           + b"f " + b" ".join(b"%d" % (k + 1) for k in range(15000))
                           + b"\nf " + b" ".join(b"%d" % (15000 - k) for k in range(15000)) + b"\n",
                           "any"),
        # random non-manifold triangle soups (0.6 MB): every point near a vertex walked the
        # one-ring refinement level by level (5.4 s CPU for tessellate(4); 24 s at 50,000
        # triangles, 1 MB, which tests/python/test_hostile_limit.py keeps: here, at 3 s now
        # beside the battery's 5 s a step, it would make CI depend on the machine's speed)
        "obj_soup_30000.obj": (_soup(30000, 5000, 13), "any"),
        "obj_soup_30000_coincident.obj": (_soup(30000, 5000, 13, coincident=True), "any"),
        "obj_degenerate_face.obj": (_obj(extra=b"f 1 1 1\n"), "any"),
        "obj_face_two_vertices.obj": (_obj(extra=b"f 1 2\n"), "error"),
        "obj_only_vertices.obj": (b"v 0 0 0\n" * 1000, "any"),
        "obj_many_slashes.obj": (_obj().replace(b"f 1 3 4 2", b"f 1//////// 3 4 2"), "error"),
        "obj_fractional_index.obj": (_obj().replace(b"f 1 3 4 2", b"f 1.5 3 4 2"), "error"),
        "obj_two_coordinates.obj": (_obj().replace(b"v 0.0 0.0 0.0", b"v 0.0 0.0"), "error"),
        # ---- OFF
        "off_crlf.off": (_off(nl=b"\r\n"), "same:clean.off"),
        "off_utf8_bom.off": (b"\xef\xbb\xbf" + _off(), "same:clean.off"),
        "off_huge_counts.off": (_off(header=b"OFF\n2000000000 2000000000 0"), "error"),
        "off_count_overflow.off": (_off(header=b"OFF\n99999999999999999999 6 0"), "error"),
        "off_count_negative.off": (_off(header=b"OFF\n-8 6 0"), "error"),
        "off_face_size_huge.off": (_off().replace(b"\n4 0 2 3 1", b"\n999999999 0 2 3 1"), "error"),
        "off_face_size_negative.off": (_off().replace(b"\n4 0 2 3 1", b"\n-4 0 2 3 1"), "error"),
        "off_index_negative.off": (_off().replace(b"\n4 0 2 3 1", b"\n4 -1 2 3 1"), "error"),
        "off_index_wraps.off": (_off().replace(b"\n4 0 2 3 1", b"\n4 %d 2 3 1" % (2**32)), "error"),
        "off_fractional_index.off": (_off().replace(b"\n4 0 2 3 1", b"\n4 0 2.5 3 1"), "error"),
        "off_nan.off": (_off().replace(b"\n0.0 0.0 0.0", b"\nnan 0.0 0.0", 1), "any"),
        "off_truncated.off": (_off()[:-20], "error"),
        # 4OFF's x y z w read as x y z; any word ending in OFF was OFF; a face count one short
        # read five faces of six; more data after the faces was ignored
        "off_4off_homogeneous.off": (_off(header=b"4OFF\n8 6 0").replace(b"\n1.0 1.0 1.0", b"\n1.0 1.0 1.0 2.0"), "error"),
        "off_garbage_header.off": (_off(header=b"GARBAGEOFF\n8 6 0"), "error"),
        "off_face_count_low.off": (_off(header=b"OFF\n8 5 0"), "error"),
        "off_trailing_face.off": (_off() + b"3 0 1 2\n", "error"),
        "off_non_utf8.off": (_off().replace(b"\n0.0 0.0 0.0", b"\n0.0 \xff\xfe 0.0", 1), "error"),
        # ---- PLY ascii
        "ply_crlf.ply": (_ply_ascii(nl=b"\r\n"), "same:clean_ascii.ply"),
        "ply_utf8_bom.ply": (b"\xef\xbb\xbf" + _ply_ascii(), "same:clean_ascii.ply"),
        "ply_huge_count.ply": (_ply_ascii(nv=b"100000000"), "error"),
        "ply_int32_max_count.ply": (_ply_ascii(nv=b"2147483647"), "error"),
        "ply_count_overflow.ply": (_ply_ascii(nv=b"99999999999999999999"), "error"),
        "ply_count_negative.ply": (_ply_ascii(nf=b"-1"), "error"),
        "ply_index_negative.ply": (_ply_ascii().replace(b"\n4 0 2 3 1", b"\n4 -1 2 3 1"), "error"),
        "ply_index_wraps.ply": (_ply_ascii(index_type=b"uint").replace(b"\n4 0 2 3 1", b"\n4 %d 2 3 1" % (2**32)), "error"),
        "ply_non_utf8_property.ply": (_ply_ascii().replace(b"property float z", b"property float \xff"), "error"),
        "ply_non_utf8_comment.ply": (_ply_ascii().replace(b"format ascii 1.0", b"format ascii 1.0\ncomment \xff\xfe"), "same:clean_ascii.ply"),
        "ply_nan.ply": (_ply_ascii().replace(b"end_header\n0.0 0.0 0.0", b"end_header\nnan inf -inf"), "any"),
        "ply_truncated_ascii.ply": (_ply_ascii()[:-30], "error"),
        "ply_many_elements.ply": (b"ply\nformat ascii 1.0\n" + b"element e 0\nproperty float a\n" * 20000
                                  + _ply_ascii()[len(b"ply\nformat ascii 1.0\n"):], "any"),
        "ply_face_count_low.ply": (_ply_ascii(nf=b"5"), "error"),
        "ply_trailing_garbage.ply": (_ply_ascii() + b"hello\n", "error"),
        "ply_two_vertex_elements.ply": (_ply_ascii().replace(b"format ascii 1.0\n", b"format ascii 1.0\nelement vertex 2\n"
                                                             b"property float x\nproperty float y\nproperty float z\n").replace(
            b"end_header\n", b"end_header\n9 9 9\n9 9 9\n"), "error"),
        # ---- PLY binary
        "ply_bin_face_count_low.ply": (_ply_binary(nf=5), "error"),
        "ply_bin_trailing_newline.ply": (_ply_binary() + b"\n", "same:clean_binary.ply"),
        "ply_bin_truncated.ply": (_ply_binary()[:-7], "error"),
        "ply_bin_header_only.ply": (_ply_binary(nv=10**9, nf=10**9).split(b"end_header\n")[0] + b"end_header\n", "error"),
        "ply_bin_huge_count.ply": (_ply_binary(nv=10**9), "error"),
        "ply_bin_index_negative.ply": (_ply_binary(faces=[(0, 2, 3, -1)] + CUBE_F[1:]), "error"),
        "ply_bin_index_uint_wraps.ply": (_ply_binary(faces=[(0, 2, 3, 2**32 - 1)] + CUBE_F[1:], index=b"uint", pack="I"), "error"),
        "ply_bin_list_count_uint_huge.ply": (_ply_binary(count_type=b"uint", count_pack="I").replace(
            struct.pack("<I", 4) + struct.pack("<4i", *CUBE_F[0]), struct.pack("<I", 2**32 - 1) + struct.pack("<4i", *CUBE_F[0]), 1), "error"),
        "ply_bin_list_count_int_negative.ply": (_ply_binary(count_type=b"int", count_pack="i").replace(
            struct.pack("<i", 4) + struct.pack("<4i", *CUBE_F[0]), struct.pack("<i", -4) + struct.pack("<4i", *CUBE_F[0]), 1), "error"),
        "ply_float_index_fractional.ply": (_ply_ascii(index_type=b"float").replace(b"\n4 0 2 3 1", b"\n4 0 2.5 3 1"), "error"),
        "ply_bin_double_index_wraps.ply": (_ply_binary(faces=[(0, 2, 3, 2**32 + 1)] + CUBE_F[1:], index=b"double", pack="d"), "error"),
        "ply_bin_big_endian.ply": (_ply_binary(fmt=">"), "same:clean_binary.ply"),
        "ply_bin_nan.ply": (_ply_binary(verts=[(float("nan"), float("inf"), 0.0)] + CUBE_V[1:]), "any"),
        # ---- STL
        "stl_crlf.stl": (_stl_ascii(nl=b"\r\n"), "same:clean_ascii.stl"),
        "stl_ascii_nan.stl": (_stl_ascii().replace(b"vertex 0.0 0.0 0.0", b"vertex nan 0.0 0.0", 1), "any"),
        "stl_ascii_inf_normal.stl": (_stl_ascii(normal=b"inf nan -inf"), "same:clean_ascii.stl"),
        "stl_ascii_truncated.stl": (_stl_ascii()[:-200], "error"),
        "stl_ascii_non_utf8_name.stl": (_stl_ascii(name=b"\xff\xfe"), "same:clean_ascii.stl"),
        "stl_ascii_nested_solids.stl": (b"solid a\n" * 50000 + _stl_ascii(), "error"),
        "stl_ascii_unclosed_loops.stl": (b"solid a\n" + b"facet normal 0 0 0\nouter loop\n" * 20000, "error"),
        "stl_ascii_two_coordinates.stl": (_stl_ascii().replace(b"vertex 0.0 0.0 0.0", b"vertex 0.0 0.0", 1), "error"),
        "stl_bin_count_huge.stl": (_stl_binary(count=2**31 - 1), "error"),
        "stl_bin_count_uint_max.stl": (_stl_binary(count=2**32 - 1), "error"),
        "stl_bin_truncated.stl": (_stl_binary()[:-25], "error"),
        "stl_bin_header_solid.stl": (_stl_binary(header=b"solid cube exported as binary"), "same:clean_binary.stl"),
        "stl_bin_nan.stl": (_stl_binary(coords=lambda k, t: [(float("nan"), 0, 0)] * 3 if k == 0 else [CUBE_V[i] for i in t]), "any"),
        "stl_bin_zero_count.stl": (_stl_binary(count=0), "error"),
        "stl_bin_only_header.stl": (b"\0" * 80, "error"),
        # ASCII STL in capitals, after a byte-order mark, or with a NUL byte: all were "truncated
        # binary STL" of a billion triangles
        "stl_ascii_capitals.stl": (_stl_ascii().upper(), "same:clean_ascii.stl"),
        # one face listing its 3 vertices 10,000 times (60 KB): tessellate(4) took 6.4 s and
        # 2.1 GB (extractRegion took each listed corner's faces again)
        "obj_face_repeating_its_vertices.obj": (_obj(verts=CUBE_V[:3], faces=[(0, 1, 2) * 10000]), "any"),
        "stl_ascii_utf8_bom.stl": (b"\xef\xbb\xbf" + _stl_ascii(), "same:clean_ascii.stl"),
        "stl_ascii_nul_byte.stl": (_stl_ascii().replace(b"endsolid", b"\0endsolid"), "error"),
        # ---- USD
        "usd_counts_huge.usda": (_usda(counts="[1000000000]"), "error"),
        "usd_counts_negative.usda": (_usda(counts="[-4, 4, 4, 4, 4, 4]"), "error"),
        "usd_index_negative.usda": (_usda(indices="[-1" + ", 0" * 23 + "]"), "error"),
        "usd_index_out_of_range.usda": (_usda(indices="[2147483647" + ", 0" * 23 + "]"), "error"),
        "usd_index_sum_mismatch.usda": (_usda(indices="[0, 1, 2]"), "error"),
        "usd_two_sided_face.usda": (_usda(counts="[2, 4, 4, 4, 4, 4, 2]"), "error"),
        "usd_nan_points.usda": (_usda(points="[(nan, 0, 0)" + ", (1, 1, 1)" * 7 + "]"), "any"),
        "usd_deep_nesting.usda": (_usda(nesting=2000), "any"),
        "usd_non_utf8.usda": (_usda().replace(b'"mesh"', b'"m\xff\xfe"'), "error"),
        "usd_truncated.usda": (_usda()[:-40], "error"),
        # attributes of the wrong type: 4.5 read as a quad, a hole 0.9 as hole 0, a flat float[]
        # reshaped into points, a token that is not UTF-8 taken as "not authored"
        "usd_counts_float.usda": (_usda(counts="[4.5, 4, 4, 4, 4, 4]").replace(
            b"int[] faceVertexCounts", b"float[] faceVertexCounts"), "error"),
        "usd_hole_float.usda": (_usda().replace(b"  point3f[]", b"  float[] holeIndices = [0.9]\n  point3f[]"), "error"),
        "usd_points_flat_floats.usda": (_usda(points="[" + ", ".join("%g, %g, %g" % v for v in CUBE_V) + "]").replace(
            b"point3f[] points", b"float[] points"), "error"),
        "usd_points_float2.usda": (_usda(points="[" + ", ".join("(%g, %g)" % v[:2] for v in CUBE_V) + "]").replace(
            b"point3f[] points", b"float2[] points"), "error"),
        "usd_orientation_unknown.usda": (_usda().replace(b"  point3f[]", b'  uniform token orientation = "sideways"\n  point3f[]'), "error"),
        "usd_token_non_utf8.usda": (_usda().replace(b"  point3f[]", b'  token interpolateBoundary = "\\xff"\n  point3f[]'), "error"),
        "usd_st_scalar.usda": (_usda().replace(b"  point3f[]", b'  float primvars:st = 1 (interpolation = "constant")\n  point3f[]'), "error"),
        "usd_points_time_samples_only.usda": (_usda().replace(b"point3f[] points = ", b"point3f[] points.timeSamples = { 1: ").replace(b")]\n}", b")] }\n}", 1), "error"),
        # a reference that does not open: USD composed the stage without it (a warning)
        "usd_reference_missing.usda": (_usda().replace(b'def Mesh "mesh" {', b'def Mesh "mesh" (references = @./no_such_layer.usda@) {'), "error"),
    }
    for name, (data, _) in f.items():
        assert len(data) < 1 << 20, name
    return f


def write_all(folder) -> list:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name, (data, expect) in files().items():
        (folder / name).write_bytes(data)
        out.append((name, expect))
    return out


if __name__ == "__main__":
    for name, expect in write_all(sys.argv[1] if len(sys.argv) > 1 else "hostile-files"):
        print(f"{name:40s} {expect}")
