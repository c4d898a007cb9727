"""What the benchmark scripts share: timing, the ratio row, and where the C++ benchmark programs
(the anchors, implicit_phases) are built."""
from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def retain_freed_memory() -> str:
    """Makes glibc's malloc keep freed memory for the next call instead of handing it back to
    the kernel (a process-wide setting, for this benchmark process only); returns a line saying
    what was done, for the report.

    By default glibc trims the top of its heap once more than 2x its mmap threshold (which it
    adapts up to 32 MB) is free there, and serves blocks above that threshold by mmap. A call
    whose outputs are larger than that then gets fresh pages from the kernel, which zeroes them
    on first touch, and whether it does depends on which calls came before. Measured on the
    256 x 256 creased torus: tessellate(4) took 50-104 ms and evaluate() of the same points
    38-88 ms (4,300 and 19,600 page faults a call) in one process or another, so their ratio
    ranged from 0.73 to 1.79 for the same work. With freed memory kept (as jemalloc and tcmalloc
    do by default) both take no faults and the ratio is the work's: 1.28-1.30 there. The
    setting is M_TRIM_THRESHOLD 1 GiB and M_MMAP_THRESHOLD 32 MiB (glibc's upper limit; larger
    blocks are still mapped fresh, for both sides alike)."""
    import ctypes
    import ctypes.util
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
        mallopt = libc.mallopt if libc is not None else None
    except (OSError, AttributeError):
        mallopt = None
    if mallopt is None:
        return "allocator: malloc left as it is (no glibc mallopt here)"
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    ok = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1 and mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1
    return ("allocator: glibc malloc keeps freed memory between calls (M_TRIM_THRESHOLD 1 GiB, "
            "M_MMAP_THRESHOLD 32 MiB), so neither side is timed zeroing fresh pages"
            if ok else "allocator: mallopt refused; malloc left as it is")


def _batch_size(fn, min_sample: float) -> int:
    """How many back-to-back calls of fn make a sample of about min_sample seconds (1 for a
    call that long already, at most 1,000), from one untimed-for-the-result call."""
    t = time.perf_counter()
    out = fn()
    first = time.perf_counter() - t
    del out
    return 1 if first >= min_sample else max(1, min(1000, int(min_sample / max(first, 1e-7))))


def median_time(fn, runs: int, warmup: bool = False, min_sample: float = 0.02) -> float:
    """Median seconds per call over `runs` samples (after one untimed call with warmup).

    A call shorter than `min_sample` seconds is timed in batches, as timeit's autorange does: a
    sample is the mean of k back-to-back calls, k chosen so the sample lasts about
    `min_sample`. A single sub-millisecond call is otherwise at the mercy of a timer tick or a
    worker thread waking up. Each sample's results are freed after its clock stops, so freeing
    is not part of the calls being timed."""
    if warmup:
        fn()
    k = _batch_size(fn, min_sample)
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        outs = [fn() for _ in range(k)]
        times.append((time.perf_counter() - t) / k)
        del outs
    return statistics.median(times)


def paired_median_times(fa, fb, runs: int, min_sample: float = 0.02) -> tuple[float, float]:
    """(median seconds per call of fa, of fb) over `runs` samples of each, taken in turn (fa,
    fb, fa, fb, ...) after one untimed call of each, each sample batched as median_time does.

    For a ratio on a shared machine: this one's virtual CPUs lose time to other guests in spells
    of seconds (steal time), which two separate series of samples catch unequally (the same
    tessellate/evaluate ratio measured 1.08 to 1.54 in successive runs that way); samples taken
    in turn see the same spells. Fair only where neither call leaves the other a better heap
    than it would find alone: with retain_freed_memory() neither takes page faults either way."""
    ka, kb = _batch_size(fa, min_sample), _batch_size(fb, min_sample)
    ta, tb = [], []
    for _ in range(runs):
        for fn, k, times in ((fa, ka, ta), (fb, kb, tb)):
            t = time.perf_counter()
            outs = [fn() for _ in range(k)]
            times.append((time.perf_counter() - t) / k)
            del outs
    return statistics.median(ta), statistics.median(tb)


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
