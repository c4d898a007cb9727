"""atheris target: SVG path data through lisse.svg.parse_path (the public API, whichever
implementation is behind it), then write_path and parse_path again on what it wrote.

Only ValueError (lisse's message for bad path data) is accepted; any other exception, a hang
(-timeout) or a blow-up (-rss_limit_mb) is a finding. Run by fuzz/run."""
import sys

import atheris

with atheris.instrument_imports():
    import lisse.svg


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
    lisse.svg.parse_path(again)  # what lisse writes, lisse reads back


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one)
    atheris.Fuzz()
