"""Sigma between the sampled alphas: the monotonicity its bound rests on, and random alphas off the grid."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from vtrap_brute import placement_safe, trap_passes

from feedsim.bowl import traps
from feedsim.bowl.poses import track_poses
from feedsim.parts3d.library import load_part3d
from feedsim.parts3d.part import make_part

W = 0.045
A_RANGE = (np.deg2rad(20), np.deg2rad(160))
B_RANGE = (np.deg2rad(20), np.deg2rad(175))


def _random_part(n: int, seed: int):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    return make_part(f"rand{n}", trimesh.convex.convex_hull(u * np.array([0.02, 0.012, 0.008])))


def _preps(part, tilt_rad: float = 0.0):
    from feedsim.bowl.poses import gravity_projected

    return [traps.prepare(gravity_projected(p, 0.0, tilt_rad), W) for p in track_poses(part)]


@pytest.mark.parametrize("name", ["l-block", "tetrahedron", "wedge", "random"])
def test_safety_is_monotone_under_trap_inclusion(name):
    """For a fixed apex T(alpha', beta) lies inside T(alpha, beta) when alpha' > alpha: every kind of
    unsafety (forward, backward, topple a/b) must then vanish or stay, never appear.  Checked on
    random placements (against the independent shapely test too) and on whole traps; a violation of
    the monotonicity the Sigma bound rests on fails here."""
    rng = np.random.default_rng(7)
    part = _random_part(24, 3) if name == "random" else load_part3d(name)
    preps = [p for p in _preps(part, np.deg2rad(1.0)) if p.on_track]
    flips = 0
    for _ in range(150):
        prep = preps[rng.integers(len(preps))]
        a = rng.uniform(0.3, 2.6)
        a2 = rng.uniform(a, min(a + 0.4, 3.0))
        b = rng.uniform(a2 + 0.01, 3.1)
        c = prep.c
        x0 = rng.uniform(c[0] + c[1] / np.tan(b), c[0] + c[1] / np.tan(a))
        s1 = traps.placement_state(prep, a, b, x0) == "safe"
        s2 = traps.placement_state(prep, a2, b, x0) == "safe"
        assert not (s1 and not s2), (prep.pose.id, a, a2, b, x0)
        g = prep.features.geometry()
        assert placement_safe(g, c, a, b, x0) <= placement_safe(g, c, a2, b, x0)
        flips += s2 and not s1
        # whole traps: safe at (alpha, beta) => safe at (alpha', beta)
        if traps.trap_safe(prep, a, b):
            assert traps.trap_safe(prep, a2, b), (prep.pose.id, a, a2, b)
    assert flips > 0  # the sample does reach placements that the smaller trap makes safe


@pytest.mark.parametrize("name", ["l-block", "chamfered-peg", "random"])
def test_critical_trap_function_is_non_decreasing(name):
    """F_i^c(alpha) on 25 random sorted alphas never drops by more than the bisection bound."""
    rng = np.random.default_rng(11)
    part = _random_part(24, 3) if name == "random" else load_part3d(name)
    alphas = np.sort(rng.uniform(*A_RANGE, size=25))
    for prep in _preps(part):
        if not prep.on_track:
            continue
        f = np.array([traps.critical_beta(prep, float(a), B_RANGE[1]) for a in alphas])
        # 2 x BETA_TOL_RAD: each value is the lower end of a bisection bracket of that width
        assert np.all(np.diff(f) >= -2 * traps.BETA_TOL_RAD), (prep.pose.id, np.min(np.diff(f)))


def _design(name: str, step_deg: float, beta_range=B_RANGE):
    part = _random_part(24, 5) if name == "random" else load_part3d(name)
    return traps.design(track_poses(part), W, A_RANGE, beta_range, alpha_step_rad=np.deg2rad(step_deg))


@pytest.mark.parametrize("name", ["l-block", "box", "random"])
def test_sigma_between_samples(name):
    """Random alphas off the grid: inside a cell the exact solve feeds the cell's pose, the traps of
    the strip's proven beta range pass exactly that pose on the dense shapely sweep, and every
    critical beta lies between the neighbouring solved alphas' values (the stated bound)."""
    d = _design(name, 4.0)
    s = d.sigma
    assert s is not None and s.cells
    solved = s.alphas
    rng = np.random.default_rng(5)
    tol = traps.BETA_TOL_RAD
    geo = {p.pose.id: (p.features.geometry(), p.c) for p in d.preps if p.on_track}
    grid = set(np.round(d.alphas, 15))
    checked = 0
    for _ in range(8):
        cell = s.cells[rng.integers(len(s.cells))]
        alpha = float(rng.uniform(cell.alpha_from, cell.alpha_to))
        assert round(alpha, 15) not in grid
        sol, crit = traps.solve_alpha(d.preps, alpha, d.beta_range, all_curves=True)
        assert sol is not None and sol.pose == cell.pose == d.fed_pose(alpha), (alpha, cell)
        j = int(np.searchsorted(solved, alpha))
        a, b = float(solved[j - 1]), float(solved[j])
        _, ca = traps.solve_alpha(d.preps, a, d.beta_range, all_curves=True)
        _, cb = traps.solve_alpha(d.preps, b, d.beta_range, all_curves=True)
        ok = np.isfinite(crit)
        assert np.all(ca[ok] <= crit[ok] + 2 * tol) and np.all(crit[ok] <= cb[ok] + 2 * tol)
        if cell.beta_common is not None:
            assert sol.beta_min <= cell.beta_common[0] + 1e-12 and cell.beta_common[1] <= sol.beta_max + 1e-12
        # the strip's proven beta range: above every other pose's value at b, up to the fed pose's at a
        idx = [i for i, p in enumerate(d.preps) if p.pose.id == cell.pose][0]
        lo = max(np.max(np.delete(np.where(np.isfinite(cb), cb, -np.inf), idx)), d.beta_range[0], b)
        hi = ca[idx]
        if hi - lo < 4e-3:
            continue
        beta = float(rng.uniform(lo + 1e-3, hi - 1e-3))  # 1e-3 rad clear of the curves: the grid sweep sees the gaps
        passed = [pid for pid, (g, c) in geo.items() if trap_passes(g, c, alpha, beta, 400)]
        assert passed == [cell.pose], (alpha, beta)
        checked += 1
    assert checked >= 3


def test_sigma_empty_and_undecided_alphas():
    """Outside every cell and undecided strip Sigma is empty; undecided strips are as narrow as stated.
    Beta capped at 120 degrees so that Sigma is empty over part of the alpha range."""
    d = _design("l-block", 4.0, (np.deg2rad(20), np.deg2rad(120)))
    s = d.sigma
    for u0, u1 in s.undecided:
        assert u1 - u0 <= 4 * s.alpha_tol_rad  # merged neighbours of at most alpha_tol each, a few at a crossing
    rng = np.random.default_rng(9)
    covered = [(c.alpha_from, c.alpha_to) for c in s.cells] + list(s.undecided)
    n = 0
    for alpha in rng.uniform(*A_RANGE, size=200):
        if any(lo <= alpha <= hi for lo, hi in covered):
            continue
        sol, _ = traps.solve_alpha(d.preps, float(alpha), d.beta_range)
        assert sol is None and d.fed_pose(float(alpha)) is None, alpha
        n += 1
    # the fed pose changes at each cell end: the solve just inside each end agrees with the cell
    for c in s.cells:
        for a in (c.alpha_from, c.alpha_to):
            sol, _ = traps.solve_alpha(d.preps, a, d.beta_range)
            assert sol is not None and sol.pose == c.pose
    assert n >= 20  # the empty part of the range was sampled


def test_cli_reports_sigma_cells_and_bound(capsys):
    """``vtrap design --json``'s sigma agrees with its sampled solutions; the text states the bound."""
    import json

    from feedsim.cli import main

    argv = ["vtrap", "design", "l-block", "--alpha-range", "0.35,0.8", "--dynamic-alphas", "0"]
    assert main([*argv, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    s = d["sigma"]
    assert s["alpha_tolerance_rad"] == traps.ALPHA_TOL_RAD and s["cells"]
    for sol in d["solutions"]:  # every sampled solution lies in a cell of its pose or an undecided strip
        cells = [c for c in s["cells"] if c["alpha_from"] <= sol["alpha"] <= c["alpha_to"]]
        und = [u for u in s["undecided"] if u[0] <= sol["alpha"] <= u[1]]
        assert [c["pose"] for c in cells] == [sol["pose"]] or und, sol
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "bound: cell ends exact to" in text and "recommended trap: T(" in text


def test_jumps_of_the_top_curve_are_located_and_the_bracket_holds_densely():
    """The box's F^s jumps 1.568 -> 2.678 rad between two grid alphas (audit finding 9): the jump strips
    are split down to the alpha tolerance and listed, so the bracket between solved alphas is small, and
    at dense alphas the true F^s and runner-up lie within [value at the solved alpha below, value at the
    one above] and, outside the listed jumps, within the bracket of the value below."""
    preps = [traps.prepare(p, W) for p in track_poses(load_part3d("box"))]
    d = traps.design([p.pose for p in preps], W, A_RANGE, B_RANGE)
    s = d.sigma
    assert s.jumps, "the box has two jumps of its top curve in 20..160 degrees"
    assert s.beta_bracket_rad <= traps.JUMP_SPLIT_RAD  # was 1.1 rad before jumps were located
    for a0, a1, h in s.jumps:
        assert a1 - a0 <= traps.ALPHA_TOL_RAD and h > traps.JUMP_SPLIT_RAD
    solved = np.asarray(s.alphas)
    top = {float(a): traps._top_two(traps.solve_alpha(preps, float(a), B_RANGE)[1]) for a in solved}
    tol = 2 * traps.BETA_TOL_RAD  # each computed critical beta is a bisection bracket's lower end
    rng = np.random.default_rng(3)
    dense = np.concatenate([rng.uniform(0.44, 0.61, 120), rng.uniform(A_RANGE[0], A_RANGE[1], 60)])
    for a in dense:
        j = int(np.searchsorted(solved, a))
        lo, hi = top[float(solved[j - 1])], top[float(solved[j])]
        _, f_top, f_second = traps._top_two(traps.solve_alpha(preps, float(a), B_RANGE)[1])
        assert lo[1] - tol <= f_top <= hi[1] + tol
        assert lo[2] - tol <= f_second <= hi[2] + tol
        if not any(a0 <= a <= a1 for a0, a1, _ in s.jumps):
            assert f_top - lo[1] <= s.beta_bracket_rad + tol and f_second - lo[2] <= s.beta_bracket_rad + tol
