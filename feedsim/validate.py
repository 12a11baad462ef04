"""Checks on user-supplied numbers, raising :class:`InputError` with one-line messages."""

from __future__ import annotations

import math

from feedsim.errors import InputError


def finite(name: str, value: float) -> float:
    """Return ``value`` as float, or raise if it is NaN or infinite."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name}: must be finite, got {value!r}")
    return x


def positive(name: str, value: float) -> float:
    """A finite number > 0."""
    x = finite(name, value)
    if x <= 0:
        raise InputError(f"{name}: must be > 0, got {x:g}")
    return x


def non_negative(name: str, value: float) -> float:
    """A finite number >= 0 (e.g. a friction coefficient)."""
    x = finite(name, value)
    if x < 0:
        raise InputError(f"{name}: must be >= 0, got {x:g}")
    return x
