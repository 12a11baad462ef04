"""Figures of the throw map (matplotlib, Agg): Fig. 5 (R per throw by edge), Figs. 6-7 (basin), R -> R1 maps.

All radii in metres on the axes are shown in centimetres (the paper's unit) and labelled so.
Files are written atomically through :mod:`feedsim.outputs`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from feedsim.throw.part import ThrowPart

_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]


def _save(fig, path: Path) -> Path:
    from feedsim.outputs import atomic_path

    with atomic_path(path, what="--plot") as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    return Path(path)


# converged / not converged in the basin: black and hollow, never an edge's colour
_CONVERGED = {"color": "k", "marker": "D", "s": 20}
_NOT_CONVERGED = {"facecolors": "none", "edgecolors": "k", "marker": "D", "s": 20, "linewidths": 0.9}


def plot_cycle(part: ThrowPart, s, ls, path: Path, *, state: int | None = None, sim: dict | None = None) -> Path:
    """Fig. 5 (R against throw number for one initial state, coloured by edge) beside the basin (Figs. 6-7).

    ``state``: index into ``ls``'s initial states of the run drawn (default: the largest R).
    ``sim``: optional ``{"edges": (T+1,), "radii": (T+1,)}`` of a MuJoCo run *from that same initial
    state*; it is drawn as crosses, with the analytic map's prediction of every throw from MuJoCo's
    state before it (open circles, the throw-by-throw comparison) and the analytic run from the same
    start (dots) over the same number of throws.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.throw.throwmap import throw_map

    tr = ls.trajectory
    k = int(np.argmax(ls.r0_m)) if state is None else state
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.35, 1]})
    e, r = tr.edges[:, k], tr.r_m[:, k]
    if sim is not None:
        se, sr = np.asarray(sim["edges"]), np.asarray(sim["radii"])
        if se[0] != e[0] or not np.isclose(sr[0], r[0], rtol=0, atol=1e-12):
            raise ValueError(f"sim run starts at ({se[0]}, {sr[0]}), the analytic run at ({e[0]}, {r[0]})")
        ok = se >= 0
        n_sim = int(np.flatnonzero(ok)[-1]) if ok.any() else 0
        e, r = e[: n_sim + 1], r[: n_sim + 1]  # the analytic run over the simulated throws
    n = np.arange(len(e))
    a1.plot(n, 100 * r, "-", lw=0.4, color="0.75", zorder=0)  # throw order (the sawtooth of Fig. 5)
    for i in part.stable_edges:
        m = e == i
        a1.plot(n[m], 100 * r[m], "o", ms=3, color=_COLORS[i % 8], label=f"edge {i}")
    if sim is not None:
        ns = np.arange(len(se))
        for i in part.stable_edges:
            m = se == i
            a1.plot(ns[m], 100 * sr[m], "x", ms=6, mew=1.2, color=_COLORS[i % 8])
        # throw by throw: the map from MuJoCo's state before each throw
        prev = np.flatnonzero(ok[:-1] & ok[1:])
        pred = throw_map(part, se[prev], sr[prev], s)
        for i in part.stable_edges:
            m = pred.valid & (pred.edge1 == i)
            a1.plot(prev[m] + 1, 100 * pred.r1_m[m], "o", ms=8, mfc="none", mew=0.9, color=_COLORS[i % 8])
        miss = pred.valid & (pred.edge1 != se[prev + 1])
        a1.plot([], [], "o", ms=3, color="0.3", label="analytic run from the same start")
        a1.plot([], [], "x", ms=6, color="0.3", label="MuJoCo")
        a1.plot([], [], "o", ms=8, mfc="none", color="0.3", label="map from MuJoCo's previous state")
        sub = f"{int(np.sum(~miss[pred.valid]))}/{int(pred.valid.sum())} throws on the predicted edge"
    else:
        sub = "analytic"
    a1.set_xlabel("throw number")
    a1.set_ylabel("R (cm)")
    cyc = " -> ".join(map(str, ls.cycle)) if ls.cycle else "none"
    a1.set_title(
        f"{part.name} from ({e[0]}, {100 * r[0]:.1f} cm): analytic cycle {cyc}, {ls.throws_per_cycle:.1f} throws\n"
        f"{sub}; colour: edge",
        fontsize=10,
    )
    a1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=3, frameon=False)
    # basin: initial states (diamonds) black where they reach the cycle, hollow where not; the cycle's
    # R band per edge as a bar in that edge's colour
    conv, y = ls.converged, ls.edge0.astype(float)
    a2.scatter(100 * ls.r0_m[conv], y[conv], label=f"reaches the cycle ({int(conv.sum())})", **_CONVERGED)
    a2.scatter(100 * ls.r0_m[~conv], y[~conv], label=f"does not ({int((~conv).sum())})", **_NOT_CONVERGED)
    for i, (lo, hi) in sorted(ls.thickness_m.items()):
        a2.plot(
            [100 * lo, 100 * hi], [i + 0.25, i + 0.25], "-", lw=5, color=_COLORS[i % 8], label=f"cycle band, edge {i}"
        )
    a2.set_yticks(part.stable_edges)
    a2.set_ylim(min(part.stable_edges) - 0.5, max(part.stable_edges) + 0.6)
    a2.set_xlabel("initial R (cm)")
    a2.set_ylabel("initial edge")
    a2.set_title(
        f"basin: {100 * ls.converged_fraction:.0f} % of {len(ls.r0_m)} initial states reach the cycle", fontsize=10
    )
    a2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=2, frameon=False)
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_map(part: ThrowPart, s, payload: dict[str, Any], path: Path) -> Path:
    """The jog/flip map per stable edge (the ``feedsim throw map`` payload): dR = R1 - R against R.

    Jogs (dR > 0, small: circles in the edge's colour) and flips (dR < 0: triangles in the landing
    edge's colour) are both visible on a mm axis, which R1 against R (jogs on the identity line) hides.
    Vertical lines: R_grasp (Prop. 3.3), R_min = max(R_grasp, R_clear) where larger, R_flip, R_max.
    """
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = payload["edges"]
    fig, axes = plt.subplots(1, len(edges), figsize=(4.2 * len(edges), 4.6), squeeze=False, sharey=True)
    for ax, e in zip(axes[0], edges, strict=True):
        r = np.array([q["r"] for q in e["samples"]])
        r1 = np.array([np.nan if q["r1"] is None else q["r1"] for q in e["samples"]])
        kind = [q["kind"] for q in e["samples"]]
        to = [q["edge1"] for q in e["samples"]]
        dr = 1000 * (r1 - r)
        jog = np.array([k == "jog" for k in kind])
        ax.axhline(0.0, color="k", lw=0.6)
        ax.plot(100 * r[jog], dr[jog], "o", ms=3.5, color=_COLORS[e["edge"] % 8], label=f"jog (stays on {e['edge']})")
        for j in sorted({t for t, k in zip(to, kind, strict=True) if k == "flip"}):
            m = np.array([(k == "flip") and t == j for t, k in zip(to, kind, strict=True)])
            ax.plot(100 * r[m], dr[m], "^", ms=5, color=_COLORS[j % 8], label=f"flip to {j}")
        bad = np.array([k is None for k in kind])
        if bad.any():
            ax.plot(100 * r[bad], np.zeros(bad.sum()), "x", ms=5, color="0.5", label="undefined")

        lines = [("R_grasp", e["r_grasp"], {"color": "k", "ls": ":"})]
        if e["r_min"] > e["r_grasp"] + 1e-9:
            lines.append(("R_min", e["r_min"], {"color": "0.5", "ls": ":"}))
        lines += [
            ("R_flip", e["r_flip"], {"color": "k", "ls": "--"}),
            ("R_max", e["r_max"], {"color": "k", "ls": "-."}),
        ]
        for label, x, style in lines:
            if x is not None and math.isfinite(x):
                ax.axvline(100 * x, lw=1.0, label=f"{label} {100 * x:.1f} cm", **style)
        if e["r_flip"] is None or not math.isfinite(e["r_flip"]):
            ax.text(0.5, 0.5, "no flip at this release rate", transform=ax.transAxes, ha="center", fontsize=9)
        ax.set_title(f"thrown from edge {e['edge']}", fontsize=10)
        ax.set_xlabel("R (cm)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=2, frameon=False)
    axes[0][0].set_ylabel("dR = R1 - R (mm)")
    fig.suptitle(
        f"{part.name}: throw map, landing radius change per throw "
        f"(h = {1000 * s.h:.2f} mm, theta_dot = {s.theta_dot:.3f} rad/s)",
        fontsize=11,
    )
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_sim_basin(part: ThrowPart, rows: list[dict], path: Path, *, analytic_cycle: tuple[int, ...]) -> Path:
    """Figs. 6-7 from a ``feedsim sweep 1jag-basin`` table: each seed's initial state, coloured by
    whether the MuJoCo arm reached the analytic cycle (``check.cycle_edge_sequence.passed``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 3.8))
    ok = [r for r in rows if r.get("check.cycle_edge_sequence.passed")]
    bad = [r for r in rows if not r.get("check.cycle_edge_sequence.passed")]
    for group, style, label in ((ok, _CONVERGED, "reaches the cycle"), (bad, _NOT_CONVERGED, "does not")):
        ax.scatter(
            [100 * r["metric.initial_r_m"] for r in group],
            [r["metric.initial_edge"] for r in group],
            label=f"{label} ({len(group)})",
            **style,
        )
    ax.set_yticks(part.stable_edges)
    ax.set_xlabel("initial R (cm)")
    ax.set_ylabel("initial edge")
    cyc = " -> ".join(map(str, analytic_cycle))
    ax.set_title(f"{part.name} on the MuJoCo arm: {len(ok)} of {len(rows)} initial states reach {cyc}", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_design(
    part: ThrowPart,
    edge: int,
    design,
    h: float | None,
    rates: np.ndarray | None,
    path: Path,
    *,
    g: float = -2.2,
    mu: float = 1.0,
    sim: dict | None = None,
    n_states: int = 24,
) -> Path:
    """The throw design: the map over fixed (theta_dot, h) and R against throw number for the design.

    Left: every fixed setting of the search coloured by the share of the last throws that end on
    ``edge`` (1 would be a limit set on the edge alone; -1, grey: map undefined).  Right: R (cm)
    against throw number from ``n_states`` random initial states through the design (``rates``
    rad/s per throw at offset ``h`` m; the closest fixed setting when there is none), each throw
    coloured by its edge, with the release rate on the right axis; ``sim``: MuJoCo runs
    (``{"edges", "radii"}`` ``(n+1, N)``) overlaid as crosses.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.throw.design import random_states, run_schedule

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": [1, 1.6]})
    sc = design.scan
    if sc:
        td = np.degrees([q["theta_dot"] for q in sc])
        hh = 1000 * np.array([q["h"] for q in sc])
        share = np.array([q["edge_share"] for q in sc])
        ok = share >= 0
        im = a1.scatter(td[ok], hh[ok], c=share[ok], cmap="viridis", vmin=0, vmax=1, s=260, marker="s")
        a1.scatter(td[~ok], hh[~ok], c="0.8", s=260, marker="s", label="no flip on the arm (map undefined)")
        for x, y, s_ in zip(td[ok], hh[ok], share[ok], strict=True):
            a1.annotate(f"{s_:.2f}", (x, y), ha="center", va="center", fontsize=7, color="w" if s_ < 0.6 else "k")
        fig.colorbar(im, ax=a1, label=f"share of the last throws on edge {edge}")
        if (~ok).any():
            a1.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    a1.set_xlabel("fixed release rate theta_dot (deg/s)")
    a1.set_ylabel("offset h (mm)")
    a1.set_title(f"fixed settings: limit set on edge {edge} alone needs 1.00", fontsize=10)
    fixed = rates is None
    if fixed:
        if design.closest is None:
            a2.text(0.5, 0.5, "no setting to show", ha="center", transform=a2.transAxes)
            fig.tight_layout()
            out = _save(fig, path)
            plt.close(fig)
            return out
        h = design.closest["h"]
        rates = np.full(250, design.closest["theta_dot"])
        title = "closest fixed setting (no design)"
    else:
        title = "the design"
    e0, r0 = random_states(part, h, mu, n_states, seed=0)
    edges, radii = run_schedule(part, e0, r0, h, rates, g=g, mu=mu)
    n = np.arange(edges.shape[0])
    for i in part.stable_edges:
        m = edges == i
        a2.plot(
            np.broadcast_to(n[:, None], edges.shape)[m],
            100 * radii[m],
            ".",
            ms=2,
            color=_COLORS[i % 8],
            label=f"edge {i}",
        )
    if sim is not None:
        se, sr = np.asarray(sim["edges"]), np.asarray(sim["radii"])
        ns = np.broadcast_to(np.arange(se.shape[0])[:, None], se.shape)
        for i in part.stable_edges:
            m = se == i
            a2.plot(ns[m], 100 * sr[m], "x", ms=2.5, color=_COLORS[i % 8], alpha=0.5)
        a2.plot([], [], "kx", label=f"MuJoCo ({se.shape[1]} states)")
    a2.set_xlabel("throw number")
    a2.set_ylabel("R (cm)")
    on = float(np.mean(edges[-1] == edge))
    a2.set_title(
        f"{part.name}, {title}: h {1000 * h:.1f} mm, {len(rates)} throws; "
        f"{100 * on:.0f} % of {n_states} random states end on edge {edge}",
        fontsize=10,
    )
    a3 = a2.twinx()
    a3.plot(np.arange(1, len(rates) + 1), np.degrees(rates), "k-", lw=0.8)
    a3.set_ylabel("release rate of the throw (deg/s), black line")
    a2.legend(fontsize=8, loc="upper right", markerscale=4)
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out
