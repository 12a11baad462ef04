"""The documented size envelope of planar parts (``docs/cli.md``, "Limits").

Measured by ``benchmarks/bench_input_limits.py``:

- :data:`MAX_VERTICES`: any planar part (``feedsim parts``, every loader), counted over the
  outer boundary and all holes.  Validation is O(n log n) (GEOS); 10,000 vertices validate in
  well under a second.
- :data:`MAX_PART_FILE_BYTES`: a JSON part file is not read beyond this size.
- :data:`SQUEEZE_MAX_VERTICES`: ``feedsim squeeze equilibria|plan|plot``.  The exact
  equilibrium analysis visits O(n) event angles and evaluates the O(n)-edge bisector at each,
  and a many-sided near-circle has O(n) equilibria to refine: its cost grows faster than n^2.
"""

from __future__ import annotations

from feedsim.errors import InputError

MAX_VERTICES = 100_000
MAX_PART_FILE_BYTES = 32 * 1024 * 1024
SQUEEZE_MAX_VERTICES = 256


def check_vertex_count(count: int, limit: int, *, where: str = "", command: str = "") -> None:
    """Raise :class:`InputError` naming ``limit`` when ``count`` vertices exceed it."""
    if count > limit:
        pre = f"{where}: " if where else ""
        by = f" {command}" if command else ""
        raise InputError(
            f"{pre}{count} vertices; feedsim{by} accepts planar parts of at most {limit} vertices "
            "(see docs/cli.md, Limits)"
        )
