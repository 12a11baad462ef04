"""Chladni figures: node lines and the averaged force field of a forced response (matplotlib, Agg).

Plate frame of :mod:`feedsim.chladni.plate` (x along the length, y along the width, metres, drawn in
cm).  The colour bands are the deflection Re(W e^{-i phi}) at the principal phase (red up, blue down,
scaled to its peak, 16 bands); node lines are black; arrows show f = -kappa nu grad|W|^2, their length
proportional to |f|^(1/2) (so that the field near the node lines, where it is small, stays
visible).  Set-up 1's clamped edge x = 0 is a thick grey bar; set-up 2's hinge axis is dashed and the
rod's point is marked.  A second panel plots the first modes' frequencies and the drive frequency.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.chladni.modal_field import (  # noqa: E402
    ForcedResponse,
    ModalField,
    mode_node_lines,
    plate_grid,
    response_node_lines,
)


def _plate_axes(ax, plate, setup: int, drive) -> None:
    L, b = plate.length_m * 100, plate.width_m * 100
    ax.plot([0, L, L, 0, 0], [0, 0, b, b, 0], color="0.3", lw=1.0)
    if setup == 1:
        ax.plot([0, 0], [0, b], color="0.45", lw=7, solid_capstyle="butt", label="clamped edge x = 0")
    else:
        ax.plot([0, L], [b / 2, b / 2], "--", color="0.2", lw=1.2, label="hinge axis y = b/2")
        if drive is not None and drive.point is not None:
            ax.plot(drive.point[0] * 100, drive.point[1] * 100, "s", color="k", ms=6, label="rod")
    ax.set_aspect("equal")
    ax.set_xlim(-1.5, L + 1.5)
    ax.set_ylim(-1.5, b + 1.5)
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")


def plot_response(field: ModalField, path: Path | str, *, n_modes: int = 8) -> Path:
    """Write the Chladni figure of ``field`` (its response's node lines and force arrows) to ``path``.

    The caller checks ``path`` with :func:`feedsim.outputs.check_writable` first; the file is
    written atomically.
    """
    from feedsim.outputs import save_figure

    resp: ForcedResponse = field.response
    plate, modes = resp.plate, resp.modes
    setup = modes.setup
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.8), gridspec_kw={"width_ratios": [3.2, 1.3]})
    nx, ny = 151, 121
    xs, ys, pts = plate_grid(plate, nx, ny)
    shape = resp.real_shape(pts).reshape(ny, nx)
    peak = float(np.max(np.abs(shape))) or 1.0
    levels = np.linspace(-1, 1, 17)  # flat colour bands: readable, and the PNG stays small
    ax.contourf(xs * 100, ys * 100, shape / peak, levels=levels, cmap="RdBu_r", alpha=0.85)
    lines = response_node_lines(resp)
    for i, ln in enumerate(lines):
        ax.plot(ln[:, 0] * 100, ln[:, 1] * 100, color="k", lw=2.2, label="node line" if i == 0 else None)
    qx, qy, qp = plate_grid(plate, 21, 17, margin=0.012)
    f = field.force_density(qp)
    mag = np.linalg.norm(f, axis=1)
    fmax = float(mag.max()) or 1.0
    scale = np.sqrt(mag / fmax) / np.where(mag > 0, mag, 1.0)
    ax.quiver(
        qp[:, 0] * 100,
        qp[:, 1] * 100,
        f[:, 0] * scale,
        f[:, 1] * scale,
        angles="xy",
        scale_units="xy",
        scale=1.0 / 2.0,  # the strongest arrow is 2 cm long
        width=0.0028,
        color="0.1",
    )
    _plate_axes(ax, plate, setup, resp.drive)
    amp_mm = float(np.max(np.abs(resp.amplitude(pts)))) * 1e3
    ax.set_title(
        f"set-up {setup} at {resp.freq_hz:g} Hz: node lines and f = -kappa nu grad|W|^2\n"
        f"(colour: deflection at the principal phase; peak amplitude {amp_mm:.3g} mm; arrows ~ |f|^1/2, "
        f"peak {fmax:.3g} N/m^2)",
        fontsize=9,
    )
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    freqs = modes.freq_hz[:n_modes]
    om = 2 * np.pi * resp.freq_hz
    gain = np.abs(resp.q[:n_modes])
    ax2.barh(np.arange(len(freqs)), gain / (gain.max() or 1.0), color="tab:blue")
    ax2.set_yticks(np.arange(len(freqs)), [f"mode {k + 1}: {fr:.1f} Hz" for k, fr in enumerate(freqs)], fontsize=8)
    ax2.invert_yaxis()
    ax2.set_xlabel(f"|modal amplitude| at {resp.freq_hz:g} Hz (relative)", fontsize=8)
    ax2.set_title(f"drive {resp.freq_hz:g} Hz (omega = {om:.0f} rad/s)", fontsize=9)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=100)
    plt.close(fig)
    return out


def plot_modes(modes, path: Path | str, *, count: int = 10) -> Path:
    """Write the first ``count`` free modes (shape colour map and node lines) of ``modes`` to ``path``."""
    from feedsim.outputs import save_figure

    plate = modes.plate
    cols = 5
    rows = (count + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.7 * rows), squeeze=False)
    xs, ys, pts = plate_grid(plate, 101, 81)
    for k in range(rows * cols):
        ax = axes[k // cols][k % cols]
        if k >= min(count, modes.count):
            ax.axis("off")
            continue
        w = modes.shape(k, pts[:, 0], pts[:, 1]).reshape(81, 101)
        pk = float(np.max(np.abs(w))) or 1.0
        ax.contourf(xs * 100, ys * 100, w / pk, levels=np.linspace(-1, 1, 17), cmap="RdBu_r")
        for ln in mode_node_lines(modes, k, 151):
            ax.plot(ln[:, 0] * 100, ln[:, 1] * 100, "k", lw=1.5)
        _plate_axes(ax, plate, modes.setup, None)
        ax.set_title(f"mode {k + 1}: {modes.freq_hz[k]:.1f} Hz", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"set-up {modes.setup}: free modes (Rayleigh-Ritz, {modes.bx.size} x {modes.by.size} beam functions)")
    fig.tight_layout()
    out = save_figure(fig, path, dpi=72)
    plt.close(fig)
    return out
