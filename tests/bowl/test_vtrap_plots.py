"""``vtrap design --poses-plot``'s figure read back from its artists: each fed pose over its best trap,
the poses no trap feeds over the recommended trap, and a figure that says so when no trap exists."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from feedsim.bowl import hopping, plots, traps
from feedsim.bowl.poses import track_poses
from feedsim.cli import main
from feedsim.parts3d.library import load_part3d

# alpha 20-46 deg holds all three of the l-block's cells (pose 5 from 20 deg, 7 from 23 deg, 3 from 26 deg);
# 0.5 deg steps (the CLI's coarsest) and 2 dynamic alphas keep the design to seconds
LBLOCK = ["vtrap", "design", "l-block", "--alpha-range", "0.349,0.8", "--alpha-step", "0.0087", "--dynamic-alphas", "2"]


def _trap(a: float, b: float) -> str:
    return f"T({a:.4f}, {b:.4f}) rad"


def _run(capsys, monkeypatch, tmp_path, argv):
    """The CLI's --poses-plot call, with the design it drew and the Figure it returned captured."""
    seen = {}
    real = plots.plot_poses_over_traps

    def spy(d, path, title, trap=None, **kw):
        seen.update(design=d, trap=trap, fig=real(d, path, title, trap, **kw))
        return seen["fig"]

    monkeypatch.setattr(plots, "plot_poses_over_traps", spy)
    out = tmp_path / "poses.png"
    assert main([*argv, "--poses-plot", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return payload, seen


def _order(fig) -> list[int]:
    return [int(ax.get_gid()[5:]) for ax in fig.axes if (ax.get_gid() or "").startswith("pose:")]


def _cone_trap(ax) -> tuple[float, float]:
    """(alpha, beta) rad of the trap gap drawn in ``ax`` (the dark cone: apex, then the alpha and beta
    edges' ends), read from the patch's vertices."""
    from matplotlib.patches import Polygon

    (cone,) = [
        pt for pt in ax.patches if isinstance(pt, Polygon) and pt.get_facecolor()[:3] == pytest.approx((0.35,) * 3)
    ]
    apex, ea, eb = cone.get_xy()[:3]
    return float(np.arctan2(ea[1] - apex[1], apex[0] - ea[0])), float(np.arctan2(eb[1] - apex[1], apex[0] - eb[0]))


def _panels(fig) -> dict[int, str]:
    gids = [ax.get_gid() for ax in fig.axes if (ax.get_gid() or "").startswith("pose:")]
    assert len(gids) == len(set(gids))  # every pose once
    return {int(ax.get_gid()[5:]): ax.get_title() for ax in fig.axes if (ax.get_gid() or "").startswith("pose:")}


def test_poses_plot_draws_each_fed_pose_over_a_trap_of_its_own(capsys, monkeypatch, tmp_path):
    """The CLI's figure against its own JSON (whatever criterion the CLI passes): every pose has a panel,
    the fed poses first; the recommended trap's pose over that trap; every other fed pose over one of
    the JSON's solutions for it, a trap that feeds that pose alone (traps.check), its L_min as
    hopping.check_solution gives it; the poses no trap feeds over the recommended trap, with their fate."""
    p, seen = _run(capsys, monkeypatch, tmp_path, LBLOCK)
    fed, rec = p["fed_poses"], p["dynamic_trap"]
    assert len(fed) >= 2 and rec is not None  # the l-block: several fed poses, so there is something to show
    panels = _panels(seen["fig"])
    axes = {int(ax.get_gid()[5:]): ax for ax in seen["fig"].axes if (ax.get_gid() or "").startswith("pose:")}
    assert sorted(panels) == [q["id"] for q in p["poses"]]
    assert _order(seen["fig"])[: len(fed)] == fed
    assert _cone_trap(axes[rec["pose"]]) == pytest.approx(
        (rec["alpha"], rec["beta"]), abs=1e-9
    )  # mm vertices -> atan2: round-off ~1e-15
    poses = track_poses(load_part3d("l-block"))
    width = p["width"]
    d = seen["design"]
    assert [(s.pose, s.alpha) for s in d.solutions] == [(s["pose"], s["alpha"]) for s in p["solutions"]]
    for pid in fed:
        title = panels[pid]
        if pid == rec["pose"]:
            a, b = rec["alpha"], rec["beta"]
            assert "recommended trap (dynamic_trap)" in title
            if "tip ratio" in title:  # shown once the CLI passes the payload (trap_info)
                assert f"tip ratio {rec['min_tip_ratio']:.2f}" in title
        else:  # the drawn gap's angles (rad; vertices in mm, round-off only), then matched to the JSON
            a, b = _cone_trap(axes[pid])
            sol = min((s for s in p["solutions"] if s["pose"] == pid), key=lambda s: abs(s["alpha"] - a))
            # 1e-9 rad: the angles come back through mm vertices and atan2, round-off ~1e-15
            assert a == pytest.approx(sol["alpha"], abs=1e-9) and sol["beta_min"] - 1e-9 <= b <= sol["beta_max"] + 1e-9
            a = sol["alpha"]
        assert _trap(a, b) in title and f"({np.rad2deg(a):.1f}, {np.rad2deg(b):.1f}) deg" in title, (pid, title)
        rows = {q["id"]: q["passes"] for q in traps.check(poses, width, a, b)}
        assert rows[pid] and not any(v for k, v in rows.items() if k != pid)  # the trap feeds that pose only
        s = next(s for s in d.solutions if s.pose == pid and abs(s.alpha - a) < 1e-12)  # a is the JSON's float
        L = min(hopping.check_solution(d, s, 0.0, 0.0, beta=b).longest_unsafe_m.values())
        assert f"L_min {L * 1e3:.1f} mm" in title
    rows = {q["id"]: q for q in traps.check(poses, width, rec["alpha"], rec["beta"])}
    for pid in sorted(set(panels) - set(fed)):
        title = panels[pid]
        assert "no trap feeds it" in title and _trap(rec["alpha"], rec["beta"]) in title
        on = next(q["on_track"] for q in p["poses"] if q["id"] == pid)
        assert ("not on the track" in title) if not on else ("rejected (" in title and not rows[pid]["passes"])


def test_best_trap_per_fed_pose_is_the_robust_trap_criterion_on_its_cells(tmp_path, lblock_design):
    """Default criterion (robust_trap, hopping.most_robust) per fed pose, expected traps computed here from
    the design, and checked by brute force: no sampled trap of that pose (most_robust's beta rule, 36
    candidates at most, so only among those it tried) scores higher."""
    poses, d = lblock_design
    fed = sorted({s.pose for s in d.solutions})
    rec = hopping.most_robust(d)
    assert rec is not None and len(fed) >= 2
    trap = (rec[0].pose, rec[0].alpha, rec[1].beta, "recommended trap (robust_trap)")
    fig = plots.plot_poses_over_traps(d, tmp_path / "r.png", "l-block", trap)
    panels = _panels(fig)
    assert _order(fig)[: len(fed)] == fed and sorted(panels) == [p.id for p in poses]
    assert _trap(trap[1], trap[2]) in panels[trap[0]] and "recommended trap (robust_trap)" in panels[trap[0]]
    kinds = set()
    for pid in fed:
        if pid == trap[0]:
            continue
        mine = dataclasses.replace(d, solutions=[s for s in d.solutions if s.pose == pid])
        r = hopping.most_robust(mine)
        title = panels[pid]
        if r is None:  # no trap of its cells survives the fed-pose perturbation: the widest V is shown
            w = max(mine.solutions, key=lambda s: 0.5 * (s.beta_min + s.beta_max) - s.alpha)
            a, b = w.alpha, 0.5 * (w.beta_min + w.beta_max)
            assert "widest V" in title
            kinds.add("widest")
        else:
            a, b = r[0].alpha, r[1].beta
            assert "its best trap" in title
            kinds.add("best")
            score = min(r[1].longest_unsafe_m.values())
            tried = mine.solutions
            if len(tried) > 36:
                tried = [tried[int(round(k))] for k in np.linspace(0, len(tried) - 1, 36)]
            for s in tried:
                cap = hopping.fed_pose_margin_beta(d, s, wall_gap_m=0.0005, yaw_rad=np.deg2rad(1.0))
                if min(s.beta_max, cap) > s.beta_min:
                    c = hopping.check_solution(d, s, 0.0, 0.0, beta=0.5 * (s.beta_min + min(s.beta_max, cap)))
                    assert min(c.longest_unsafe_m.values()) <= score  # the same arithmetic: exact
            assert f"L_min {score * 1e3:.1f} mm" in title
        assert _trap(a, b) in title, (pid, title)
    assert kinds  # at least one fed pose other than the recommended one was checked


def test_no_trap_figure_says_so_in_words(capsys, monkeypatch, tmp_path):
    """The audit's repro (beta range 0.36-0.4 rad): no solution, so the figure states it and draws every
    pose on the bare track (no trap gap, no apex), not an empty canvas."""
    from matplotlib.patches import Polygon

    argv = ["vtrap", "design", "l-block", "--beta-range", "0.36,0.4", "--dynamic-alphas", "0", "--alpha-step", "0.0087"]
    p, seen = _run(capsys, monkeypatch, tmp_path, argv)
    assert p["solutions"] == [] and seen["trap"] is None
    fig = seen["fig"]
    (msg,) = [ax for ax in fig.axes if ax.get_gid() == "no-trap-message"]
    text = " ".join(t.get_text() for t in msg.texts)
    assert "No trap" in text and "Sigma is empty" in text
    assert f"[{np.rad2deg(0.36):.2f}, {np.rad2deg(0.4):.2f}] deg" in text  # the beta range asked for
    panels = _panels(fig)
    assert sorted(panels) == [q["id"] for q in p["poses"]]
    for ax in fig.axes:
        if ax is msg:
            continue
        assert "no trap" in ax.get_title()
        assert not [ln for ln in ax.get_lines() if ln.get_marker() == "v"]  # no apex drawn
        poly = [pt for pt in ax.patches if isinstance(pt, Polygon)]
        assert all(pt.get_facecolor()[:3] != pytest.approx((0.35, 0.35, 0.35)) for pt in poly)  # no trap gap


@pytest.fixture(scope="module")
def lblock_design():
    poses = track_poses(load_part3d("l-block"))
    return poses, traps.design(poses, 0.045, (0.349, 0.8), (np.deg2rad(20), np.deg2rad(175)), alpha_step_rad=0.0087)


def test_a_passed_criterion_chooses_each_fed_pose_trap(tmp_path, lblock_design):
    """``choose`` decides the fed poses' traps (here: each pose's first sampled alpha, mid-beta) and its
    margins are shown; a criterion answering for another pose is refused."""
    poses, d = lblock_design
    fed = sorted({s.pose for s in d.solutions})

    def first(dd):
        s = dd.solutions[0]
        return {
            "pose": s.pose,
            "alpha": s.alpha,
            "beta": 0.5 * (s.beta_min + s.beta_max),
            "min_tip_ratio": 1.234,
            "beta_margin_rad": 0.0456,
        }

    fig = plots.plot_poses_over_traps(d, tmp_path / "c.png", "l-block", None, choose=first, criterion="first alpha")
    panels = _panels(fig)
    assert sorted(panels) == [p.id for p in poses]
    for pid in fed:
        s = next(s for s in d.solutions if s.pose == pid)
        t = panels[pid]
        assert (
            _trap(s.alpha, 0.5 * (s.beta_min + s.beta_max)) in t
            and "tip ratio 1.23" in t
            and "beta margin 0.0456 rad" in t
        )
    for pid in set(panels) - set(fed):  # no recommended trap given: drawn on the bare track
        assert "no trap" in panels[pid]
    assert "first alpha" in fig._suptitle.get_text()
    with pytest.raises(ValueError, match="returned pose"):
        plots.plot_poses_over_traps(d, tmp_path / "x.png", "l-block", None, choose=lambda dd: {**first(dd), "pose": -1})


def test_designed_layout_keeps_every_pose_over_the_one_trap(tmp_path, lblock_design):
    """The earlier figure stays available: every pose over ``trap``, its fate as traps.check says."""
    poses, d = lblock_design
    s = next(s for s in d.solutions if s.pose == 3)
    a, b = s.alpha, 0.5 * (s.beta_min + s.beta_max)
    fig = plots.plot_poses_over_traps(d, tmp_path / "d.png", "l-block", (3, a, b, "a trap"), layout="designed")
    rows = {q["id"]: q for q in traps.check(poses, 0.045, a, b)}
    panels = _panels(fig)
    assert sorted(panels) == sorted(rows)
    for pid, t in panels.items():
        if not traps.prepare(next(p for p in poses if p.id == pid), 0.045).on_track:
            assert "not on the track" in t
        else:
            assert ("passes" in t) == rows[pid]["passes"]
    assert _trap(a, b) in fig._suptitle.get_text()


def test_trap_space_marks_each_fed_pose_trap(tmp_path, lblock_design):
    """Fig. 6 with the per-pose traps as marks: one mark artist per fed pose other than the recommended
    one, at that pose's (alpha, beta) in degrees, inside a Sigma cell that feeds it."""
    _, d = lblock_design
    rec = hopping.most_robust(d)
    trap = (rec[0].pose, rec[0].alpha, rec[1].beta, "recommended trap (robust_trap)")
    panels = plots.pose_traps(d, trap)
    marks = {"robust_trap": (trap[1], trap[2]), **plots.trap_marks(panels)}
    fed_others = sorted({s.pose for s in d.solutions} - {trap[0]})
    assert len(marks) == 1 + len(fed_others)
    (ax,) = plots.plot_trap_space(d, tmp_path / "ts.png", "l-block", marks).axes
    for pid in fed_others:
        (label,) = [k for k in marks if k.startswith(f"pose {pid}: ")]
        (ln,) = [ln for ln in ax.get_lines() if ln.get_gid() == f"mark:{label}"]
        x, y = ln.get_xydata()[0]
        s = next(
            s for s in d.solutions if s.pose == pid and np.isclose(np.rad2deg(s.alpha), x, rtol=1e-12)
        )  # rad2deg only
        assert np.rad2deg(s.beta_min) <= y <= np.rad2deg(s.beta_max)  # in the cell feeding pid
