"""Gallery figures of subdivision surfaces with semi-sharp creases."""
from __future__ import annotations

from .. import shapes
from . import figure, panels
from ..subdivision import subdivide


@figure("chess-king", "A chess king at levels 0-4",
        "A surface of revolution whose rings carry creases of different sharpness (red: the "
        "cage's sharp edges, thicker = sharper), Catmull-Clark levels 0 to 4: rings of sharpness "
        "3 and 4 stay crisp for three or four levels, those of 0.5 and 1 soften at once.")
def _king(path):
    king = shapes.chess_king(12)
    panels(path, [(king if level == 0 else subdivide(king, levels=level), f"level {level}")
                  for level in range(5)], wire=False, elev=15, azim=-70)


@figure("cube-sharpness", "One cube, edge sharpness 0, 1, 2, 3 and infinite",
        "The same cube with every edge at sharpness s, four levels of Catmull-Clark: s counts "
        "the levels a crease stays sharp before it is smoothed (DeRose, Kass & Truong 1998).")
def _cubes(path):
    items = []
    for s, label in ((0, "0"), (1, "1"), (2, "2"), (3, "3"), (10, "infinite")):
        r = subdivide(shapes.creased_cube(s), levels=4)
        items.append((r, f"sharpness {label}"))
    panels(path, items, wire=False, creases=False, elev=28, azim=-55)


@figure("umbilic-torus", "The umbilic torus",
        "A triangle with concave sides swept around the axis while turning by 2pi/3: its three "
        "corners join into one infinitely sharp crease that wraps three times around the axis "
        "(cage, and 3 levels of Catmull-Clark).")
def _umbilic(path):
    cage = shapes.umbilic_torus(36)
    panels(path, [(cage, "cage"), (subdivide(cage, levels=3), "3 levels")], size=4.2,
           wire=False, elev=22, azim=-60)
