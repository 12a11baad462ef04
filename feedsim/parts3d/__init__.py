"""Rigid 3-D parts: built-in polyhedra, mesh files, mass properties, stable poses.

Pure geometry (trimesh, coacd): no MuJoCo import here.  ``feedsim.sim.scene``
turns a :class:`Part3D` into MJCF.

The package's names load lazily (PEP 562 ``__getattr__``): importing a light submodule such as
:mod:`feedsim.parts3d.limits` (``feedsim --help``'s parts epilog) does not import trimesh.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # for type checkers and IDEs; at run time __getattr__ imports on first use
    from feedsim.parts3d.library import builtin_names, load_part3d
    from feedsim.parts3d.part import Part3D

__all__ = ["Part3D", "builtin_names", "load_part3d"]

_LAZY = {
    "Part3D": "feedsim.parts3d.part",
    "builtin_names": "feedsim.parts3d.library",
    "load_part3d": "feedsim.parts3d.library",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
