"""Makes the stubs nanobind's stubgen wrote for the module `_lisse` (loaded on its own from the
build folder) name it where it is installed, `lisse._lisse`: `import _lisse.mesh` and
`_lisse.mesh.Mesh` become `import lisse._lisse.mesh` and `lisse._lisse.mesh.Mesh`, and the
package stub imports its submodules relatively. Idempotent (run after every stub build).

usage: package_stubs.py STUB_FOLDER   (the folder holding __init__.pyi and <layer>.pyi)"""
import pathlib
import re
import sys

BARE = re.compile(r"(?<![\w.])_lisse\b")

for path in sorted(pathlib.Path(sys.argv[1]).glob("*.pyi")):
    text = path.read_text(encoding="utf-8")
    fixed = text.replace("from _lisse import (", "from . import (")
    fixed = BARE.sub("lisse._lisse", fixed)
    if fixed != text:
        path.write_text(fixed, encoding="utf-8")
