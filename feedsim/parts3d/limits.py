"""The documented size envelope of 3-D parts (``docs/cli.md``, "Limits").

Measured by ``benchmarks/bench_input_limits.py``:

- :data:`MAX_MESH_FILE_BYTES`: a mesh file is not read beyond this size.
- :data:`MAX_FACES`: triangles in a mesh part (every command: ``feedsim parts``, ``drop-test``...).
  Work on large meshes is O(F log F): mass properties from the triangles, the convex hull
  from qhull (skipped when the mesh is already convex, checked edge by edge), stable poses
  from the hull, vectorised.
- :data:`COACD_MAX_FACES`: a non-convex part above this is refused by simulations (coacd's
  cost grows steeply with faces, and MuJoCo's compile of such meshes took minutes); its
  description and stable poses still work, and the part's ``notes`` say so.
- :data:`MIN_PRINCIPAL_INERTIA_KG_M2`: MuJoCo refuses bodies whose mass or principal moments of
  inertia are below ``mjMINVAL`` (1e-15): at 1200 kg/m^3 an 0402 chip (1.0 x 0.5 x 0.35 mm,
  6.5e-15 kg m^2) is accepted, an 0201 (0.6 x 0.3 x 0.3 mm, 9.7e-16 kg m^2) is not.
"""

from __future__ import annotations

MAX_MESH_FILE_BYTES = 256 * 1024 * 1024
MAX_FACES = 400_000
COACD_MAX_FACES = 50_000
MIN_PRINCIPAL_INERTIA_KG_M2 = 1e-15  # MuJoCo's mjMINVAL
MIN_MASS_KG = 1e-15  # MuJoCo's mjMINVAL
MAX_PART_EXTENT_M = 1.0  # largest bounding-box side: feeder parts are mm to cm; 20 "m" is a mesh in millimetres
