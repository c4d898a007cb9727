"""Readers under hostile bytes (issue 13) beyond fuzz/hostile_files.py's battery: a UTF-8
byte-order mark at the start of a text file."""
from __future__ import annotations

import numpy as np
import pytest

import lisse

CUBE = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
QUADS = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def _obj(points):
    return "".join(f"v {x} {y} {z}\n" for x, y, z in points) + \
        "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in QUADS)


def _off(points):
    return f"OFF\n{len(points)} {len(QUADS)} 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in points) + \
        "".join(f"4 {' '.join(map(str, q))}\n" for q in QUADS)


def _ply(points):
    head = (f"ply\nformat ascii 1.0\nelement vertex {len(points)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(QUADS)}\n"
            "property list uchar int vertex_indices\nend_header\n")
    return head + "".join(f"{x} {y} {z}\n" for x, y, z in points) + \
        "".join(f"4 {' '.join(map(str, q))}\n" for q in QUADS)


@pytest.mark.parametrize("ext, text", [("obj", _obj), ("off", _off), ("ply", _ply)])
def test_a_utf8_byte_order_mark_is_not_part_of_the_first_line(tmp_path, ext, text):
    # with an unused last vertex the OBJ reader silently dropped the first vertex ("\ufeffv" an
    # unknown statement) and read every face one vertex off
    points = CUBE + [(9, 9, 9)]
    path = tmp_path / f"bom.{ext}"
    path.write_bytes(b"\xef\xbb\xbf" + text(points).encode())
    m = lisse.read(str(path))
    np.testing.assert_array_equal(np.asarray(m.points), np.array(points, float))
    assert np.asarray(m.face_vertices).reshape(-1, 4).tolist() == [list(q) for q in QUADS]
