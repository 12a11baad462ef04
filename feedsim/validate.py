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


def bounded(name: str, value: float, lo: float, hi: float) -> float:
    """A finite number in ``[lo, hi]`` (a physicist's range for ``name``)."""
    x = finite(name, value)
    if not lo <= x <= hi:
        raise InputError(f"{name}: must be in [{lo:g}, {hi:g}], got {x:g}")
    return x


def arg_float(lo: float, hi: float, unit: str = ""):
    """An argparse ``type=``: a finite float in ``[lo, hi]`` (argparse names the flag in its message)."""
    import argparse

    suffix = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not (math.isfinite(x) and lo <= x <= hi):
            raise argparse.ArgumentTypeError(f"must be a number in [{lo:g}, {hi:g}]{suffix}, got {text!r}")
        return x

    return parse


def arg_int(lo: int, hi: int):
    """An argparse ``type=``: an integer in ``[lo, hi]``."""
    import argparse

    def parse(text: str) -> int:
        try:
            x = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not lo <= x <= hi:
            raise argparse.ArgumentTypeError(f"must be an integer in [{lo}, {hi}], got {text}")
        return x

    return parse
