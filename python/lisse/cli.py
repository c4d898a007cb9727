"""The `lisse` command: info, convert, subdivide, demo."""
from __future__ import annotations

import argparse
import re
import sys
import warnings

import numpy as np

from . import __version__
from .batch import _REPORTED, _batch_or_one, _message, add_batch_arguments


def _info(args) -> int:
    import lisse

    m = lisse.read(args.file)
    sizes = np.asarray(m.face_sizes)
    kinds, counts = np.unique(sizes, return_counts=True)
    sharp = np.asarray(m.edge_sharpness)
    corners = np.asarray(m.vertex_sharpness)
    nm_edges, nm_verts = m.non_manifold_edges(), m.non_manifold_vertices()
    manifold = not len(nm_edges) and not len(nm_verts)
    try:  # boundary loops and genus need half-edges, which a non-manifold mesh may not have
        loops, genus = m.boundary_loops, str(m.genus)
    except lisse.TopologyError as exc:
        loops, genus = None, f"undefined ({exc})"

    def listed(ids):
        ids = np.asarray(ids)
        return "" if not len(ids) else "  (" + ", ".join(str(i) for i in ids[:8]) + (
            ", ..." if len(ids) > 8 else "") + ")"

    if loops is None:
        loop_line = "boundary loops  undefined (non-manifold)"
    else:
        loop_line = f"boundary loops  {len(loops)}" + (
            f"  (lengths {', '.join(str(len(l)) for l in loops[:8])}"
            + (", ..." if len(loops) > 8 else "") + ")" if loops else "")
    lines = [
        f"file            {args.file}",
        f"vertices        {m.n_vertices}",
        f"faces           {m.n_faces}  ("
        + ", ".join(f"{c} with {k} sides" for k, c in zip(kinds, counts)) + ")",
        f"edges           {m.n_edges}",
        loop_line,
        f"closed          {m.is_closed}",
        f"manifold        {manifold}",
        f"non-manifold    {len(nm_edges)} edges{listed(nm_edges)}, "
        f"{len(nm_verts)} vertices{listed(nm_verts)}",
        f"components      {m.n_components}",
        f"euler char.     {m.euler_characteristic}",
        f"genus           {genus}",
        f"creases         {int((sharp > 0).sum())} edges"
        + (f"  (sharpness {sharp[sharp > 0].min():g} .. {sharp.max():g}, "
           f"{int((sharp >= 10).sum())} infinite)" if (sharp > 0).any() else ""),
        f"corners         {int((corners > 0).sum())} vertices",
        f"holes           {int(np.asarray(m.holes).sum())} faces",
        f"uv              {'none' if m.uv is None else f'{len(m.uv)} values'}",
        f"tags            boundary={m.boundary} crease_method={m.crease_method} "
        f"triangle_rule={m.triangle_rule}" + (f" scheme={m.scheme}" if m.scheme else ""),
    ]
    print("\n".join(lines))
    return 0


def _convert(args) -> int:
    import lisse

    lisse.write(args.output, lisse.read(args.input), binary=args.binary)
    return 0


def _scheme_of(args, mesh) -> str:
    """--scheme, else the file's own (USD's subdivisionScheme), else Catmull-Clark."""
    from .subdivision import scheme_of

    if args.scheme is None and mesh.scheme == "none":
        raise ValueError(f"{args.input}: the file's subdivisionScheme is 'none' (plain polygons); "
                         f"pass --scheme to subdivide it anyway")
    return scheme_of(mesh, args.scheme)


def _subdivide(args) -> int:
    import lisse

    m = lisse.read(args.input)
    if args.crease_angle is not None:
        try:
            m.crease_by_angle(args.crease_angle)
        except ValueError as exc:  # its argument is `degrees`; here it is the option
            raise ValueError(f"--crease-angle: {exc}".replace(" degrees: ", " ")) from None
    scheme = _scheme_of(args, m)
    r = lisse.subdivide(m, scheme=scheme, levels=args.levels, boundary=args.boundary,
                        crease_method=args.crease_method, triangle_rule=args.triangle_rule,
                        backend=args.backend)
    lisse.write(args.output, r, binary=args.binary)
    print(f"{args.input}: {m.n_faces} faces -> {r.n_faces} faces ({scheme}, "
          f"{args.levels} levels, {args.backend}) -> {args.output}")
    return 0


def _demo(args) -> int:
    from . import demo

    path = demo.build_gallery(args.output)
    print(f"gallery written: {path}")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lisse", description="Smooth shapes: meshes, files, subdivision.")
    p.add_argument("--version", action="version", version=f"lisse {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("info", help="counts, face sizes, boundary, manifoldness, genus, sharpness")
    s.add_argument("file")
    s.set_defaults(run=_info)

    s = sub.add_parser("convert", help="convert between .obj .off .ply .stl .usd .usda .usdc",
                       description="lisse convert IN OUT, or lisse convert IN... -o FOLDER "
                                   "[--to .EXT] [--jobs N]")
    s.add_argument("input", nargs="+")
    s.add_argument("-o", "--output", help="output folder (batch); or give IN OUT")
    s.add_argument("--to", help="batch: extension of the outputs (default: the input's)")
    s.add_argument("--binary", action="store_true", help="binary PLY / STL")
    add_batch_arguments(s)
    s.set_defaults(run=_batch_or_one, run_one=_convert)

    s = sub.add_parser("subdivide", help="uniform subdivision (options default to the file's tags)")
    s.add_argument("input", nargs="+", help="one file, or several with -o FOLDER")
    s.add_argument("-o", "--output", required=True, help="output file, or a folder for a batch")
    s.add_argument("--to", help="batch: extension of the outputs (default: the input's)")
    s.add_argument("--scheme", choices=["catmull-clark", "loop", "bilinear"],
                   help="default: the file's (USD's subdivisionScheme), else catmull-clark")
    s.add_argument("--crease-angle", type=float, metavar="DEGREES",
                   help="first crease every edge whose dihedral angle exceeds DEGREES "
                        "(Mesh.crease_by_angle)")
    s.add_argument("--levels", type=int, default=1)
    s.add_argument("--boundary", choices=["none", "edge-only", "edge-and-corner"])
    s.add_argument("--crease-method", choices=["uniform", "chaikin"])
    s.add_argument("--triangle-rule", choices=["catmull-clark", "smooth"])
    s.add_argument("--backend", default="lisse", choices=["lisse", "opensubdiv"])
    s.add_argument("--binary", action="store_true", help="binary PLY / STL")
    add_batch_arguments(s)
    s.set_defaults(run=_batch_or_one, run_one=_subdivide)

    from .implicit import add_implicit_parser
    add_implicit_parser(sub)

    from .limit import add_limit_command
    add_limit_command(sub)

    s = sub.add_parser("demo", help="write a gallery of pictures and an index.html")
    s.add_argument("-o", "--output", default="gallery")
    s.set_defaults(run=_demo)
    for parser in [p, *sub.choices.values()]:
        _take_negative_numbers(parser)
    return p


# argparse takes "-2" and "-.5" as values but "-inf", "-1e308" and "-nan" as unknown options
# (`--box -inf 0 0 1` fails as "unrecognized arguments"); every value that float() reads is a
# value here, since no lisse option looks like a number.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$",
                              re.IGNORECASE)


def _take_negative_numbers(parser) -> None:
    if hasattr(parser, "_negative_number_matcher"):  # argparse's own hook (CPython 3.8 .. 3.13)
        parser._negative_number_matcher = _NEGATIVE_NUMBER


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    # Run as the `lisse` command (no argv given), this process has run no kernel, so batch
    # workers may be forked from it directly; called from Python, they come from a forkserver.
    import multiprocessing
    fork = argv is None and "fork" in multiprocessing.get_all_start_methods()
    args.start_method = "fork" if fork else "forkserver"
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        try:
            return args.run(args)
        except KeyboardInterrupt:
            print(f"lisse {args.command}: interrupted", file=sys.stderr)
            return 130
        except _REPORTED as exc:
            # MemoryError: lisse.MemoryLimitError (a refused request) or an allocation that
            # failed anyway; either way a message, not a traceback
            print(f"lisse {args.command}: error: {_message(exc, args)}", file=sys.stderr)
            return 1


if __name__ == "__main__":
    sys.exit(main())
