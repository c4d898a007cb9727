"""Runs the hostile files of fuzz/hostile_files.py through every reader-fed entry point, in a
watched worker process (issue 13's acceptance): lisse.read, `lisse info`, subdivide(levels=3),
SubdivisionSurface.limit_points, tessellate(4).

The worker raises its own RLIMIT_AS to what it holds after importing lisse (and pxr) plus 1 GB,
so any allocation over 1 GB fails; each step is timed. A file fails when a step

- crashes the worker (a signal) or hangs (a step over 5 s, the worker killed after 5 s a step);
- allocates past the 1 GB (a plain MemoryError / std::bad_alloc, not lisse's MemoryLimitError,
  which refuses a request before it is made);
- raises anything but lisse's exceptions (OSError, ValueError and its TopologyError /
  MemoryLimitError, TypeError, IndexError, OverflowError), or prints a traceback from `info`;
- answers where it must refuse ("error": an index that wraps read as another index), or reads
  differently from its clean twin ("same:NAME"); a read refusal must name the file.

    .venv/bin/python fuzz/hostile_battery.py [--filter SUBSTRING]
"""
from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STEP_SECONDS = 5.0
STEPS = ("read", "info", "subdivide", "limit_points", "tessellate")
EXTRA_BYTES = 1 << 30
LISSE_ERRORS = ("OSError", "FileNotFoundError", "ValueError", "TopologyError", "MemoryLimitError",
                "TypeError", "ArrayTypeError", "IndexError", "OverflowError", "UnicodeDecodeError_never")


def _summary(mesh):
    import hashlib
    import numpy as np
    h = hashlib.sha1()
    for a in (np.asarray(mesh.points, np.float64), np.asarray(mesh.face_sizes, np.int64),
              np.asarray(mesh.face_vertices, np.int64)):
        h.update(np.ascontiguousarray(a).tobytes())
    return [int(mesh.n_vertices), int(mesh.n_faces), h.hexdigest()]


def _step(fn):
    # CPU time of the worker (all its threads): a step's work, the same on a loaded machine as on
    # a quiet one (a real hang is caught by the parent's wall-clock timeout as well)
    t0 = time.process_time()
    try:
        value = fn()
        return ["ok", "", time.process_time() - t0], value
    except BaseException as e:  # noqa: BLE001 - the battery classifies every outcome
        if isinstance(e, KeyboardInterrupt):
            raise
        return [type(e).__name__, " ".join(str(e).split())[:300], time.process_time() - t0], None


def worker():
    import contextlib
    import io
    import resource
    import warnings
    warnings.simplefilter("ignore")
    import lisse
    from lisse.cli import main as cli
    try:
        import pxr  # noqa: F401 - held before the limit, as a user's process would
        from pxr import Usd  # noqa: F401
    except ImportError:
        pass
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    for line in sys.stdin:
        path = json.loads(line)
        # EXTRA_BYTES more address space than the worker holds now, set per file: the heap that
        # earlier files left behind does not count against this one (set once at the start, a
        # file near the bound passed or failed by what had run before it)
        vm = int(next(l for l in open("/proc/self/status") if l.startswith("VmSize")).split()[1]) * 1024
        resource.setrlimit(resource.RLIMIT_AS, (vm + EXTRA_BYTES, resource.RLIM_INFINITY))
        out = {}
        print(json.dumps({"started": path}), flush=True)
        out["read"], mesh = _step(lambda: lisse.read(path))
        buf, err = io.StringIO(), io.StringIO()

        def info():
            with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
                status = cli(["info", path])
            if "Traceback" in err.getvalue():
                raise AssertionError("traceback: " + err.getvalue()[-300:])
            return status
        out["info"], status = _step(info)
        out["info_status"] = status
        if mesh is not None:
            out["summary"] = _summary(mesh)
            out["subdivide"], _ = _step(lambda: lisse.subdivide(mesh, levels=3))
            surf_step, surf = _step(lambda: lisse.SubdivisionSurface(mesh))
            if surf is None:
                out["limit_points"] = out["tessellate"] = surf_step
            else:
                out["limit_points"], _ = _step(lambda: surf.limit_points())
                out["tessellate"], _ = _step(lambda: surf.tessellate(4))
        out["rss_mb"] = _peak_mb()
        print(json.dumps(out), flush=True)


def _peak_mb():
    """This process's peak resident memory (VmHWM: ru_maxrss would also count, across exec, the
    high-water mark of the process that spawned the worker)."""
    try:
        with open("/proc/self/status") as f:
            return next(int(l.split()[1]) / 1024 for l in f if l.startswith("VmHWM:"))
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


class Battery:
    """A worker process fed one path at a time; restarted after a crash or hang."""

    def __init__(self):
        self.proc = None

    def _start(self):
        env = dict(os.environ, PYTHONWARNINGS="ignore")
        env.pop("LISSE_MEMORY_LIMIT", None)
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, bufsize=1, env=env)
        self.pending = b""

    def _readline(self, seconds):
        """The worker's next line ("" at its end), or None after `seconds` without one. Read
        from the pipe itself: a buffered readline() took the "started" line and the result line
        together when both had arrived, and select() then waited for a line already read (a fast
        file's result was reported as a hang)."""
        deadline = time.monotonic() + seconds
        fd = self.proc.stdout.fileno()
        while b"\n" not in self.pending:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                return None
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return ""
            self.pending += chunk
        line, self.pending = self.pending.split(b"\n", 1)
        return line.decode() + "\n"

    def run(self, path) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        self.proc.stdin.write(json.dumps(str(path)) + "\n")
        self.proc.stdin.flush()
        started = self._readline(120)  # the worker's imports, once
        line = self._readline(STEP_SECONDS * len(STEPS) + 1) if started else None
        if not line:
            if line == "":  # the pipe ended: the worker is exiting (reaped here, not seen running)
                try:
                    self.proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    pass
            kind = "hang" if self.proc.poll() is None else f"crash (exit {self.proc.poll()})"
            self.proc.kill()
            self.proc.wait()
            self.proc = None
            return {"fatal": kind}
        out = json.loads(line)
        if out["rss_mb"] > 512:  # a fresh worker, so each file's peak is its own
            self.close()
        return out

    def close(self):
        if self.proc is not None:
            self.proc.stdin.close()
            self.proc.wait()
            self.proc = None


def judge(name, expect, out, clean) -> list:
    """-> the findings (empty: the file passed). clean: name -> summary of the clean twins."""
    if "fatal" in out:
        return [out["fatal"]]
    bad = []
    for step in STEPS:
        if step not in out:
            continue
        kind, msg, seconds = out[step]
        if seconds > STEP_SECONDS:
            bad.append(f"{step}: {seconds:.1f} s")
        if kind == "MemoryError":
            bad.append(f"{step}: an allocation over 1 GB ({msg})")
        elif kind not in ("ok",) + LISSE_ERRORS:
            bad.append(f"{step}: {kind}: {msg}")
    if out.get("info_status") not in (0, 1):
        bad.append(f"info: exit status {out.get('info_status')}")
    read_kind, read_msg, _ = out["read"]
    if read_kind != "ok" and name not in read_msg and "." + name.rsplit(".", 1)[-1] not in read_msg:
        bad.append(f"read: the message does not name the file: {read_msg}")
    if expect == "error" and read_kind == "ok":
        bad.append(f"read: accepted a file it must refuse ({out['summary'][:2]})")
    if expect.startswith("same:"):
        twin = clean.get(expect[5:])
        if read_kind != "ok":
            bad.append(f"read: refused a valid file: {read_msg}")
        elif twin is not None and out["summary"] != twin:
            bad.append(f"read: differs from {expect[5:]}: {out['summary'][:2]} vs {twin[:2]}")
    return bad


def run_all(folder, filter_text="", log=None):
    sys.path.insert(0, str(Path(__file__).parent))
    import hostile_files
    made = hostile_files.write_all(folder)
    battery = Battery()
    results, clean = {}, {}
    try:
        for name, expect in made:
            if filter_text not in name and not name.startswith("clean"):
                continue
            results[name] = (expect, battery.run(Path(folder) / name))
            if name.startswith("clean") and "summary" in results[name][1]:
                clean[name] = results[name][1]["summary"]
    finally:
        battery.close()
    findings = {}
    for name, (expect, out) in results.items():
        bad = judge(name, expect, out, clean)
        if bad:
            findings[name] = bad
        if log:
            log(name, expect, out, bad)
    return results, findings


def main():
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--filter", default="")
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args()
    if a.worker:
        return worker()

    def log(name, expect, out, bad):
        if bad or a.verbose:
            steps = " ".join(f"{s}={out[s][0]}" for s in STEPS if s in out) or out.get("fatal")
            print(("FINDING " if bad else "ok ") + f"{name} [{expect}] {steps} "
                  f"{out.get('rss_mb', 0):.0f}MB" + (f" :: {bad}" if bad else ""), flush=True)
    with tempfile.TemporaryDirectory() as folder:
        results, findings = run_all(folder, a.filter, log)
    print(f"{len(results)} files x {len(STEPS)} entry points, {len(findings)} findings")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
