"""Many files, many processes: `lisse subdivide in/*.obj -o out/ --jobs N` (and convert, limit)
runs one command per file, each independent, on a process pool. A file that fails is reported by
name and the others go on; the exit status is non-zero if any failed.

The same from Python, with a pool or Dask (Meshes pickle, so they travel both ways)::

    refine = functools.partial(lisse.subdivide, levels=2)
    with ProcessPoolExecutor() as pool:
        fine = list(pool.map(refine, pool.map(lisse.read, paths)))

    import dask.bag as db
    fine = db.from_sequence(paths).map(lisse.read).map(refine).compute(scheduler="processes")
"""
from __future__ import annotations

import concurrent.futures
import copy
import multiprocessing
import os
from pathlib import Path


def add_batch_arguments(parser) -> None:
    parser.add_argument("--jobs", "-j", type=int, default=1,
                        help="files processed at once, one process each (batch mode)")


def is_batch(inputs, output) -> bool:
    """More than one input, or an output that names a folder (existing, or ending in '/')."""
    return len(inputs) > 1 or output.endswith(("/", os.sep)) or os.path.isdir(output)


def output_path(folder, source, extension=None) -> str:
    """folder/<source's stem><extension, default the source's own>."""
    src = Path(source)
    ext = extension if extension else src.suffix
    if not ext.startswith("."):
        ext = "." + ext
    return str(Path(folder) / (src.stem + ext))


def _run_one(run, args) -> tuple[int, str]:
    """One file in a worker: (status, what to print). Never raises, so one bad file cannot
    stop the batch."""
    import io
    import contextlib
    import warnings

    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), warnings.catch_warnings():
            warnings.simplefilter("default")
            status = run(args)
        return status, out.getvalue().rstrip("\n")
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - any failure is this file's, reported by name
        from .cli import _REPORTED, _message
        if isinstance(exc, _REPORTED):  # lisse's words, one line, as the single-file command
            return 1, f"{args.input}: error: {_message(exc, args)}"
        return 1, f"{args.input}: error: {type(exc).__name__}: {exc}"


def run_batch(run, args, inputs, folder, extension=None, stderr=None,
              start_method: str = "forkserver") -> int:
    """Runs `run(args)` for every input with args.input / args.output set per file (outputs in
    `folder`), on args.jobs processes. start_method: 'forkserver' (workers forked from a clean
    server that imported lisse once) wherever this process may already have run kernels, whose
    thread pools (TBB) a plain fork would copy half-alive; 'fork' (no start-up cost) only from a
    process that has run none, such as the `lisse` command itself. Prints each file's line in input order; failures go to
    stderr. Returns 0 when every file succeeded, else 1."""
    import sys

    stderr = stderr or sys.stderr
    jobs = getattr(args, "jobs", 1)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"--jobs: expected a positive integer, got {jobs!r}")
    names = [output_path(folder, i, extension) for i in inputs]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ValueError(f"two inputs would both write {dup}; give them different names")
    os.makedirs(folder, exist_ok=True)
    tasks = []
    for source, target in zip(inputs, names):
        a = copy.copy(args)
        a.input, a.output = source, target
        tasks.append(a)
    if jobs == 1 or len(tasks) == 1:
        results = [_run_one(run, a) for a in tasks]
    else:
        context = multiprocessing.get_context(start_method)
        if start_method == "forkserver":
            context.set_forkserver_preload(["lisse"])  # imported once, in the server
        with concurrent.futures.ProcessPoolExecutor(min(jobs, len(tasks)), mp_context=context) as pool:
            results = list(pool.map(_run_one, [run] * len(tasks), tasks))
    failed = 0
    for (status, text), source in zip(results, inputs):
        if status:
            failed += 1
            print(text or f"{source}: failed", file=stderr)
        elif text:
            print(text)
    if failed:
        print(f"{failed} of {len(inputs)} files failed", file=stderr)
    return 1 if failed else 0
