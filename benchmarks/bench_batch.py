"""Batch speed-up: `lisse subdivide FILES -o FOLDER --jobs N` against the same command with
--jobs 1 (the anchor, measured in the same run). Goal: with N = os.cpu_count() >= 2 processes,
the batch takes at most 0.75 of the serial time (each file is independent; spawning and
importing the workers is the overhead)."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import ROOT, row

SHAPES = ["catmark_car", "catmark_bishop", "catmark_pawn", "catmark_rook", "catmark_torus_creases0",
          "catmark_torus_creases1", "catmark_cube_creases1", "catmark_pyramid_creases0",
          "catmark_tent_creases0", "catmark_quadstrips"]


def run(jobs: int, inputs, out: Path, levels: int) -> float:
    lisse = Path(sys.executable).with_name("lisse")  # the console script, as a user runs it
    cmd = [str(lisse), "subdivide", *inputs, "-o", str(out),
           "--levels", str(levels), "--jobs", str(jobs)]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> None:
    corpus = ROOT / "tests" / "data" / "opensubdiv"
    inputs = [str(corpus / f"{s}.obj") for s in SHAPES]
    jobs = max(2, os.cpu_count() or 2)
    levels = int(os.environ.get("LISSE_BENCH_BATCH_LEVELS", "4"))
    print(f"batch: {len(inputs)} corpus shapes, {levels} Catmull-Clark levels, .obj out")
    with tempfile.TemporaryDirectory() as d:
        serial = min(run(1, inputs, Path(d) / "serial", levels) for _ in range(3))
        parallel = min(run(jobs, inputs, Path(d) / "parallel", levels) for _ in range(3))
    ratio = row(f"--jobs {jobs} vs --jobs 1 (anchor)", parallel, serial, goal=0.75)
    print(f"  speed-up {1 / ratio:.2f}x on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
