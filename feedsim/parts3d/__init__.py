"""Rigid 3-D parts: built-in polyhedra, mesh files, mass properties, stable poses.

Pure geometry (trimesh, coacd): no MuJoCo import here.  ``feedsim.sim.scene``
turns a :class:`Part3D` into MJCF.
"""

from feedsim.parts3d.library import builtin_names, load_part3d
from feedsim.parts3d.part import Part3D

__all__ = ["Part3D", "builtin_names", "load_part3d"]
