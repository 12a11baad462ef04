"""Built-in planar parts (metres, part frame centred on the bounding box unless stated).

``R10``, ``R20``, ``R30`` follow the CLI contract (and Fig. 12 of the source paper):
rectangles with b = 0.02 m and a = 1.1 b, 1.2 b, 1.3 b, side a along x.  The triangle and
trapezoid of Fig. 6 are only photographed in the paper; their dimensions here are
representative (about the size of the rectangles), not measured.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from feedsim.planar.part import PlanarPart, make_part

B = 0.02  # m, short side of the R-series rectangles


def _rect(a: float, b: float) -> list[list[float]]:
    return [[-a / 2, -b / 2], [a / 2, -b / 2], [a / 2, b / 2], [-a / 2, b / 2]]


def _circle(cx: float, cy: float, r: float, n: int) -> list[list[float]]:
    return [[cx + r * math.cos(2 * math.pi * i / n), cy + r * math.sin(2 * math.pi * i / n)] for i in range(n)]


def _rect_part(pct: int) -> Callable[[], PlanarPart]:
    def build() -> PlanarPart:
        c = 1 + pct / 100
        return make_part(f"R{pct}", _rect(c * B, B), description=f"rectangle a = {c:.1f} b, b = 0.02 m, a along x")

    return build


def _square() -> PlanarPart:
    return make_part("square", _rect(B, B), description="square, side 0.02 m")


def _triangle() -> PlanarPart:
    return make_part(
        "triangle",
        [[0.0, 0.0], [0.04, 0.0], [0.012, 0.028]],
        description="scalene triangle like Fig. 6 (base 0.04 m, height 0.028 m)",
    )


def _trapezoid() -> PlanarPart:
    return make_part(
        "trapezoid",
        [[0.0, 0.0], [0.05, 0.0], [0.0375, 0.02], [0.0125, 0.02]],
        description="isosceles trapezoid like Fig. 6 (bases 0.05 m and 0.025 m, height 0.02 m)",
    )


def _l_bracket() -> PlanarPart:
    return make_part(
        "L",
        [[0.0, 0.0], [0.04, 0.0], [0.04, 0.01], [0.01, 0.01], [0.01, 0.03], [0.0, 0.03]],
        description="L-bracket 0.04 m x 0.03 m, 0.01 m thick",
    )


def _tee() -> PlanarPart:
    return make_part(
        "T",
        [[-0.02, 0.025], [-0.02, 0.035], [0.02, 0.035], [0.02, 0.025], [0.005, 0.025], [0.005, 0.0],
         [-0.005, 0.0], [-0.005, 0.025]][::-1],
        description="T 0.04 m wide, 0.035 m tall, 0.01 m bars",
    )


def _fig21() -> PlanarPart:
    outer = [
        [0.0, 0.0], [0.05, 0.0], [0.05, 0.012], [0.036, 0.012], [0.036, 0.022], [0.044, 0.034],
        [0.02, 0.04], [0.006, 0.03], [0.012, 0.018], [0.0, 0.014],
    ]
    holes = [_circle(0.012, 0.007, 0.004, 12), [[0.024, 0.02], [0.03, 0.02], [0.03, 0.032], [0.024, 0.032]]]
    return make_part("fig21", outer, holes, description="non-convex part with two holes, like Fig. 21")


def _jag_triangle() -> PlanarPart:
    # 1JAG (docs/throw.md): the paper's triangle exists only in its Fig. 4; this cm-scale scalene
    # triangle (all edges stable) reproduces its cycle pattern at the paper's h, theta_dot, g.
    return make_part(
        "1jag-triangle",
        [[0.0, 0.0], [0.048, 0.0], [0.003, 0.041]],
        description="1JAG triangle: base 0.048 m, apex (0.003, 0.041) m; edges 0-1-2 from the origin, CCW",
    )


def _jag_bracket() -> PlanarPart:
    # 1JAG (docs/throw.md): an L-bracket whose hull edge 2 (the 0.016 m top of the upright) is
    # the one unstable edge, numbered from (0.041, 0) like the paper's Fig. 4 bracket.
    return make_part(
        "1jag-bracket",
        [[0.041, 0.0], [0.041, 0.028], [0.016, 0.028], [0.016, 0.035], [0.0, 0.035], [0.0, 0.0]],
        description="1JAG L-bracket 0.041 x 0.035 m (legs 0.028 m and 0.016 m thick); hull edge 2 unstable",
    )


_BUILTINS: dict[str, Callable[[], PlanarPart]] = {
    "R10": _rect_part(10),
    "R20": _rect_part(20),
    "R30": _rect_part(30),
    "square": _square,
    "triangle": _triangle,
    "trapezoid": _trapezoid,
    "L": _l_bracket,
    "T": _tee,
    "fig21": _fig21,
    "1jag-triangle": _jag_triangle,
    "1jag-bracket": _jag_bracket,
}


def builtin_names() -> list[str]:
    """Names of the built-in planar parts, in listing order."""
    return list(_BUILTINS)


def builtin_part(name: str) -> PlanarPart:
    """A fresh copy of the built-in part ``name`` (``KeyError`` if unknown)."""
    part = _BUILTINS[name]()
    return PlanarPart(part.name, np.array(part.vertices), [np.array(h) for h in part.holes], part.description)
