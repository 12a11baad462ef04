"""Figures of the V-trap design (matplotlib, Agg): the trap space (the paper's Fig. 6) and every
pose drawn over the designed trap (or each fed pose over its widest trap).  Angles are drawn in
degrees, lengths in millimetres."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from feedsim.bowl.traps import Design, PreparedPose


def best_traps(design: Design) -> dict[int, tuple[float, float]]:
    """Per fed pose, the solution with the largest beta - alpha (widest V: best deflection, sec. 1).

    The beta is the middle of that alpha's interval [beta_min, beta_max].
    """
    best: dict[int, tuple[float, float, float]] = {}
    for s in design.solutions:
        beta = 0.5 * (s.beta_min + s.beta_max)
        score = beta - s.alpha
        if s.pose not in best or score > best[s.pose][2]:
            best[s.pose] = (s.alpha, beta, score)
    return {k: (a, b) for k, (a, b, _) in best.items()}


def _colors(n: int):
    import matplotlib

    cmap = matplotlib.colormaps["tab20"]
    hues = [i for i in range(20) if i not in (14, 15)]  # tab20's two greys read as the trap's gap or floor
    return [cmap(hues[i % len(hues)]) for i in range(n)]


def plot_trap_space(
    design: Design, path: Path, title: str, marks: dict[str, tuple[float, float]] | None = None
) -> None:
    """Fig. 6: every pose's critical curve F_i^c and Sigma's cells coloured by the fed pose.

    ``marks``: label -> (alpha, beta) radians, traps drawn as markers (the designed ``dynamic_trap``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.outputs import save_figure

    k = design.critical.shape[0]
    cols = _colors(k)
    a_deg = np.rad2deg(design.alphas)
    fig, ax = plt.subplots(figsize=(9, 6.5))
    for i in range(k):
        y = design.critical[i]
        if not np.any(np.isfinite(y)):
            continue
        ax.plot(a_deg, np.rad2deg(y), color=cols[i], lw=1.0, alpha=0.9, label=f"F{i}c")
    # Sigma cells: runs of consecutive sampled alphas feeding the same pose
    by_alpha = {s.alpha: s for s in design.solutions}
    runs: list[list] = []
    for a in design.alphas:
        s = by_alpha.get(float(a))
        if s is None:
            runs.append([])
            continue
        if runs and runs[-1] and runs[-1][-1].pose == s.pose:
            runs[-1].append(s)
        else:
            runs.append([s])
    labelled: set[int] = set()
    for run in runs:
        if not run:
            continue
        xs = np.rad2deg([s.alpha for s in run])
        lo = np.rad2deg([s.beta_min for s in run])
        hi = np.rad2deg([s.beta_max for s in run])
        pose = run[0].pose
        lab = None if pose in labelled else f"Sigma: feeds pose {pose}"
        labelled.add(pose)
        if len(run) == 1:
            ax.vlines(xs, lo, hi, color=cols[pose], lw=3, label=lab)
        else:
            ax.fill_between(xs, lo, hi, color=cols[pose], alpha=0.45, lw=0, label=lab)
    ax.plot(a_deg, a_deg, "k:", lw=0.8, label="beta = alpha")
    for (label, (ma, mb)), sym in zip((marks or {}).items(), ("k*", "kD", "kP"), strict=False):
        ax.plot(np.rad2deg(ma), np.rad2deg(mb), sym, ms=12, mfc="gold", label=label)
    b0, b1 = np.rad2deg(design.beta_range)
    ax.set_ylim(max(b0, a_deg.min()) - 2, min(b1, 180) + 2)
    ax.set_xlim(a_deg.min(), a_deg.max())
    ax.set_xlabel("alpha (deg): left trap edge angle")
    ax.set_ylabel("beta (deg): right trap edge angle")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="lower right")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def _draw_features(ax, prep: PreparedPose, color) -> None:
    from matplotlib.patches import Polygon as MplPolygon

    f = prep.features
    for poly, holes in zip(f.polygons, f.holes, strict=True):
        ax.add_patch(MplPolygon(poly * 1e3, closed=True, fc=color, ec="k", lw=0.8, alpha=0.8))
        for h in holes:
            ax.add_patch(MplPolygon(h * 1e3, closed=True, fc="white", ec="k", lw=0.6))
    for s in f.segments:
        ax.plot(*(s * 1e3).T, color="k", lw=2.5)
    for p in f.points:
        ax.plot(*(p * 1e3), "o", color="k", ms=5)
    ax.plot(*(prep.c * 1e3), "r+", ms=10, mew=2)


def shown_placement(prep: PreparedPose, alpha: float, beta: float) -> tuple[float, str]:
    """The apex position x0 (m, C_i at x = 0) at which the pose is drawn over T(alpha, beta), and its state.

    A pose the trap rejects: the middle of its longest unsafe interval (``traps.unsafe_intervals``),
    state as :func:`feedsim.bowl.traps.placement_state` there; a pose it passes: C_i midway across
    the gap (state ``safe``); a pose not on the track: the same, state ``off_track``.
    """
    from feedsim.bowl import traps

    c = prep.c
    x_mid = float(c[0] + c[1] * 0.5 * (1 / np.tan(alpha) + 1 / np.tan(beta)))
    if not prep.on_track:
        return x_mid, "off_track"
    iv = [(a, b) for a, b, _ in traps.unsafe_intervals(prep, alpha, beta) if b > a]
    if not iv:
        return x_mid, "safe"
    a, b = max(iv, key=lambda ab: ab[1] - ab[0])
    x0 = 0.5 * (a + b)
    return x0, traps.placement_state(prep, alpha, beta, x0)


def plot_poses_over_traps(
    design: Design, path: Path, title: str, trap: tuple[int, float, float, str] | None = None
) -> None:
    """Every pose's floor features over one trap, or (``trap`` None) each fed pose over its widest trap.

    Args:
        trap: (fed pose, alpha, beta, name) of the designed trap (``vtrap design``'s recommendation):
            every pose is drawn over it at the apex placement of :func:`shown_placement`, which each
            panel states (x0 in mm with C_i at x = 0, and the placement's state).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as MplPolygon

    from feedsim.outputs import save_figure

    preps = {p.pose.id: p for p in design.preps}
    if trap is None:
        panels = sorted(best_traps(design).items())
    else:
        panels = [(pid, (trap[1], trap[2])) for pid in sorted(preps)]
    k = max(1, len(panels))
    ncol = min(3, k)
    nrow = int(np.ceil(k / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.7 * nrow), squeeze=False)
    cols = _colors(len(design.preps))
    for ax in axes.ravel():
        ax.set_visible(False)
    for ax, (pose, (a, b)) in zip(axes.ravel(), panels, strict=False):
        ax.set_visible(True)
        prep = preps[pose]
        w = prep.width_m * 1e3
        c = prep.c
        x0, state = shown_placement(prep, a, b)
        if trap is None:  # the widest trap: shown with C_i midway across the gap
            x0, state = float(c[0] + c[1] * 0.5 * (1 / np.tan(a) + 1 / np.tan(b))), "safe"
        apex = np.array([x0 * 1e3, 0.0])
        ax.axhspan(0, w, color="0.9")
        cone = [
            apex,
            apex + w / np.sin(a) * np.array([-np.cos(a), np.sin(a)]),  # both edges up to y = width
            apex + w / np.sin(b) * np.array([-np.cos(b), np.sin(b)]),
        ]
        ax.add_patch(MplPolygon(cone, closed=True, fc="0.35", ec="none", alpha=0.6))
        _draw_features(ax, prep, cols[pose])
        ax.axhline(0, color="k", lw=2)
        ax.plot(*apex, "kv", ms=7)
        span = max(prep.scale * 1e3, w)
        ax.set_xlim(c[0] * 1e3 - span, c[0] * 1e3 + span)
        ax.set_ylim(-3, w + 3)
        ax.set_aspect("equal")
        if trap is None:
            head = f"pose {pose}: alpha {np.rad2deg(a):.1f}, beta {np.rad2deg(b):.1f} deg"
        else:
            verdict = {"safe": "passes", "off_track": "not on the track"}.get(state, f"rejected ({state})")
            head = f"pose {pose}{' (fed)' if pose == trap[0] else ''}: {verdict}"
        ax.set_title(f"{head}\napex x0 = {x0 * 1e3:+.1f} mm (C at x = 0)", fontsize=9)
        ax.set_xlabel("x (mm), parts travel +x")
        ax.set_ylabel("y (mm), wall at 0")
    if trap is not None:
        deg = f"({np.rad2deg(trap[1]):.1f}, {np.rad2deg(trap[2]):.1f}) deg"
        title = f"{title}\n{trap[3]} T({trap[1]:.4f}, {trap[2]:.4f}) rad = {deg}"
        title += "\ndark: the trap's gap, light: the floor left, +: centre of mass, v: the apex"
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


DISAGREE_REL = 0.15  # the conveying goal (speed within 15 %): points beyond it are marked on the figure


def _err_label(r: dict) -> str:
    e = r.get("speed_error_rel")
    txt = "" if e is None else f"{100 * e:+.0f} %"
    if r["sim"]["motion"] != r["theory"]["motion"]:
        txt += f"\nsim {r['sim']['motion']} / theory {r['theory']['motion']}"
    return txt


def _disagrees(r: dict) -> bool:
    e = r.get("speed_error_rel")
    return (e is not None and abs(e) > DISAGREE_REL) or r["sim"]["motion"] != r["theory"]["motion"]


def plot_conveying(rows: list[dict], curve: dict, path: Path, title: str, settings: list[dict] | None = None) -> None:
    """Mean conveying speed and jump distance against drive amplitude: theory curves beside MuJoCo points.

    Args:
        rows: MuJoCo measurements at the curve's frequency, angle, slope and mu (``accel_g_measured``,
            ``speed_m_s``, ``jump_m``).
        curve: dense theory: ``accel_g``, ``speed_coulomb``, ``speed_smooth``, ``jump_coulomb`` arrays,
            and the ``thresholds`` dict (units of g).
        settings: ``bowl convey-study``'s rows (``sim``, ``theory``, ``speed_error_rel``, drive): where
            given, every setting whose speed differs by more than :data:`DISAGREE_REL` or whose motion
            form differs is marked with its error on the amplitude panel, and the settings off that
            curve (other frequency or slope) get a third panel, theory beside MuJoCo, each labelled.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.outputs import save_figure

    on_curve, off_curve = [], []
    f0 = rows[0]["freq_hz"] if rows else None
    for r in settings or []:
        same = r["freq_hz"] == f0 and r["slope_rad"] == 0.0
        (on_curve if same else off_curve).append(r)
    n = 3 if off_curve else 2
    fig, axes = plt.subplots(1, n, figsize=(5.6 * n, 4.8), squeeze=False)
    ax, bx = axes[0, 0], axes[0, 1]
    a = curve["accel_g"]
    ax.plot(a, curve["speed_coulomb"] * 1e3, "C0-", label="theory, Coulomb landing")
    ax.plot(a, curve["speed_smooth"] * 1e3, "C0--", lw=1, label="theory, frictionless landing")
    am = np.array([r["accel_g_measured"] for r in rows])
    ax.plot(am, [r["speed_m_s"] * 1e3 for r in rows], "C3o", label="MuJoCo (straight track)")
    bad = [r for r in on_curve if _disagrees(r)]
    if bad:
        ax.plot(
            [r["accel_g_measured"] for r in bad],
            [r["sim"]["speed_m_s"] * 1e3 for r in bad],
            "o",
            mfc="none",
            mec="k",
            ms=12,
            mew=1.5,
            label=f"MuJoCo off the theory by > {100 * DISAGREE_REL:.0f} %",
        )
        for r in bad:
            ax.annotate(
                _err_label(r),
                (r["accel_g_measured"], r["sim"]["speed_m_s"] * 1e3),
                textcoords="offset points",
                xytext=(-34, 8),
                fontsize=8,
                color="C3",
            )
    bx.plot(a, curve["jump_coulomb"] * 1e3, "C0-", label="theory d_j")
    bx.plot(am, [r["jump_m"] * 1e3 for r in rows], "C3o", label="MuJoCo d_j")
    for axis in (ax, bx):
        t = curve["thresholds"]
        for key, style in (("forward_slide", ":"), ("hop", "-.")):
            if np.isfinite(t[key]) and t[key] < a.max():
                axis.axvline(t[key], color="0.4", ls=style, lw=1, label=f"{key.replace('_', ' ')} {t[key]:.2f} g")
        axis.set_xlabel("track acceleration amplitude along the vibration line (g)")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8, loc="upper left")
    ax.set_ylabel("mean conveying speed (mm/s)")
    bx.set_ylabel("jump distance per flight d_j (mm)")
    if f0 is not None:
        for axis in (ax, bx):
            axis.set_title(f"{f0:.0f} Hz, level track: against the amplitude", fontsize=9)
    if off_curve:
        cx = axes[0, 2]
        xs = np.arange(len(off_curve))
        cx.plot(xs - 0.12, [r["theory"]["speed_m_s"] * 1e3 for r in off_curve], "C0s", label="theory (Coulomb)")
        cx.plot(xs + 0.12, [r["sim"]["speed_m_s"] * 1e3 for r in off_curve], "C3o", label="MuJoCo")
        for x, r in zip(xs, off_curve, strict=True):
            hi = max(r["theory"]["speed_m_s"], r["sim"]["speed_m_s"]) * 1e3
            color = "C3" if _disagrees(r) else "0.3"
            cx.annotate(
                _err_label(r),
                (x, hi),
                textcoords="offset points",
                xytext=(0, 8),
                ha="center",
                fontsize=8,
                color=color,
                fontweight="bold" if _disagrees(r) else "normal",
            )
        cx.set_xticks(
            xs,
            [
                f"{r['accel_g_measured']:.1f} g, {r['freq_hz']:.0f} Hz\nslope {np.rad2deg(r['slope_rad']):.0f} deg"
                for r in off_curve
            ],
            fontsize=8,
        )
        top = max(max(r["theory"]["speed_m_s"], r["sim"]["speed_m_s"]) for r in off_curve) * 1e3
        cx.set_ylim(0, 1.35 * top)
        cx.set_xlim(-0.6, len(off_curve) - 0.4)
        cx.set_ylabel("mean conveying speed (mm/s)")
        cx.set_title(f"the other settings (red: off by > {100 * DISAGREE_REL:.0f} % or another motion)", fontsize=9)
        cx.grid(alpha=0.3, axis="y")
        cx.legend(fontsize=8, loc="upper left")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
