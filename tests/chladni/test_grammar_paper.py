"""Manipulation grammar of section 6.2: Table 2 (equilibria), Table 3 (transitions), the outcomes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.chladni.fields import paper_vocabulary
from feedsim.chladni.grammar import GrammarPlanner, claim11_candidates, is_start, operators_from
from feedsim.planar import builtin_part

VOCAB = {k: paper_vocabulary()[k] for k in "ABCD"}

# Table 2 (paper units: 1 unit = 0.02 m), theta as printed
TABLE2 = {
    "R10": {
        1: ("AB", 3, 2, 0.97),
        2: ("AB", 3, 2, 2.18),
        3: ("BA", 3, 2, 2.54),
        4: ("BA", 3, 2, 0.61),
        5: ("CD", 0, 0, 2.01),
        6: ("CD", 0, 0, 0.08),
        7: ("DC", 0, 0, 0.44),
        8: ("DC", 0, 0, 1.65),
    },
    "R20": {
        1: ("AB", 3, 2, 1.29),
        2: ("AB", 3, 2, 1.85),
        3: ("BA", 3, 2, 2.86),
        4: ("BA", 3, 2, 0.28),
        5: ("CD", 0, 0, 2.34),
        6: ("CD", 0, 0, 2.90),
        7: ("DC", 0, 0, 0.77),
        8: ("DC", 0, 0, 1.33),
    },
}
# Table 3: from paper equilibrium (row) by operator AB, BA, CD, DC (columns) to paper equilibrium
TABLE3 = {
    "R10": [
        [1, 4, 6, 7],
        [2, 3, 5, 8],
        [2, 3, 5, 8],
        [1, 4, 6, 7],
        [2, 3, 5, 8],
        [1, 4, 6, 7],
        [1, 4, 6, 7],
        [2, 3, 5, 8],
    ],
    "R20": [
        [1, 4, 5, 8],
        [2, 3, 5, 8],
        [2, 3, 6, 7],
        [1, 4, 6, 7],
        [2, 3, 5, 8],
        [2, 3, 6, 7],
        [1, 4, 6, 7],
        [1, 4, 5, 8],
    ],
}


@pytest.fixture(scope="module")
def results():
    return {n: GrammarPlanner(builtin_part(n), VOCAB).plan() for n in ("R10", "R20", "R30")}


def _paper_index(name, eq):
    """The Table 2 number of our equilibrium (same operator, position, theta mod pi within 0.01)."""
    hits = []
    for k, (op, x, y, th) in TABLE2[name].items():
        d = abs((eq.pose[2] - th + math.pi / 2) % math.pi - math.pi / 2)
        if op == eq.operator and np.hypot(eq.pose[0] - 0.02 * x, eq.pose[1] - 0.02 * y) < 1e-6 and d <= 0.01:
            hits.append(k)
    assert len(hits) == 1, (name, eq)
    return hits[0]


def test_operators_are_the_orthogonal_pairs():
    assert [op.name for op in operators_from(VOCAB)] == ["AB", "BA", "CD", "DC"]


@pytest.mark.parametrize("name", ["R10", "R20"])
def test_table2_equilibria(results, name):
    res = results[name]
    assert len(res.equilibria) == 8
    got = sorted(_paper_index(name, e) for e in res.equilibria)
    assert got == list(range(1, 9))  # every Table 2 entry, each once (positions to 1e-6 m, theta to 0.01 rad)
    # simulated equilibria agree with Claim 11's candidates (first-order settle tolerance)
    assert res.max_claim11_error[0] < 1e-6 and res.max_claim11_error[1] < 1e-4


@pytest.mark.parametrize("name", ["R10", "R20"])
def test_table3_transitions(results, name):
    res = results[name]
    to_paper = {e.index: _paper_index(name, e) for e in res.equilibria}
    from_paper = {v: k for k, v in to_paper.items()}
    cols = [res.operators.index(op) for op in ("AB", "BA", "CD", "DC")]
    for row in range(8):
        ours = res.table[from_paper[row + 1] - 1]
        got = [sorted(to_paper[i] for i in ours[c]) for c in cols]
        assert got == [[t] for t in TABLE3[name][row]], (name, row + 1)


def test_outcomes_r30_one_operator_r20_two_r10_none(results):
    r30, r20, r10 = results["R30"], results["R20"], results["R10"]
    assert r30.plan is not None and len(r30.plan) == 1
    assert r20.plan is not None and len(r20.plan) == 2
    assert r10.plan is None
    # R10: every reachable state keeps two equilibria (the search's proof that no plan exists)
    assert all(len(s) >= 2 for s in r10.states if not is_start(s))
    # R20's plan ends in one equilibrium, and simulating the plan from random poses reaches it
    final = r20.equilibria[r20.final - 1].pose
    planner = GrammarPlanner(builtin_part("R20"), VOCAB)
    rng = np.random.default_rng(0)
    starts = np.column_stack([rng.uniform(-0.2, 0.2, 40), rng.uniform(-0.15, 0.15, 40), rng.uniform(0, 6.3, 40)])
    fields = [VOCAB[f] for f in r20.plan_fields]
    out = planner.simulate(fields, starts)
    assert np.abs(out[:, :2] - final[:2]).max() < 1e-6
    dth = np.abs((out[:, 2] - final[2] + math.pi / 2) % math.pi - math.pi / 2)
    assert dth.max() < 1e-3  # first-order settle tolerance (1e-6 of the speed over slow rotation)


def test_claim11_candidates_for_offset_part():
    """For a part whose centre of area sits off the bisector in equilibrium (the L: 0.42 mm, relaxed
    2PHASE, section 5.4) the AB equilibria sit off the lines' intersection, where Claim 11 says."""
    part = builtin_part("L")
    op = operators_from(VOCAB)[0]
    cand = claim11_candidates(part, op)
    off = np.hypot(cand[:, 0] - 0.06, cand[:, 1] - 0.04)
    assert off.min() > 4e-4  # |o_i n_f + o_j n_g| >= 0.42 mm
    rng = np.random.default_rng(1)
    starts = np.column_stack([rng.uniform(-0.2, 0.2, 24), rng.uniform(-0.15, 0.15, 24), rng.uniform(0, 6.3, 24)])
    out = GrammarPlanner(part, VOCAB).simulate(list(op.fields), starts)
    for q in out:
        dp = np.hypot(cand[:, 0] - q[0], cand[:, 1] - q[1])
        dth = np.abs((cand[:, 2] - q[2] + math.pi) % (2 * math.pi) - math.pi)
        # tolerance: first-order settle (speed 1e-6 of v0 over the stiffness: < 1e-6 m, < 1e-4 rad)
        assert np.min(np.maximum(dp / 1e-6, dth / 1e-4)) <= 1.0
