"""Shared fixtures of the 1JAG tests."""

from __future__ import annotations

import pytest

from feedsim.throw.design import design_schedule
from feedsim.throw.part import load_throw_part


@pytest.fixture(scope="session")
def triangle_schedule():
    """The triangle's rate schedule for edge 1, searched on a smaller ensemble than the CLI's
    (15 radii per stable edge, one noisy copy, 30-radii verification) to keep CI fast."""
    part = load_throw_part("1jag-triangle")
    return part, design_schedule(part, 1, n_r=15, copies=1, verify_r=30)
