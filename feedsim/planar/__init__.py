"""Planar parts: simple polygons with optional holes, shared by the planar devices.

Public API:

- :class:`PlanarPart` - ``.name``, ``.vertices`` ``(N, 2)`` m CCW, ``.holes`` (list of
  ``(M, 2)`` m, clockwise), ``.area_m2``, ``.centroid`` ``(2,)`` m, ``.symmetry_order``,
  ``.radius_m``, ``.rings``, ``.shapely``, ``.rotated(theta)``, ``.describe()``.
- :func:`make_part` - validate and build from vertex lists.
- :func:`load_part` - a built-in name or a JSON part file path.
- :func:`load_part_file` - a JSON part file path.
- :func:`builtin_names` - the built-in names.
"""

from feedsim.planar.builtins import builtin_names, builtin_part
from feedsim.planar.loader import load_part, load_part_file
from feedsim.planar.part import PlanarPart, make_part

__all__ = ["PlanarPart", "builtin_names", "builtin_part", "load_part", "load_part_file", "make_part"]
