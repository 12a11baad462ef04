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


def plot_cycle(part: ThrowPart, s, ls, path: Path, *, state: int | None = None, sim: dict | None = None) -> Path:
    """Fig. 5 (R against throw number for one initial state, coloured by edge) beside the basin (Figs. 6-7).

    ``sim``: optional ``{"edges": (T+1,), "radii": (T+1,)}`` of a MuJoCo run to overlay (crosses).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = ls.trajectory
    k = int(np.argmax(ls.r0_m)) if state is None else state
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    e, r = tr.edges[:, k], tr.r_m[:, k]
    n = np.arange(len(e))
    a1.plot(n, 100 * r, "-", lw=0.4, color="0.75", zorder=0)  # throw order (the sawtooth of Fig. 5)
    for i in part.stable_edges:
        m = e == i
        a1.plot(n[m], 100 * r[m], "o", ms=3, color=_COLORS[i % 8], label=f"edge {i} (analytic)")
    if sim is not None:
        se, sr = np.asarray(sim["edges"]), np.asarray(sim["radii"])
        for i in part.stable_edges:
            m = se == i
            a1.plot(np.arange(len(se))[m], 100 * sr[m], "x", ms=5, color=_COLORS[i % 8])
        a1.plot([], [], "kx", label="MuJoCo")
    a1.set_xlabel("throw number")
    a1.set_ylabel("R (cm)")
    cyc = " -> ".join(map(str, ls.cycle)) if ls.cycle else "none"
    a1.set_title(
        f"{part.name}: from ({tr.edges[0, k]}, {100 * tr.r_m[0, k]:.1f} cm); cycle {cyc}, "
        f"{ls.throws_per_cycle:.1f} throws"
    )
    a1.legend(fontsize=8)
    # basin: initial states (diamonds) coloured by convergence, the cycle's R bands per edge
    for i in part.stable_edges:
        m = ls.edge0 == i
        a2.scatter(
            100 * ls.r0_m[m & ls.converged], np.full((m & ls.converged).sum(), i), marker="D", s=18, color="tab:green"
        )
        a2.scatter(
            100 * ls.r0_m[m & ~ls.converged], np.full((m & ~ls.converged).sum(), i), marker="D", s=18, color="tab:red"
        )
    for i, (lo, hi) in ls.thickness_m.items():
        a2.plot([100 * lo, 100 * hi], [i + 0.15, i + 0.15], "-", lw=4, color=_COLORS[i % 8])
    a2.set_yticks(part.stable_edges)
    a2.set_xlabel("initial R (cm)")
    a2.set_ylabel("initial edge")
    a2.set_title(
        f"basin: {100 * ls.converged_fraction:.0f} % of {len(ls.r0_m)} states reach the cycle "
        "(green); bars: cycle bands"
    )
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_map(part: ThrowPart, s, payload: dict[str, Any], path: Path) -> Path:
    """The jog/flip map R -> R1 per stable edge (the ``feedsim throw map`` payload), with R_flip, R_max."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = payload["edges"]
    fig, axes = plt.subplots(1, len(edges), figsize=(4 * len(edges), 4), squeeze=False)
    for ax, e in zip(axes[0], edges, strict=True):
        r = np.array([q["r"] for q in e["samples"]])
        r1 = np.array([np.nan if q["r1"] is None else q["r1"] for q in e["samples"]])
        kind = [q["kind"] for q in e["samples"]]
        to = [q["edge1"] for q in e["samples"]]
        jog = np.array([k == "jog" for k in kind])
        ax.plot(100 * r, 100 * r, "k:", lw=0.8, label="R1 = R")
        ax.plot(100 * r[jog], 100 * r1[jog], "o", ms=3, color=_COLORS[e["edge"] % 8], label="jog")
        for j in sorted({t for t, k in zip(to, kind, strict=True) if k == "flip"}):
            m = np.array([(k == "flip") and t == j for t, k in zip(to, kind, strict=True)])
            ax.plot(100 * r[m], 100 * r1[m], "^", ms=4, color=_COLORS[j % 8], label=f"flip to {j}")
        ax.axvline(100 * e["r_flip"], color="gray", lw=0.8)
        ax.axvline(100 * e["r_max"], color="gray", lw=0.8, ls="--")
        ax.set_title(f"edge {e['edge']}: R_flip {100 * e['r_flip']:.1f}, R_max {100 * e['r_max']:.1f} cm", fontsize=9)
        ax.set_xlabel("R (cm)")
        ax.set_ylabel("R1 (cm)")
        ax.legend(fontsize=7)
    fig.suptitle(f"{part.name}: throw map (h = {1000 * s.h:.2f} mm, theta_dot = {s.theta_dot:.3f} rad/s)")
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
    for group, color, label in ((ok, "tab:green", "reaches the cycle"), (bad, "tab:red", "does not")):
        ax.scatter(
            [100 * r["metric.initial_r_m"] for r in group],
            [r["metric.initial_edge"] for r in group],
            marker="D",
            s=22,
            color=color,
            label=f"{label} ({len(group)})",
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
