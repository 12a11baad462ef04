"""Figures of the V-trap design (matplotlib, Agg): the trap space (the paper's Fig. 6), each fed pose
over its best trap with the poses no trap feeds over the recommended one (or every pose over the
designed trap), and the conveying speed against drive amplitude.  Angles are drawn in degrees (and
stated in radians where the design's output gives them), lengths in millimetres.  Every ``plot_*``
returns its (closed) Figure, so that tests can read what was drawn."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from feedsim.bowl.traps import Design, PreparedPose, unsafe_intervals

if TYPE_CHECKING:
    from matplotlib.figure import Figure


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
) -> Figure:
    """Fig. 6: every pose's critical curve F_i^c and Sigma's cells coloured by the fed pose.

    ``marks``: label -> (alpha, beta) radians, traps drawn as markers (the designed ``dynamic_trap``),
    each a Line2D labelled ``label`` with gid ``"mark:<label>"`` at (alpha, beta) in degrees.  Returns the
    (closed) Figure.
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
    syms = ("k*", "kD", "kP", "ks", "kX", "k^", "kh", "kp")
    for n, (label, (ma, mb)) in enumerate((marks or {}).items()):  # every mark drawn (symbols cycle)
        sym = syms[n % len(syms)]
        ax.plot(np.rad2deg(ma), np.rad2deg(mb), sym, ms=12, mfc="gold", label=label, gid=f"mark:{label}")
    b0, b1 = np.rad2deg(design.beta_range)
    ax.set_ylim(max(b0, a_deg.min()) - 2, min(b1, 180) + 2)
    ax.set_xlim(a_deg.min() - 1, a_deg.max() + 1)  # 1 deg past the range: marks at its ends stay whole
    ax.set_xlabel("alpha (deg): left trap edge angle")
    ax.set_ylabel("beta (deg): right trap edge angle")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="lower right")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return fig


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


TrapChooser = Callable[[Design], "Mapping[str, Any] | None"]
"""A trap criterion: a design (Sigma cut to one fed pose) -> that criterion's trap as a dict with ``pose``,
``alpha``, ``beta`` (radians) and optional margins (``min_tip_ratio``), or None; e.g. :func:`robust_trap`,
or ``vtrap design``'s ``_dynamic_trap`` (``hopping.robust_dynamic``) with the design's drive bound."""


def restricted(design: Design, pose: int) -> Design:
    """``design`` with Sigma cut to the sampled solutions that feed ``pose`` (every other field shared).

    The input of a trap criterion asked for one fed pose's best trap: ``most_robust`` and
    ``robust_dynamic`` then choose among that pose's cells only, by their own score.
    """
    return dataclasses.replace(design, solutions=[s for s in design.solutions if s.pose == pose])


def robust_trap(design: Design) -> dict | None:
    """``vtrap design``'s ``robust_trap`` criterion (:func:`feedsim.bowl.hopping.most_robust`, quasi-static,
    its defaults: fed pose 0.5 mm off the wall and turned +-1 deg) as a dict: ``pose``, ``alpha``, ``beta``
    (rad), ``min_unsafe_stretch_m`` (m, the score); None when no solution qualifies."""
    from feedsim.bowl import hopping

    r = hopping.most_robust(design)
    if r is None:
        return None
    s, chk = r
    return {
        "pose": int(s.pose),
        "alpha": float(s.alpha),
        "beta": float(chk.beta),
        "min_unsafe_stretch_m": min(chk.longest_unsafe_m.values(), default=None),
    }


@dataclass(frozen=True)
class PanelTrap:
    """The trap one pose is drawn over in :func:`plot_poses_over_traps` (angles in radians).

    Attributes:
        pose: the pose id.
        alpha, beta: the trap, None for none (no trap exists, or no recommended one for an unfed pose).
        role: ``"best"`` (the criterion's choice among the cells feeding ``pose``), ``"recommended"``
            (the design's recommended trap: for its fed pose, its best trap; for a pose no trap feeds,
            the trap it meets), ``"widest"`` (a fed pose no trap of which meets the criterion: its widest
            V, :func:`best_traps`), ``"none"``.
        fed: Sigma feeds ``pose`` somewhere.
        min_unsafe_stretch_m: fed pose: the shortest longest-unsafe stretch of the poses its trap rejects
            (m; the largest hop the trap tolerates, ``hopping.check_solution``); other pose: its own
            longest unsafe stretch (m; 0 when the trap passes it); None without a trap.
        beta_margin_rad: fed pose: the criterion's ``beta_margin_rad`` where it gives one (``dynamic_trap``),
            else the distance of beta to Sigma's bounds at alpha, the upper one capped by the fed pose 0.5 mm
            off the wall and turned +-1 deg (rad; negative: the trap fails that test; see ``_margins``).
        tip_ratio: the criterion's smallest tip ratio (``dynamic_trap``'s ``min_tip_ratio``), if it gave one.
    """

    pose: int
    alpha: float | None
    beta: float | None
    role: str
    fed: bool
    min_unsafe_stretch_m: float | None = None
    beta_margin_rad: float | None = None
    tip_ratio: float | None = None


def _margins(design: Design, pose: int, alpha: float, beta: float, fed: bool) -> tuple[float | None, float | None]:
    """(min unsafe stretch m, beta margin rad) of ``pose`` over T(alpha, beta); see :class:`PanelTrap`.

    Beta margin (fed pose): min(beta - beta_min, min(beta_max, cap) - beta) with Sigma's bounds at alpha and
    cap the fed pose's critical beta 0.5 mm off the wall, turned +-1 deg (``hopping.fed_pose_margin_beta``
    at ``most_robust``'s defaults); negative where the trap fails that test; None where alpha is not a
    sampled solution of ``pose``.
    """
    from feedsim.bowl import hopping
    from feedsim.bowl.traps import AlphaSolution

    if not fed:
        prep = next(p for p in design.preps if p.pose.id == pose)
        if not prep.on_track:
            return None, None
        iv = [(a, b) for a, b, _ in unsafe_intervals(prep, alpha, beta)]
        return hopping.longest_unsafe(iv), None
    sol = next((s for s in design.solutions if s.pose == pose and abs(s.alpha - alpha) <= 1e-12), None)
    chk = hopping.check_solution(design, sol or AlphaSolution(alpha, pose, beta, beta), 0.0, 0.0, beta=beta)
    L = min(chk.longest_unsafe_m.values(), default=None)
    if sol is None:
        return L, None
    cap = hopping.fed_pose_margin_beta(design, sol, wall_gap_m=hopping.FED_WALL_GAP_M, yaw_rad=hopping.FED_YAW_RAD)
    return L, float(min(beta - sol.beta_min, min(sol.beta_max, cap) - beta))


def pose_traps(
    design: Design,
    trap: tuple[int, float, float, str] | None = None,
    *,
    choose: TrapChooser | None = None,
    trap_info: Mapping[str, Any] | None = None,
) -> list[PanelTrap]:
    """Per pose, the trap :func:`plot_poses_over_traps` draws it over: the fed poses first (ascending id),
    then the others (ascending id), so every pose appears once.

    A fed pose: its best trap, ``choose`` (default :func:`robust_trap`) applied to :func:`restricted`
    ``(design, pose)``, the same criterion as the design's recommendation applied to that pose's cells
    only; the recommended trap's own fed pose keeps ``trap`` itself (the design's choice).  A pose no trap
    feeds: ``trap`` (None: no trap).  ``trap``: (fed pose, alpha, beta, name) as ``vtrap design`` passes it;
    ``trap_info``: the recommended trap's payload (its ``min_tip_ratio`` is shown).
    """
    choose = robust_trap if choose is None else choose
    fed = sorted({s.pose for s in design.solutions})
    widest = best_traps(design)
    out: list[PanelTrap] = []
    for pid in fed:
        tip = None
        if trap is not None and trap[0] == pid:
            a, b, role = float(trap[1]), float(trap[2]), "recommended"
            info = trap_info or {}
            tip = info.get("min_tip_ratio")
        else:
            r = choose(restricted(design, pid))
            if r is not None and int(r["pose"]) != pid:
                raise ValueError(f"the trap criterion returned pose {r['pose']} for pose {pid}'s cells")
            info = r or {}
            if r is None:
                (a, b), role = widest[pid], "widest"
            else:
                a, b, role, tip = float(r["alpha"]), float(r["beta"]), "best", r.get("min_tip_ratio")
        L, bm = _margins(design, pid, a, b, True)
        bm = info.get("beta_margin_rad", bm)  # the criterion's own (dynamic_trap: also its tilted-track cap)
        out.append(PanelTrap(pid, a, b, role, True, L, bm, None if tip is None else float(tip)))
    for prep in sorted(design.preps, key=lambda p: p.pose.id):
        pid = prep.pose.id
        if pid in fed:
            continue
        if trap is None:
            out.append(PanelTrap(pid, None, None, "none", False))
            continue
        L, _ = _margins(design, pid, float(trap[1]), float(trap[2]), False)
        out.append(PanelTrap(pid, float(trap[1]), float(trap[2]), "recommended", False, L))
    return out


def trap_marks(panels: list[PanelTrap]) -> dict[str, tuple[float, float]]:
    """The fed poses' own traps of :func:`pose_traps` as :func:`plot_trap_space` marks: label ->
    (alpha, beta) radians, the recommended trap left out (its caller marks it under its own name)."""
    what = {"best": "best trap", "widest": "widest V"}
    return {
        f"pose {p.pose}: {what[p.role]}": (p.alpha, p.beta)
        for p in panels
        if p.fed and p.role in what and p.alpha is not None and p.beta is not None
    }


def _outline(ax, prep: PreparedPose, color) -> None:
    """``prep``'s floor features as faint outlines (another pose, drawn for comparison)."""
    from matplotlib.patches import Polygon as MplPolygon

    f = prep.features
    kw = {"color": color, "alpha": 0.45, "lw": 0.7, "zorder": 1.5}
    for poly in f.polygons:
        ax.add_patch(MplPolygon(poly * 1e3, closed=True, fill=False, ls="--", **kw))
    for s in f.segments:
        ax.plot(*(s * 1e3).T, ls="--", **kw)
    for p in f.points:
        ax.plot(*(p * 1e3), "o", ms=3, mfc="none", mec=color, alpha=0.45)


def _pose_panel(ax, prep: PreparedPose, alpha: float | None, beta: float | None, color) -> tuple[float, str]:
    """Draw the track floor, T(alpha, beta) (none when None) and ``prep`` at :func:`shown_placement`;
    returns (apex x0 m, placement state)."""
    from matplotlib.patches import Polygon as MplPolygon

    w = prep.width_m * 1e3
    c = prep.c
    ax.axhspan(0, w, color="0.9", zorder=0)
    x0, state = (np.nan, "no trap")
    if alpha is not None and beta is not None:
        x0, state = shown_placement(prep, alpha, beta)
        apex = np.array([x0 * 1e3, 0.0])
        cone = [
            apex,
            apex + w / np.sin(alpha) * np.array([-np.cos(alpha), np.sin(alpha)]),  # both edges up to y = width
            apex + w / np.sin(beta) * np.array([-np.cos(beta), np.sin(beta)]),
        ]
        ax.add_patch(MplPolygon(cone, closed=True, fc="0.35", ec="none", alpha=0.6, zorder=0.5))
        ax.plot(*apex, "kv", ms=7)
    _draw_features(ax, prep, color)
    ax.axhline(0, color="k", lw=2)
    span = max(prep.scale * 1e3, w)
    ax.set_xlim(c[0] * 1e3 - span, c[0] * 1e3 + span)
    ax.set_ylim(-3, w + 3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm), parts travel +x", fontsize=8)
    ax.set_ylabel("y (mm), wall at 0", fontsize=8)
    ax.tick_params(labelsize=7)
    return x0, state


def _trap_text(a: float, b: float) -> str:
    return f"T({a:.4f}, {b:.4f}) rad = ({np.rad2deg(a):.1f}, {np.rad2deg(b):.1f}) deg"


def _panel_title(pt: PanelTrap, x0: float, state: str, name: str, on_track: bool) -> str:
    if pt.alpha is None or pt.beta is None:
        return f"pose {pt.pose}: {'on the track' if on_track else 'not on the track'}, no trap"
    trap = _trap_text(pt.alpha, pt.beta)
    if pt.fed:
        head = {
            "recommended": f"pose {pt.pose} fed: {name}",
            "best": f"pose {pt.pose} fed: its best trap",
            "widest": f"pose {pt.pose} fed: widest V (none meets the criterion)",
        }[pt.role]
        m = []
        if pt.min_unsafe_stretch_m is not None:
            m.append(f"L_min {pt.min_unsafe_stretch_m * 1e3:.1f} mm")
        if pt.beta_margin_rad is not None:
            m.append(f"beta margin {pt.beta_margin_rad:.4f} rad")
        if pt.tip_ratio is not None:
            m.append(f"tip ratio {pt.tip_ratio:.2f}")
        return f"{head}\n{trap}\nmargin: {', '.join(m) or 'n/a'}"
    verdict = {"safe": "passes", "off_track": "not on the track"}.get(state, f"rejected ({state})")
    tail = "" if pt.min_unsafe_stretch_m is None else f", L {pt.min_unsafe_stretch_m * 1e3:.1f} mm"
    return f"pose {pt.pose} (no trap feeds it): {name}\n{trap}\n{verdict} at apex x0 = {x0 * 1e3:+.1f} mm{tail}"


def _no_trap_text(design: Design) -> str:
    a0, a1 = np.rad2deg(design.alphas[[0, -1]])
    b0, b1 = np.rad2deg(design.beta_range)
    step = np.rad2deg(design.alphas[1] - design.alphas[0]) if len(design.alphas) > 1 else 0.0
    return (
        "No trap T(alpha, beta) feeds exactly one pose: Sigma is empty\n"
        f"for alpha in [{a0:.2f}, {a1:.2f}] deg (sampled every {step:.3f} deg) and beta in [{b0:.2f}, {b1:.2f}] deg.\n"
        "Every pose is drawn below on the bare track (no trap); widen --alpha-range / --beta-range."
    )


def plot_poses_over_traps(
    design: Design,
    path: Path,
    title: str,
    trap: tuple[int, float, float, str] | None = None,
    *,
    choose: TrapChooser | None = None,
    criterion: str = "robust_trap (hopping.most_robust)",
    trap_info: Mapping[str, Any] | None = None,
    layout: str = "per_pose",
) -> Figure:
    """Each fed pose over its best trap, the poses no trap feeds over the recommended trap (``vtrap design
    --poses-plot``); returns the (closed) matplotlib Figure, one visible Axes per pose.

    Args:
        design: the trap space; lengths drawn in mm (x along the track, C_i at x = 0; y from the wall).
        trap: (fed pose, alpha, beta, name) of the recommended trap (radians), as ``vtrap design`` passes it.
        choose, criterion: the trap criterion per fed pose (:data:`TrapChooser`, default
            :func:`robust_trap`) and its name in the figure: pass the one that chose ``trap``.
        trap_info: the recommended trap's payload (``min_tip_ratio`` shown on its panel).
        layout: ``"per_pose"`` (default: the panels of :func:`pose_traps`, each fed pose with the others'
            outlines faint, one row per group) or ``"designed"`` (every pose over ``trap``, at the apex
            placement of :func:`shown_placement`, which each panel states).
    Without any solution the figure says so in words above every pose on the bare track.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from feedsim.outputs import save_figure

    if layout not in ("per_pose", "designed"):
        raise ValueError(f"layout must be 'per_pose' or 'designed', not {layout!r}")
    if trap is None:
        layout = "per_pose"  # nothing to draw every pose over
    preps = {p.pose.id: p for p in design.preps}
    cols = _colors(len(design.preps))
    name = "the recommended trap" if trap is None else trap[3]
    if not design.solutions:
        panels = [PanelTrap(pid, None, None, "none", False) for pid in sorted(preps)]
        groups = [panels]
    elif layout == "designed":
        panels = [PanelTrap(pid, float(trap[1]), float(trap[2]), "recommended", False) for pid in sorted(preps)]
        groups = [panels]
    else:
        panels = pose_traps(design, trap, choose=choose, trap_info=trap_info)
        groups = [[p for p in panels if p.fed], [p for p in panels if not p.fed]]
        groups = [g for g in groups if g]
    ncol = min(3, max(len(g) for g in groups))
    rows = [int(np.ceil(len(g) / ncol)) for g in groups]
    text_row = 0 if design.solutions else 1
    nrow = sum(rows) + text_row
    row_in = 3.8 if design.solutions else 2.9  # 3-line panel titles need the height; 1-line ones do not
    fig = plt.figure(figsize=(4.9 * ncol, row_in * nrow + 1.0))
    gs = fig.add_gridspec(nrow, ncol, height_ratios=[0.45] * text_row + [1.0] * sum(rows))
    if text_row:
        tax = fig.add_subplot(gs[0, :])
        tax.set_axis_off()
        tax.text(0.5, 0.5, _no_trap_text(design), ha="center", va="center", fontsize=11, wrap=True)
        tax.set_gid("no-trap-message")
    r0 = text_row
    for g, nr in zip(groups, rows, strict=True):
        for i, pt in enumerate(g):
            ax = fig.add_subplot(gs[r0 + i // ncol, i % ncol])
            ax.set_gid(f"pose:{pt.pose}")
            prep = preps[pt.pose]
            if pt.fed:
                for q in design.preps:
                    if q.pose.id != pt.pose:
                        _outline(ax, q, cols[q.pose.id])
            x0, state = _pose_panel(ax, prep, pt.alpha, pt.beta, cols[pt.pose])
            if layout == "designed" and design.solutions:
                verdict = {"safe": "passes", "off_track": "not on the track"}.get(state, f"rejected ({state})")
                t = f"pose {pt.pose}{' (fed)' if pt.pose == trap[0] else ''}: {verdict}"
                ax.set_title(f"{t}\napex x0 = {x0 * 1e3:+.1f} mm (C at x = 0)", fontsize=9)
            else:
                ax.set_title(_panel_title(pt, x0, state, name, prep.on_track), fontsize=8)
        r0 += nr
    key = "dark: the trap's gap, light: the floor left, +: centre of mass C_i (x = 0), v: the apex"
    if not design.solutions:
        head = f"{title}\nlight: the track floor, +: centre of mass C_i (x = 0); no trap drawn"
    elif layout == "designed":
        head = f"{title}\n{trap[3]} {_trap_text(trap[1], trap[2])}\n{key}"
    else:
        head = (
            f"{title}\nfed poses (first row), each over its best trap by the {criterion} criterion; "
            f"then the poses no trap feeds, over {name if name.startswith('the ') else 'the ' + name}\n"
            "L_min: the shortest longest-unsafe stretch of the rejected poses (the largest hop tolerated)\n"
            "beta margin: the criterion's, else to Sigma's bounds at alpha (upper: the fed pose 0.5 mm off the "
            "wall, +-1 deg; negative: fails it)\n"
            f"{key}, dashed: the other poses' outlines"
        )
    fig.suptitle(head, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return fig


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
