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
    for source, target in zip(inputs, names):
        # `lisse subdivide *.obj -o .` wrote each result over its own input (the input lost)
        if _same_file(source, target):
            raise ValueError(f"{source}: its output {target} is the input itself; pick another "
                             f"output folder or --to")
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


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):  # either missing (reported per file), or not a path
        return False


def _batch_or_one(args) -> int:
    """One file as before, or (several inputs, or -o a folder) one run per file on --jobs
    processes."""
    inputs, output = list(args.input), args.output
    if args.command == "convert" and output is None:  # the classic `lisse convert IN OUT`
        if len(inputs) != 2:
            raise ValueError("convert: give INPUT OUTPUT, or inputs and -o FOLDER")
        inputs, output = inputs[:1], inputs[1]
    if not is_batch(inputs, output):
        args.input, args.output = inputs[0], output
        return args.run_one(args)
    _check_extension(getattr(args, "to", None))  # before the output folder is made
    return run_batch(args.run_one, args, inputs, output, getattr(args, "to", None),
                     start_method=args.start_method)


MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl", ".usd", ".usda", ".usdc")


def _check_extension(to) -> None:
    """--to: one of the formats lisse writes, with or without its dot; nothing else (a path
    separator would write outside the output folder)."""
    if to is None or to == "":
        return
    ext = to if to.startswith(".") else "." + to
    if ext.lower() not in MESH_EXTENSIONS:
        raise ValueError(f"--to: unknown format {to!r}; accepted: " + ", ".join(MESH_EXTENSIONS))


# What lisse raises for bad input, files and resources: a one-line message, never a traceback.
# (Anything else is a bug and keeps its traceback.) The CLI's main reports with these too; they
# live here, with the dispatch above, so that neither this module nor the subcommands that live
# in their layers (limit, implicit) import the CLI that imports them.
_REPORTED = (OSError, ValueError, TypeError, IndexError, OverflowError, RuntimeError, MemoryError,
             RecursionError)


def _message(exc, args) -> str:
    """The one line `lisse CMD: error: ...` prints: the exception's own words, which name the
    file or argument, with what Python's generic errors leave out added."""
    from .memory import MemoryLimitError
    text = " ".join(str(exc).split())  # one line, whatever the message held
    source = getattr(args, "input", None) or getattr(args, "file", None)
    if isinstance(source, list):
        source = source[0] if len(source) == 1 else None
    if isinstance(exc, MemoryError) and not isinstance(exc, MemoryLimitError):
        # an allocation the memory limit allowed but the system refused (std::bad_alloc)
        where = f" while working on {source}" if source else ""
        return f"out of memory{where} ({text or 'MemoryError'}); ask for less (--levels, --rate, " \
               f"--resolution) or set LISSE_MEMORY_LIMIT"
    if isinstance(exc, RecursionError):
        return f"{source or args.command}: input nested too deeply to process"
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        # Python's own "[Errno 13] Permission denied: 'x'" becomes "x: permission denied"
        import os
        return f"{os.fsdecode(exc.filename)}: {exc.strerror[0].lower()}{exc.strerror[1:]}"
    return text or type(exc).__name__
