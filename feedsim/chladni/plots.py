"""Figures like Fig. 10, 14 and 15 of the source paper, drawn with matplotlib (Agg backend).

Top rows: moment function M(theta) (field model, plotted in mm^3) or diameter d(theta)
(gripper, mm), the turn function and the squeeze function over ``[0, 2 pi)``.  Bottom row:
the part in each stable equilibrium (up to 8) with its centre of area (+), the squeeze line
x = 0 dashed - in the field model that is the part's bisector - and, for the gripper, the
closed jaws.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from feedsim.chladni import models  # noqa: E402
from feedsim.chladni.bisector import bisector_state  # noqa: E402
from feedsim.chladni.geometry import part_edges  # noqa: E402
from feedsim.chladni.gripper import diameter  # noqa: E402
from feedsim.outputs import save_figure  # noqa: E402
from feedsim.planar import PlanarPart  # noqa: E402

MAX_POSES = 8


def _part_patch(part: PlanarPart, theta: float, dx: float, **kw) -> PathPatch:
    c, s = math.cos(theta), math.sin(theta)
    verts, codes = [], []
    for ring in part.rings:
        r = np.asarray(ring) - part.centroid
        xy = np.c_[c * r[:, 0] - s * r[:, 1] + dx, s * r[:, 0] + c * r[:, 1]]
        verts += [*xy.tolist(), xy[0].tolist()]
        codes += [MplPath.MOVETO] + [MplPath.LINETO] * (len(xy) - 1) + [MplPath.CLOSEPOLY]
    return PathPatch(MplPath(verts, codes), **kw)


def plot_squeeze(part: PlanarPart, out: str | Path, *, model: str = "field", samples: int = 2000) -> Path:
    """Write the figure for ``part`` to ``out`` (``.png`` or ``.svg``); returns the path."""
    out = Path(out)
    eq = models.equilibria(part, model)
    sq = models.squeeze_function(part, model, eq)
    th = np.linspace(0.0, 2 * math.pi, samples)
    poses = list(eq.stable[:MAX_POSES])
    fig = plt.figure(figsize=(max(8, 1.6 * len(poses)), 8.5), layout="constrained")
    grid = fig.add_gridspec(4, max(1, len(poses)), height_ratios=[1.2, 0.7, 1.2, 1.4])
    ax_m = fig.add_subplot(grid[0, :])
    ax_t = fig.add_subplot(grid[1, :], sharex=ax_m)
    ax_s = fig.add_subplot(grid[2, :], sharex=ax_m)
    if model == "field":
        edges = part_edges(part)
        st = bisector_state(edges, th)
        ax_m.plot(th, st.moment * 1e9, color="k", lw=1)
        ax_m.set_ylabel("moment M (mm^3)")
    else:
        ax_m.plot(th, diameter(part, th) * 1e3, color="k", lw=1)
        ax_m.set_ylabel("diameter d (mm)")
    ax_m.axhline(0.0, color="0.6", lw=0.5)
    ax_t.step(th, models.turn_function(part, th, model), where="mid", color="k", lw=1)
    ax_t.set_ylabel("turn t")
    ax_t.set_yticks([-1, 0, 1])
    ax_s.plot(th, np.mod(sq(th), 2 * math.pi), ".", ms=1.5, color="k")
    ax_s.set_ylabel("squeeze s(theta) (rad)")
    ax_s.set_xlabel("theta (rad)")
    for ax in (ax_m, ax_t, ax_s):
        for v in eq.stable:
            ax.axvline(v, color="tab:blue", lw=0.8)
        for v in eq.unstable:
            ax.axvline(v, color="tab:red", lw=0.6, ls=":")
    ax_m.set_xlim(0, 2 * math.pi)
    ax_m.set_title(
        f"{part.name}: {model} model, stable (blue) {len(eq.stable)}, unstable (red) {len(eq.unstable)}"
    )
    r = part.radius_m
    offsets = eq.stable_offset[:MAX_POSES]
    for i, (theta, x) in enumerate(zip(poses, offsets, strict=True)):
        ax = fig.add_subplot(grid[3, i])
        ax.add_patch(_part_patch(part, theta, x, facecolor="0.8", edgecolor="k", lw=0.8))
        ax.plot([x], [0.0], "k+", ms=6)
        ax.axvline(0.0, color="tab:blue", ls="--", lw=0.8)
        if model == "gripper":  # the closed jaws touch the hull at +- d/2
            half = 0.5 * float(diameter(part, np.array([theta]))[0])
            for jaw in (-half, half):
                ax.axvline(jaw, color="k", lw=2)
        ax.set_xlim(-1.6 * r, 1.6 * r)
        ax.set_ylim(-1.3 * r, 1.3 * r)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"theta = {theta:.3f}", fontsize=8)
    try:
        save_figure(fig, out)  # atomic: temp file beside out, renamed when complete
    finally:
        plt.close(fig)
    return out
