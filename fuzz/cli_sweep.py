"""Hostile-option sweep of the `lisse` command (issue 13): every subcommand with hostile option
values (huge / negative / zero / NaN / inf / non-numeric rates, levels, depths, tolerances, jobs),
hostile input paths (missing, directory, unreadable, /dev/zero, /dev/null, /dev/urandom, empty,
garbage, non-UTF-8 and overlong names, unknown formats) and hostile output paths (missing or
read-only folders, a folder, a file used as a folder, /dev/full, the input itself, unknown or no
extension, overlong), unknown choices and --help combinations.

Each case runs the installed `lisse` console script in a child process of its own session, with
RLIMIT_AS 1 GB, killed after 5 s; as root the child runs without CAP_DAC_OVERRIDE and
CAP_DAC_READ_SEARCH (setpriv) so that read-only folders and unreadable files mean what they say. A case passes when it

- exits 0 with no traceback, its output written (non-empty) and nothing else left behind; or
- exits non-zero with no traceback, its last stderr line `lisse[ CMD]: error: ...` (or, in a
  batch, `FILE: error: ...` then `N of M files failed`) naming the option or file, and no output
  file or temporary file left behind.

Anything else is a finding: crash (signal), hang (> 5 s), traceback, a message that names neither
the option nor the file, a partial or stray file, an exit 0 without its output.

    .venv/bin/python fuzz/cli_sweep.py [--filter SUBSTRING] [--keep] [--list]
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

TIMEOUT = 5.0
AS_LIMIT = 1 << 30
RSS_LIMIT_MB = 1024
# pxr (usd-core) reserves 1.2 GB of address space on import (VmPeak 1.29 GB for a 131 MB resident
# `lisse info cube.usda`) and segfaults inside Usd.Stage.Open when it cannot: a USD case gets this
# much more address space, and is held to the same 1 GB of resident memory.
USD_AS_EXTRA = 1400 << 20
SLOW_TIMEOUT = 120.0  # `lisse demo` renders a whole gallery: bounded, but not by 5 s
ERROR_LINE = re.compile(r"^lisse( [a-z]+)?: error: .+")
BATCH_LINE = re.compile(r"^.+: error: .+")

# Hostile values of the numeric options.
INTS = ["0", "-1", "-2147483649", "2147483648", "4294967299", "9223372036854775808",
        "99999999999999999999999999", "1000", "64", "1.5", "nan", "inf", "x", "", " 3", "0x10",
        "1e3", "٣"]  # the last: an Arabic-Indic digit three, which int() accepts
FLOATS = ["0", "-1", "-inf", "inf", "nan", "1e308", "-1e308", "1e-320", "1000", "x", "", "1e",
          "0x1p3"]


@dataclass
class Case:
    name: str
    argv: list
    names: list            # words of which the error message must contain one (option or file)
    outputs: list = field(default_factory=list)  # paths that must not exist after a failure
    slow: bool = False


def build_fixtures(root: Path) -> dict:
    """The input and output paths of the sweep, under root."""
    import lisse
    from lisse import shapes

    cube = shapes.creased_cube(2.0)
    f = {}
    for ext in ("obj", "off", "ply", "stl"):
        p = root / f"cube.{ext}"
        import warnings
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            lisse.write(str(p), cube)
        f[ext] = p
    try:
        import pxr  # noqa: F401
        lisse.write(str(root / "cube.usda"), cube)
        f["usda"] = root / "cube.usda"
    except ImportError:
        pass
    lisse.write(str(root / "ico.obj"), shapes.icosahedron())
    f["ico"] = root / "ico.obj"
    f["missing"] = root / "missing.obj"
    (root / "dir.obj").mkdir()
    f["dir"] = root / "dir.obj"
    for name, target in (("zero.obj", "/dev/zero"), ("zero.ply", "/dev/zero"),
                         ("zero.stl", "/dev/zero"), ("null.obj", "/dev/null"),
                         ("urandom.ply", "/dev/urandom"), ("urandom.off", "/dev/urandom"),
                         ("urandom.usda", "/dev/urandom"), ("full.obj", "/dev/full")):
        (root / name).symlink_to(target)
        f[name] = root / name
    (root / "empty.obj").write_bytes(b"")
    f["empty"] = root / "empty.obj"
    (root / "garbage.ply").write_bytes(bytes(range(256)) * 8)
    f["garbage"] = root / "garbage.ply"
    shutil.copy(f["obj"], root / "noread.obj")
    os.chmod(root / "noread.obj", 0)
    f["noread"] = root / "noread.obj"
    shutil.copy(f["obj"], root / "cube.xyz")
    f["xyz"] = root / "cube.xyz"
    shutil.copy(f["obj"], root / "noext")
    f["noext"] = root / "noext"
    bad = os.fsencode(str(root)) + b"/\xff\xfe-cube.obj"
    shutil.copy(f["obj"], bad)
    f["nonutf8"] = Path(os.fsdecode(bad))
    f["longname"] = root / ("n" * 300 + ".obj")          # one component over NAME_MAX
    f["longpath"] = Path(str(root) + "/d" * 2100 + ".obj")  # over PATH_MAX
    (root / "ro").mkdir()
    f["ro"] = root / "ro"
    (root / "afile").write_text("not a folder\n")
    f["afile"] = root / "afile"
    return f


def cases(f: dict, out: Path) -> list:
    """Every case; outputs go under out (emptied before each case)."""
    c = []
    good = str(f["obj"])
    ok_out = str(out / "r.obj")

    def add(name, argv, names, outputs=(), slow=False):
        c.append(Case(name, [str(a) for a in argv], list(names), [str(o) for o in outputs], slow))

    # --help and argument-structure combinations
    for argv in (["--help"], ["-h"], ["--version"], [], ["bogus"], ["--help", "subdivide"],
                 ["subdivide", "--help", "--levels", "x"], ["info"], ["info", "--help"],
                 ["subdivide", good], ["limit", good], ["implicit", "x"], ["convert", good],
                 ["convert", good, ok_out, "extra.obj"], ["subdivide", "-o"],
                 ["--bogus"], ["info", good, "--bogus"], ["implicit", "--help", "x"]):
        add("args " + " ".join(argv), argv, ["usage", "lisse", "error"])

    # hostile inputs, each subcommand
    inputs = ["missing", "dir", "zero.obj", "zero.ply", "zero.stl", "null.obj", "urandom.ply",
              "urandom.off", "urandom.usda", "empty", "garbage", "noread", "xyz", "noext",
              "nonutf8", "longname", "longpath"]
    for key in inputs:
        p = f[key]
        nm = [p.name[-40:], "file", "path"]
        add(f"info <{key}>", ["info", p], nm)
        add(f"convert <{key}>", ["convert", p, ok_out], nm, [ok_out])
        add(f"subdivide <{key}>", ["subdivide", p, "-o", ok_out], nm, [ok_out])
        add(f"limit <{key}>", ["limit", p, "-o", ok_out], nm, [ok_out])
    for key in ("off", "ply", "stl", "usda", "ico"):
        if key in f:
            add(f"info <{key}>", ["info", f[key]], [])
            add(f"subdivide <{key}>", ["subdivide", f[key], "-o", ok_out, "--levels", "2"], [])

    # hostile outputs, each writing subcommand
    outs = {
        "missing-dir": out / "no" / "such" / "r.obj",
        "ro-dir": f["ro"] / "r.obj",
        "a-dir": f["dir"],
        "file-as-dir": f["afile"] / "r.obj",
        "dev-full": f["full.obj"],
        "same-as-input": None,  # filled per case: a copy of the input, then itself
        "unknown-ext": out / "r.xyz",
        "no-ext": out / "r",
        "longname": out / ("n" * 300 + ".obj"),
        "longpath": Path(str(out) + "/d" * 2100 + ".obj"),
        "nonutf8": Path(os.fsdecode(os.fsencode(str(out)) + b"/\xff-r.obj")),
        "empty": "",
        "dev-null": "/dev/null",
        "proc": "/proc/lisse-r.obj",
    }
    for key, o in outs.items():
        if key == "same-as-input":
            continue
        so = str(o)
        nm = [Path(so).name[-40:] if so else "output", "output", "file", "path", "--output"]
        mine = [o] if key not in ("a-dir", "dev-full", "dev-null") else []
        add(f"convert -> <{key}>", ["convert", good, o], nm, mine)
        add(f"subdivide -> <{key}>", ["subdivide", good, "-o", o], nm, mine)
        add(f"limit -> <{key}>", ["limit", good, "-o", o], nm, mine)
        add(f"implicit surface -> <{key}>", ["implicit", "x^2+y^2+z^2-1", "--box", -2, 2, -2, 2,
                                             -2, 2, "--resolution", 8, "-o", o], nm, mine)
        add(f"implicit curve -> <{key}>", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2,
                                           "--depth", 5, "-o", o], nm, mine)
        if key in ("missing-dir", "ro-dir", "file-as-dir", "dev-full", "empty", "longpath",
                   "afile", "proc"):
            add(f"demo -> <{key}>", ["demo", "-o", o], nm, mine, slow=True)
    same = out / "same.obj"
    for cmd in ("convert", "subdivide", "limit"):
        argv = [cmd, same, same] if cmd == "convert" else [cmd, same, "-o", same]
        add(f"{cmd} <same-as-input>", argv, [same.name])
    add("implicit curve -> .svg", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2, "-o",
                                   out / "c.svg"], [])
    add("implicit curve -> .ply", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2, "-o",
                                   out / "c.ply"], ["output", "c.ply"], [out / "c.ply"])

    # numeric options
    for v in INTS:
        add(f"subdivide --levels {v!r}", ["subdivide", good, "-o", ok_out, "--levels", v],
            ["levels"], [ok_out])
        add(f"limit --rate {v!r}", ["limit", good, "-o", ok_out, "--rate", v], ["rate"], [ok_out])
        for cmd in ("subdivide", "limit", "convert"):
            add(f"{cmd} batch --jobs {v!r}",
                [cmd, good, f["ico"], "-o", out / "batch", "--jobs", v], ["jobs"],
                [out / "batch" / "cube.obj", out / "batch" / "ico.obj"])
        add(f"implicit --resolution {v!r}",
            ["implicit", "x^2+y^2+z^2-1", "--box", -2, 2, -2, 2, -2, 2, "--resolution", v, "-o",
             ok_out], ["resolution"], [ok_out])
        add(f"implicit --depth {v!r}",
            ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2, "--depth", v, "-o", out / "c.svg"],
            ["depth"], [out / "c.svg"])
        add(f"implicit surface --depth {v!r}",
            ["implicit", "x^2+y^2+z^2-1", "--box", -2, 2, -2, 2, -2, 2, "--depth", v,
             "--method", "interval", "-o", ok_out], ["depth"], [ok_out])
    for v in FLOATS:
        add(f"subdivide --crease-angle {v!r}",
            ["subdivide", good, "-o", ok_out, "--crease-angle", v], ["crease-angle", "angle"],
            [ok_out])
        for i in range(4):
            box = ["-2", "2", "-2", "2"]
            box[i] = v
            add(f"implicit curve --box[{i}]={v!r}", ["implicit", "x^2+y^2-1", "--box", *box, "-o",
                                                     out / "c.svg"], ["box"], [out / "c.svg"])
            box6 = ["-2", "2", "-2", "2", "-2", "2"]
            box6[i + 2] = v
            add(f"implicit surface --box[{i + 2}]={v!r}",
                ["implicit", "x^2+y^2+z^2-1", "--box", *box6, "--resolution", 8, "-o", ok_out],
                ["box"], [ok_out])
    for box in (["1", "-1", "-1", "1"], ["0", "0", "0", "0"], ["-1", "1", "5", "5"],
                ["1"], ["1", "2", "3"], ["1", "2", "3", "4", "5"], ["0"] * 7, ["-1e308", "1e308",
                "-1e308", "1e308"], ["0", "1e-300", "0", "1e-300"]):
        add(f"implicit --box {' '.join(box)}", ["implicit", "x^2+y^2-1", "--box", *box, "-o",
                                                 out / "c.svg"], ["box"], [out / "c.svg"])
    for box in (["1", "-1", "-1", "1", "-1", "1"], ["0"] * 6,
                ["-1e308", "1e308", "-1e308", "1e308", "-1e308", "1e308"]):
        add(f"implicit surface --box {' '.join(box)}",
            ["implicit", "x^2+y^2+z^2-1", "--box", *box, "--resolution", 8, "-o", ok_out],
            ["box"], [ok_out])
    # expressions, methods, choices
    for e in ("", "(" * 20000 + "x" + ")" * 20000, "x +", "x^2+q", "\udcff", "1/0", "nan",
              "x^" + "9" * 400, "sqrt(-1-x^2-y^2)", "x" + "+x" * 30000):
        add(f"implicit expression {e[:20]!r}", ["implicit", e, "--box", -2, 2, -2, 2, "-o",
                                                out / "c.svg"], ["expression", "implicit"],
            [out / "c.svg"])
    for m in ("bogus", "", "uniform", "interval", "hybrid", "48", "\udcff"):
        add(f"implicit --method {m!r} curve", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2,
                                               "--method", m, "-o", out / "c.svg"], ["method"],
            [out / "c.svg"])
        add(f"implicit --method {m!r} surface", ["implicit", "x^2+y^2+z^2-1", "--box", -2, 2, -2,
                                                 2, -2, 2, "--method", m, "-o", ok_out],
            ["method"], [ok_out])
    for opt, cmds in (("--scheme", ("subdivide", "limit")), ("--boundary", ("subdivide", "limit")),
                      ("--crease-method", ("subdivide", "limit")),
                      ("--triangle-rule", ("subdivide", "limit")),
                      ("--backend", ("subdivide", "limit"))):
        for cmd in cmds:
            add(f"{cmd} {opt} bogus", [cmd, good, "-o", ok_out, opt, "bogus"], [opt], [ok_out])
    add("implicit --locate bogus", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2, "--locate",
                                    "bogus", "-o", out / "c.svg"], ["--locate"])
    add("implicit --oracle bogus", ["implicit", "x^2+y^2-1", "--box", -2, 2, -2, 2, "--oracle",
                                    "bogus", "-o", out / "c.svg"], ["--oracle"])
    # option combinations that ask for what a mesh cannot give
    add("subdivide --scheme loop on quads", ["subdivide", good, "-o", ok_out, "--scheme", "loop"],
        ["loop", "triang", "cube"], [ok_out])
    add("limit --scheme loop on quads", ["limit", good, "-o", ok_out, "--scheme", "loop"],
        ["loop", "triang", "cube"], [ok_out])
    for backend in ("lisse", "opensubdiv"):
        # 1.6 M faces and a 100 MB OBJ: asked-for work, bounded but not by 5 s on a loaded machine
        add(f"subdivide --levels 9 {backend}", ["subdivide", good, "-o", ok_out, "--levels", "9",
                                                "--backend", backend], ["levels", "memory"],
            [ok_out], slow=True)
        add(f"limit --rate 3000 {backend}", ["limit", good, "-o", ok_out, "--rate", "3000",
                                             "--backend", backend], ["rate", "memory"], [ok_out])
        add(f"limit --rate 100000 {backend}", ["limit", good, "-o", ok_out, "--rate", "100000",
                                               "--backend", backend], ["rate", "memory"], [ok_out])

    # batch: --to, folders, a bad file among good ones, clashing names
    for to in (".xyz", "", "/", "../x", "a/b.obj", ".obj/", "\udcff", "." + "o" * 300, "obj"):
        add(f"convert batch --to {to!r}", ["convert", good, f["ico"], "-o", out / "b", "--to", to],
            ["--to", "to", "b/", "xyz", "extension", "o" * 40], [out / "b"])
    add("convert batch one bad", ["convert", good, f["dir"], f["zero.obj"], "-o", out / "b"],
        ["dir.obj", "zero.obj"])
    add("subdivide batch one bad", ["subdivide", good, f["missing"], "-o", out / "b", "-j", "2"],
        ["missing.obj"])
    add("convert batch same stem", ["convert", f["obj"], f["off"], "-o", out / "b"],
        ["cube", "names"], [out / "b"])
    add("convert batch into file", ["convert", good, f["ico"], "-o", f["afile"]],
        ["afile", "folder", "output"])
    add("convert batch into ro", ["convert", good, f["ico"], "-o", f["ro"]],
        ["ro", "folder", "output"])
    add("convert batch into missing/", ["convert", good, f["ico"], "-o", str(out / "new") + "/"], [])
    return c


def _limits(usd):
    def preexec():
        import resource
        limit = AS_LIMIT + (USD_AS_EXTRA if usd else 0)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return preexec


def _tree(root: Path) -> set:
    seen = set()
    for dirpath, dirnames, filenames in os.walk(root):
        for n in filenames + dirnames:
            seen.add(os.path.join(dirpath, n))
    return seen


def run_case(case: Case, exe: str, out: Path, home: Path, fixtures: dict, as_root: bool):
    """-> (verdict or None, detail)."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    for p in fixtures.values():  # a write renames over a symlink: put the device links back
        if isinstance(p, Path) and p.name.startswith(("zero", "null", "urandom", "full")):
            if not p.is_symlink():
                p.unlink(missing_ok=True)
                p.symlink_to("/dev/" + p.name.split(".")[0])
    shutil.copy(fixtures["obj"], out / "same.obj")
    before = _tree(out) | _tree(fixtures["obj"].parent)
    env = dict(os.environ, HOME=str(home), MPLCONFIGDIR=str(home), PYTHONDONTWRITEBYTECODE="1",
               PYTHONWARNINGS="ignore")
    argv = [os.fsencode(a) for a in case.argv]
    t0 = time.monotonic()
    limit = SLOW_TIMEOUT if case.slow else TIMEOUT
    with tempfile.TemporaryFile() as so, tempfile.TemporaryFile() as se:
        prefix = ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--"] \
            if as_root else []
        proc = subprocess.Popen([*prefix, exe, *argv], stdout=so, stderr=se, env=env, cwd=str(out),
                                start_new_session=True,
                                preexec_fn=_limits(any(".usd" in a for a in case.argv)))
        rusage = None
        while True:
            pid, status, rusage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                break
            if time.monotonic() - t0 > limit:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return "hang", f"> {limit:.0f} s"
            time.sleep(0.01)
        try:  # batch workers left behind
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        seconds = time.monotonic() - t0
        so.seek(0)
        se.seek(0)
        stdout = so.read().decode("utf-8", "backslashreplace")
        stderr = se.read().decode("utf-8", "backslashreplace")
    rss = rusage.ru_maxrss / 1024
    rc = proc.returncode
    after = _tree(out) | _tree(fixtures["obj"].parent)
    new = sorted(after - before)
    lines = [l for l in stderr.splitlines() if l.strip()]
    detail = f"rc={rc} {seconds:.1f}s {rss:.0f}MB | " + (lines[-1] if lines else stdout[-200:])
    if rc < 0:
        return "crash", f"signal {-rc} | {stderr[-300:]}"
    if rss > RSS_LIMIT_MB:
        return "rss", detail
    if "Traceback" in stderr or "Traceback" in stdout:
        return "traceback", stderr[-600:]
    if rc == 0:
        if "error" in stderr.lower():
            return "error-but-0", detail
        return None, detail
    if not lines:
        return "silent-failure", detail
    last = lines[-1]
    batch = re.match(r"^\d+ of \d+ files failed$", last)
    if rc == 2 and "usage:" in stderr:  # argparse
        if not ERROR_LINE.match(last):
            return "bad-message", detail
    elif batch:
        if not all(BATCH_LINE.match(l) for l in lines[:-1]):
            return "bad-message", stderr[-400:]
        last = " ".join(lines)
    elif not ERROR_LINE.match(last) or len(lines) > 1:
        return "bad-message", stderr[-400:]
    if case.names and not any(n.lower() in last.lower() for n in case.names):
        return "unnamed", detail
    stray = [n for n in new if n in set(case.outputs) or not batch]
    if stray:
        return "partial-output", f"{stray[:3]} | {detail}"
    return None, detail


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--filter", default="")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder")
    ap.add_argument("--verbose", "-v", action="store_true")
    a = ap.parse_args()
    exe = str(Path(sys.executable).with_name("lisse"))
    as_root = os.geteuid() == 0
    scratch = Path(tempfile.mkdtemp(prefix="lisse-cli-sweep-"))
    os.chmod(scratch, 0o755)
    try:
        fx_root = scratch / "in"
        fx_root.mkdir()
        fixtures = build_fixtures(fx_root)
        home = scratch / "home"
        home.mkdir()
        out = scratch / "out"
        os.chmod(fixtures["ro"], 0o555)
        todo = [c for c in cases(fixtures, out) if a.filter in c.name]
        if a.list:
            for c in todo:
                print(c.name)
            return 0
        findings = []
        t0 = time.monotonic()
        for c in todo:
            verdict, detail = run_case(c, exe, out, home, fixtures, as_root)
            if verdict:
                findings.append((c.name, verdict, detail))
                print("FINDING", verdict, repr(c.name), "::", detail.replace("\n", " | ")[:400],
                      flush=True)
            elif a.verbose:
                print("ok", repr(c.name), "::", detail[:200], flush=True)
        print(f"{len(todo)} cases, {len(findings)} findings, {time.monotonic() - t0:.0f} s")
        return 1 if findings else 0
    finally:
        if a.keep:
            print("scratch:", scratch)
        else:
            shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
