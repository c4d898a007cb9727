"""What the benchmark scripts share: timing, the ratio row, and where the C++ benchmark programs
(the anchors, implicit_phases) are built."""
from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn, runs: int, warmup: bool = False) -> float:
    """Median seconds of `runs` calls (after one untimed call with warmup); each result is freed
    before the next call, so freeing is not part of the call being timed."""
    if warmup:
        fn()
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
        del out
    return statistics.median(times)


def cpu_seconds(fn, repeat: int = 3) -> float:
    """Fastest process CPU time of `repeat` calls: on a shared machine wall time also counts the
    other jobs' turns, CPU time only ours (summed over our threads)."""
    out = float("inf")
    for _ in range(repeat):
        c = time.process_time()
        fn()
        out = min(out, time.process_time() - c)
    return out


def best(fn, repeat: int = 5):
    """(fastest seconds of `repeat` calls, the last call's result)."""
    t, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def best_wall_cpu(fn, repeat: int = 5):
    """(fastest wall seconds, fastest process CPU seconds, the last call's result) of `repeat`
    calls: the wall time for an idle machine, the CPU time (summed over our threads) for a
    loaded one, where wall time also counts the other jobs' turns."""
    wall, cpu, out = float("inf"), float("inf"), None
    for _ in range(repeat):
        c, t0 = time.process_time(), time.perf_counter()
        out = fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu, out


def row(label, ours, theirs, goal=None, width=52) -> float:
    """Prints ours vs theirs with the ratio (and the verdict when a goal is given)."""
    ratio = ours / theirs if theirs else float("nan")
    verdict = "" if goal is None else ("  ok" if ratio <= goal else f"  MISSES goal <= {goal}")
    print(f"  {label:<{width}} {ours * 1e3:9.1f} ms vs {theirs * 1e3:9.1f} ms   "
          f"ratio {ratio:5.2f}{verdict}")
    return ratio


def find_program(name: str, *dirs) -> Path | None:
    """A benchmark program: in the given folders, $LISSE_BENCH_DIR, $LISSE_BUILD_DIR/benchmarks,
    then build/bench and build/dev (`make bench` builds into build/dev)."""
    search = [Path(d) for d in dirs if d]
    if os.environ.get("LISSE_BENCH_DIR"):
        search.append(Path(os.environ["LISSE_BENCH_DIR"]))
    if os.environ.get("LISSE_BUILD_DIR"):
        search.append(Path(os.environ["LISSE_BUILD_DIR"]) / "benchmarks")
    search += [ROOT / "build" / "bench" / "benchmarks", ROOT / "build" / "dev" / "benchmarks"]
    for d in search:
        exe = d if d.is_absolute() else ROOT / d
        if (exe / name).exists():
            return exe / name
    return None
