"""Fig. 2 of Reznik & Canny: the jet force map measured by the MuJoCo gauge beside eq. 2.

:func:`measure_and_plot` is ``feedsim upm jet-map``: a ``K x K`` grid of point-contact pennies
around the jet centre, one gauge measurement, the eq. 2 map at the same points, and the
side-by-side figure.  Units: metres; forces in units of ``mu m g``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from feedsim.errors import InputError
from feedsim.outputs import save_figure
from feedsim.upm import gauge, jets
from feedsim.upm.gauge_scene import PART_GAP_FACTOR
from feedsim.upm.plate import PLATE_HALF_SIZE_M

MIN_GRID = 5  # at least 5 x 5 points: the map's focus and its decay both sampled
MAX_GRID = 15  # 225 held pennies in one rollout: about a minute on one core
PLATE_USE_FRACTION = 0.9  # the grid (plus a penny radius) stays inside 90 % of the plate half-size
DIRECTION_XY = (0.0, 1.0)  # Fig. 2: feeding along +y
DENSE_GRID = 17  # eq. 2 panel: points per side
DENSE_SAMPLES = 6000  # time samples per period of the eq. 2 integral on the dense panel
ARROW_FORCE = 0.25  # mu m g drawn as one grid cell


def grid_points(rho_m: float, grid: int, extent: float) -> tuple[np.ndarray, float, float]:
    """``(points (K^2, 2) m, half-width m, spacing m)`` of the measurement grid; InputError if it
    would put pennies closer than the gauge allows or off the plate."""
    penny = gauge.PARTS["penny"]
    half = extent * rho_m
    spacing = 2.0 * half / (grid - 1)
    min_spacing = 2.0 * penny.radius_m * PART_GAP_FACTOR
    if spacing < min_spacing:
        raise InputError(
            f"--grid/--extent/--rho: points {spacing * 1e3:.1f} mm apart, pennies need {min_spacing * 1e3:.1f} mm"
        )
    if half + penny.radius_m > PLATE_HALF_SIZE_M * PLATE_USE_FRACTION:
        raise InputError(f"--extent {extent:g} x --rho {rho_m:g} m: grid does not fit on the 0.406 m plate")
    ax = np.linspace(-half, half, grid)
    return np.array([[x, y] for y in ax for x in ax]), half, spacing


def measure_and_plot(out: Path, *, rho_m: float, grid: int, extent: float) -> dict[str, Any]:
    """Measure the map, write the figure to ``out`` (checked writable by the caller), return the payload."""
    pts, half, spacing = grid_points(rho_m, grid, extent)
    result = gauge.measure_jet_map(
        pts, direction_xy=DIRECTION_XY, rho_m=rho_m, config=gauge.GaugeConfig(contact="point")
    )
    model = jets.jet_force_map(pts, center_xy=(0.0, 0.0), direction_xy=DIRECTION_XY, rho_m=rho_m)
    err = np.linalg.norm(result.force - model, axis=1)
    plot_jet_map(out, pts, result.force, model, rho_m, DIRECTION_XY, half, spacing)
    return {
        "out": str(out),
        "rho_m": rho_m,
        "points": pts.tolist(),
        "sim": result.force.tolist(),
        "theory": model.tolist(),
        "max_error": float(err.max()),
        "mean_error": float(err.mean()),
        "focus_radius_m": jets.jet_focus_radius_m(rho_m),
    }


def plot_jet_map(
    out: Path,
    pts: Any,
    sim: Any,
    theory_at_pts: Any,
    rho: float,
    direction: tuple[float, float],
    half: float,
    spacing: float,
) -> None:
    """Fig. 2 side by side: gauge arrows (with eq. 2 at the same points, red) | dense eq. 2 map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dense_ax = np.linspace(-half, half, DENSE_GRID)
    dense = np.array([[x, y] for y in dense_ax for x in dense_ax])
    field = jets.jet_force_map(dense, center_xy=(0.0, 0.0), direction_xy=direction, rho_m=rho, n_samples=DENSE_SAMPLES)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.4), sharex=True, sharey=True)
    scale = ARROW_FORCE / (spacing * 1e3)  # ARROW_FORCE spans one measurement-grid cell, in both panels
    dense_scale = ARROW_FORCE / ((dense_ax[1] - dense_ax[0]) * 1e3)
    for a, title, p, f, sc in (
        (axes[0], "MuJoCo force gauge (penny, point contact)", pts, sim, scale),
        (axes[1], "eq. 2 (Coulomb, part at rest; finer grid)", dense, field, dense_scale),
    ):
        a.quiver(p[:, 0] * 1e3, p[:, 1] * 1e3, f[:, 0], f[:, 1], angles="xy", scale_units="xy", scale=sc)
        a.add_patch(plt.Circle((0, 0), 2 * rho * 1e3, fill=False, ls=":", color="tab:blue"))
        a.set_title(title)
        a.set_xlabel("x (mm)")
        a.set_aspect("equal")
    axes[0].quiver(
        pts[:, 0] * 1e3,
        pts[:, 1] * 1e3,
        theory_at_pts[:, 0],
        theory_at_pts[:, 1],
        angles="xy",
        scale_units="xy",
        scale=scale,
        color="tab:red",
        width=0.003,
        label="eq. 2",
    )
    axes[0].legend(loc="lower right")
    axes[0].set_ylabel("y (mm)")
    fig.suptitle(
        f"Jet force field, feeding along +y, rho = {rho * 1e3:g} mm (dotted: 2 rho); "
        "arrows: mean friction, 0.25 mu m g = one grid cell"
    )
    lim = 1.1 * max(half, 2 * rho) * 1e3
    axes[0].set_xlim(-lim, lim)
    axes[0].set_ylim(-lim, lim)
    fig.tight_layout()
    save_figure(fig, out, dpi=110)
    plt.close(fig)
