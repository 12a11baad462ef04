"""Figures of the averaged-field gauge (matplotlib, Agg): the drift-vs-Gamma curve and the survey map.

Pure plotting of measured :class:`feedsim.chladni.gauge_plant.GaugePoint` values (no MuJoCo here).
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.chladni.gauge_theory import locking_orbit  # noqa: E402


def plot_gauge(curve_gammas, curve, rows, path: str, *, window=(2.5, 3.4), node=None) -> None:
    """Write a three-panel PNG to ``path``.

    Left: drift along -grad|W|^2 (um/s, symlog) against Gamma at one point; middle: the landing height
    <cos psi> against Gamma with the completely inelastic ball's locking orbit; right: the survey's
    points on the plate (m) with measured drift directions (arrows) and predicted -grad|W|^2 (grey),
    gauge points filled.  ``node``: optional (k, 2) node-line points (m) to draw.
    """
    g = np.asarray(curve_gammas, float)
    along = np.array([float(np.dot(r.measured, r.predicted) / np.linalg.norm(r.predicted)) for r in curve]) * 1e6
    height = np.array([r.landing_height for r in curve])
    fig, ax = plt.subplots(1, 3, figsize=(17, 5.2), gridspec_kw={"width_ratios": [1, 1, 1.35]})
    for a in ax[:2]:
        a.axvspan(*window, color="tab:green", alpha=0.12, label="gauge window")
        lock = g[(along < 0) & (g > 1)]
        if len(lock):
            a.axvspan(lock.min() - 0.05, lock.max() + 0.05, color="tab:red", alpha=0.10, label="drift away (locking)")
        a.axvline(1.0, color="0.6", lw=0.8, ls=":")
        a.set_xlabel("peak acceleration ratio Γ = ω²|W|/g")
    ax[0].plot(g, along, "o-", ms=3)
    ax[0].axhline(0, color="k", lw=0.6)
    ax[0].set_yscale("symlog", linthresh=0.05)
    ax[0].set_ylabel("drift towards the node along −∇|W|² (µm/s)")
    ax[0].set_title("gauge drift at one point (60 Hz)")
    ax[0].legend(loc="upper left", fontsize=8)
    ax[1].plot(g, height, "o", ms=4, label="MuJoCo: mean cos ψ at landing")
    gm = np.linspace(1.05, 3.3, 200)
    ax[1].plot(gm, [locking_orbit(x).landing_height for x in gm], "-", color="tab:orange", label="inelastic ball")
    ax[1].axhline(0, color="k", lw=0.6)
    ax[1].set_ylabel("surface height at landing / |W|")
    ax[1].set_title("where the ball lands: above rest → towards the node")
    ax[1].legend(loc="lower right", fontsize=8)
    if node is not None:
        ax[2].plot(node[:, 0], node[:, 1], ".", color="0.5", ms=1)
    length = 0.016  # m: directions only (speeds differ 40x over the survey)
    for row in rows:
        p, r = np.array(row.candidate.point), row.result
        pred = r.predicted / np.linalg.norm(r.predicted) * length
        meas = r.measured / np.linalg.norm(r.measured) * length
        ax[2].annotate("", p + pred, p, arrowprops=dict(arrowstyle="-|>", color="0.65", lw=3.0))
        colour = "tab:blue" if row.goal_point else "tab:purple"
        ax[2].annotate("", p + meas, p, arrowprops=dict(arrowstyle="-|>", color=colour, lw=1.2))
        ax[2].plot(*p, "o", color=colour, ms=4, mfc=colour if row.goal_point else "white")
        err = math.degrees(r.angle_error_rad)
        if err > 10:
            ax[2].text(p[0] + 0.003, p[1] - 0.011, f"{err:.0f}°", fontsize=7, color="tab:red")
    ax[2].set_xlim(0.12, 0.5)
    ax[2].set_ylim(0.0, 0.21)
    ax[2].set_aspect("equal")
    ax[2].set_xlabel("x (m) (clamped edge at x = 0; mirror line y = 0.2 m)")
    ax[2].set_ylabel("y (m)")
    ax[2].set_title(
        "drift directions: measured (blue: gauge points, purple: q > 0.05)\nvs −∇|W|² (grey); grey dots: node line",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
