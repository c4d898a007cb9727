"""The package's structure (issue 11): one binding convention -- every compiled function lives in
its layer's submodule `lisse._lisse.<layer>` and takes keyword arguments beyond its first few
arrays -- and a Python module graph without circles."""
from __future__ import annotations

import ast
import re
import types
from pathlib import Path

import pytest

import lisse
from lisse import _lisse

PACKAGE = Path(lisse.__file__).resolve().parent
SOURCES = sorted(PACKAGE.rglob("*.py"))
LAYERS = ("core", "mesh", "io", "subdiv", "schemes", "limit", "curves", "surfaces", "implicit")
# Every layer's bindings take keywords beyond their leading positional arguments.
KEYWORD_LAYERS = LAYERS
MAX_POSITIONAL = 3  # e.g. (mesh, faces, uv); everything after is a keyword


def _public(module):
    return {n: getattr(module, n) for n in dir(module) if not n.startswith("__")}


def test_compiled_module_top_level_is_submodules_and_exceptions():
    names = _public(_lisse)
    submodules = {n for n, v in names.items() if isinstance(v, types.ModuleType)}
    exceptions = {n for n, v in names.items()
                  if isinstance(v, type) and issubclass(v, BaseException)}
    assert set(LAYERS) <= submodules
    assert exceptions == {"TopologyError", "MemoryLimitError"}
    stray = sorted(set(names) - submodules - exceptions)
    assert not stray, f"_lisse has top-level bindings outside a layer submodule: {stray}"
    for layer in submodules:
        assert getattr(_lisse, layer).__name__ == f"lisse._lisse.{layer}"


@pytest.mark.parametrize("layer", LAYERS)
def test_submodule_names_are_not_underscored(layer):
    # they are private by living in _lisse; a leading underscore inside it says nothing more
    underscored = sorted(n for n in _public(getattr(_lisse, layer)) if n.startswith("_"))
    assert not underscored


def _positional(signature: str) -> list[str]:
    """The parameters of a nanobind signature 'def f(a: T, b: U = ..., *, c: V) -> R' that may
    be passed by position (self excluded)."""
    inside = signature[signature.index("(") + 1:]
    depth, params, current = 0, [], ""
    for ch in inside:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            if depth == 0:
                break
            depth -= 1
        if ch == "," and depth == 0:
            params.append(current.strip())
            current = ""
        else:
            current += ch
    params.append(current.strip())
    positional = []
    for p in params:
        if p in ("*", "") or p.startswith("*"):
            break
        if p == "/":
            continue
        name = p.split(":")[0].split("=")[0].strip()
        if name != "self":
            positional.append(name)
    return positional


def _callables(module):
    for name, value in _public(module).items():
        if hasattr(value, "__nb_signature__"):
            yield name, value
        elif isinstance(value, type):
            for attr in vars(value).values():
                fn = getattr(attr, "__func__", attr)  # static methods
                if hasattr(fn, "__nb_signature__") and not fn.__name__.startswith("__"):
                    yield f"{name}.{fn.__name__}", fn
            init = vars(value).get("__init__")
            if init is not None and hasattr(init, "__nb_signature__"):
                yield f"{name}.__init__", init


@pytest.mark.parametrize("layer", KEYWORD_LAYERS)
def test_bindings_take_keywords(layer):
    crowded = []
    seen = 0
    for name, fn in _callables(getattr(_lisse, layer)):
        for signature, *_ in fn.__nb_signature__:
            seen += 1
            if len(_positional(signature)) > MAX_POSITIONAL:
                crowded.append(f"{name}: {signature}")
    assert seen, f"no bindings found in _lisse.{layer}"
    assert not crowded, "positional beyond the leading arrays:\n" + "\n".join(crowded)


def test_positional_parser_on_known_signatures():
    assert _positional("def f(mesh: M, faces: A, *, scheme: str) -> X") == ["mesh", "faces"]
    assert _positional("def f(self, values: ndarray[dtype=float64], out: A | None = None) -> X") \
        == ["values", "out"]
    assert _positional("def f(a: tuple[int, int], b: int = 0, /, c: int = 1)") == ["a", "b", "c"]


def test_package_calls_no_underscored_binding():
    bad = []
    for path in SOURCES:
        text = path.read_text(encoding="utf-8")
        for m in re.finditer(r"\b_lisse\.(\w+)", text):
            name = m.group(1)
            if name.startswith("_") or name not in {*LAYERS, "TopologyError", "MemoryLimitError"}:
                line = text.count("\n", 0, m.start()) + 1
                bad.append(f"{path.relative_to(PACKAGE)}:{line}: _lisse.{name}")
        for m in re.finditer(r"from \.+_lisse import ([^\n]+)", text):
            bad += [f"{path.relative_to(PACKAGE)}: from _lisse import {n.strip()}"
                    for n in m.group(1).split(",") if n.strip().startswith("_")]
    assert not bad, "\n".join(bad)


def _module_name(path: Path) -> tuple[str, list[str]]:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return ".".join(parts), parts
    return ".".join(parts), parts[:-1]


MODULES = {_module_name(p)[0]: p for p in SOURCES}


def _imports(path: Path, deferred: bool = False) -> set[str]:
    """The package modules `path` imports when it is imported (module level, including if / try
    blocks; imports inside functions run later and cannot close a circle at import time), or
    with deferred=True also those its functions import (a circle there is still a tangle: two
    modules that each need the other)."""
    _, package = _module_name(path)
    known = set(MODULES) | {"lisse._lisse"}
    out = set()

    def visit(statements):
        for n in statements:
            if isinstance(n, ast.Import):
                out.update(a.name for a in n.names)
            elif isinstance(n, ast.ImportFrom):
                if n.level:
                    base = package[:len(package) - n.level + 1] + ([n.module] if n.module else [])
                    base = ".".join(base)
                else:
                    base = n.module
                names = [f"{base}.{a.name}" for a in n.names]
                out.update(x for x in names if x in known)
                if not all(x in known for x in names):  # names from the module itself
                    out.add(base)
            elif isinstance(n, (ast.If, ast.Try)):
                visit(n.body)
                visit(n.orelse)
                for h in getattr(n, "handlers", []):
                    visit(h.body)
                visit(getattr(n, "finalbody", []))

    tree = ast.parse(path.read_text(encoding="utf-8"))
    visit([n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
          if deferred else tree.body)
    return {x for x in out if x in MODULES} - {_module_name(path)[0]}


GRAPH = {name: _imports(path) for name, path in MODULES.items()}
ALL_IMPORTS = {name: _imports(path, deferred=True) for name, path in MODULES.items()}


def _cycle(graph):
    """One import circle as a list of modules, or None."""
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in sorted(graph[m]):
            if state.get(t) == "open":
                return stack[stack.index(t):] + [t]
            if t not in state:
                found = visit(t)
                if found:
                    return found
        stack.pop()
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_import_graph_has_no_circles():
    assert len(GRAPH) > 20 and "lisse.limit" in GRAPH
    circle = _cycle(GRAPH)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_no_circles_through_imports_inside_functions_either():
    # e.g. the CLI's subcommands live in their layers (limit, implicit) and the CLI imports
    # them: what they share with it (batch dispatch, error lines, atomic writes) lives below both
    assert "lisse.batch" in ALL_IMPORTS["lisse.limit"] and "lisse.files" in ALL_IMPORTS["lisse.implicit"]
    circle = _cycle(ALL_IMPORTS)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_cycle_finder_finds_circles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_known_edges_are_seen():
    # the limit surface builds on subdivision, never the other way round
    assert "lisse.subdivision" in GRAPH["lisse.limit"]
    assert "lisse.limit" not in GRAPH["lisse.subdivision"]
    assert "lisse.curves" in GRAPH["lisse.surfaces"]
