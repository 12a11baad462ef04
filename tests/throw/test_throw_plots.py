"""The throw plots: written, and the cycle plot's MuJoCo run must start where its analytic run does."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.throw.part import load_throw_part
from feedsim.throw.plots import plot_cycle
from feedsim.throw.throwmap import ThrowSettings, iterate, limit_set

PNG = b"\x89PNG\r\n\x1a\n"


def test_cycle_plot_compares_throw_by_throw_from_the_same_start(tmp_path):
    part, s = load_throw_part("1jag-triangle"), ThrowSettings()
    ls = limit_set(part, s, n_r=3, n_throws=40, tail=20, max_throws=40)
    k = 4
    # a stand-in "MuJoCo" run from the same state: the analytic map itself (only the plot is under test)
    tr = iterate(part, ls.edge0[k : k + 1], ls.r0_m[k : k + 1], s, 12)
    sim = {"edges": tr.edges[:, 0], "radii": tr.r_m[:, 0]}
    out = plot_cycle(part, s, ls, tmp_path / "c.png", state=k, sim=sim)
    assert out.read_bytes()[:8] == PNG
    # a run from another start cannot be compared throw by throw with this one: refused
    other = {"edges": np.array([ls.edge0[k + 1], -1]), "radii": np.array([ls.r0_m[k + 1], np.nan])}
    with pytest.raises(ValueError, match="starts at"):
        plot_cycle(part, s, ls, tmp_path / "d.png", state=k, sim=other)
