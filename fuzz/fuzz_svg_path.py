"""atheris target: SVG path data through lisse.svg.parse_path (the public API, whichever
implementation is behind it), then write_path and parse_path again on what it wrote, which must
give the same segments (through the flat arrays and through the Subpath / Bezier objects).

Only ValueError (lisse's message for bad path data) is accepted; any other exception, a hang
(-timeout) or a blow-up (-rss_limit_mb) is a finding. Run by fuzz/run."""
import inspect
import sys

import atheris

import lisse.svg

# atheris.instrument_imports() does nothing to modules an editable install's loader brings in
# (lisse's; "imported by a custom loader"): the target ran blind, its corpus one input of one
# byte. The functions of the Python layer are instrumented in place instead. The C++ parser
# behind them has its own coverage-guided target, fuzz_svg.
for module in (lisse.svg, lisse.curves):
    for _, obj in inspect.getmembers(module):
        if getattr(obj, "__module__", None) != module.__name__:
            continue
        functions = [obj] if inspect.isfunction(obj) else \
            [f for _, f in inspect.getmembers(obj, inspect.isfunction)] if inspect.isclass(obj) else []
        for f in functions:
            if f.__module__ == module.__name__:
                atheris.instrument_func(f)


def test_one(data: bytes) -> None:
    text = data.decode("latin-1")  # every byte string is some text; the parser sees all of it
    try:
        path = lisse.svg.parse_path(text)
    except ValueError:
        return
    try:
        again = lisse.svg.write_path(path)
    except ValueError:  # segments SVG cannot spell (documented)
        return
    # what lisse writes, lisse reads back: the same segments bit for bit (each A command is
    # written whole, with its own numbers), also through the Subpath / Bezier objects
    first = path._flat()
    objects = lisse.svg.parse_path(text)
    objects.subpaths  # (builds the objects; write_path then packs them)
    for written in (again, lisse.svg.write_path(objects)):
        back = lisse.svg.parse_path(written)._flat()
        if not all(a.shape == b.shape and (a == b).all() for a, b in zip(first, back)):
            raise AssertionError(f"write_path wrote {written!r}, which parses to other segments")


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one)
    atheris.Fuzz()
