"""argparse helpers shared by every command family: number parsers with one wording, and registration.

Each factory returns a callable ``parse(text) -> value`` for ``add_argument(type=...)``; a bad value
raises :class:`argparse.ArgumentTypeError`, which the root parser reports as one line naming the
flag (``error: feedsim upm force: argument --n1: must be in [1, 50], got 0``, exit 2).  Options whose
bounds are only known inside a handler (a constant of a module too heavy to import for ``--help``)
go through :func:`parse` or :func:`within`, which raise :class:`feedsim.errors.InputError` with the
same wording after the flag (``error: --grid: must be in [5, 15], got 3``).

The messages, one per way a value can be wrong:

- ``expected a number, got 'abc'`` / ``expected an integer, got '1.5'``;
- ``must be finite, got 'nan'``;
- ``must be in [0.1, 10000] Hz, got 0`` (a parenthesis marks an open end: ``(0, pi) rad``), or for one
  bound ``must be > 0, got -1`` / ``must be >= 0`` / ``must be <= 5`` / ``must be < 5``;
- ``must be 3, 4 or 6, got '1'`` (a fixed set of integers, optionally each with its meaning);
- ``expected two numbers A,B, got '0.01'`` and ``need A < B, got '2,1'`` (``A,B`` ranges).

Registration (the steps every family repeats): :func:`family` adds ``feedsim NAME SUBCOMMAND``;
:func:`command` adds one sub-command with its handler and ``--json``; :func:`add_numbers` adds number
options from a table of ``(flag, parse, default, metavar, help)`` rows.

Only the standard library and :mod:`feedsim.errors` are imported here, so ``feedsim --help`` stays light.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

from feedsim.errors import InputError

MAX_SEED = 2**63 - 1  # seeds are stored as int64 (sweep tables)


def _fmt(x: float) -> str:
    if isinstance(x, int):
        k = (x + 1).bit_length() - 1
        return f"2^{k} - 1" if k >= 31 and x + 1 == 1 << k else str(x)  # an int64/int32 maximum
    return "pi" if x == math.pi else f"{x:g}"


def _bounds(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool, unit: str) -> str:
    """``[lo, hi] unit``, ``> lo``, ``<= hi``... (empty when unbounded)."""
    suffix = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}{suffix}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {_fmt(lo)}{suffix}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {_fmt(hi)}{suffix}"
    return ""


def _range_error(x: float, lo: float | None, hi: float | None, lo_open=False, hi_open=False, unit="") -> str | None:
    """The message for ``x`` outside the bounds (None bounds: unbounded), or None when it is inside."""
    below = lo is not None and (x <= lo if lo_open else x < lo)
    above = hi is not None and (x >= hi if hi_open else x > hi)
    if below or above:
        return f"must be {_bounds(lo, hi, lo_open, hi_open, unit)}, got {_fmt(x)}"
    return None


def real(
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> Callable[[str], float]:
    """A finite float, optionally within bounds (``lo_open``/``hi_open``: the end itself is excluded).

    ``unit`` is shown after the bounds in the message (``must be in [0.1, 10000] Hz``).
    """

    def parse_real(text: str) -> float:
        try:
            x = float(text)
        except (TypeError, ValueError):
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
        msg = _range_error(x, lo, hi, lo_open, hi_open, unit)
        if msg:
            raise argparse.ArgumentTypeError(msg)
        return x

    return parse_real


def finite(unit: str = "") -> Callable[[str], float]:
    """Any finite float."""
    return real(unit=unit)


def positive(hi: float | None = None, *, unit: str = "") -> Callable[[str], float]:
    """A finite float > 0 (and <= ``hi`` when given)."""
    return real(0.0, hi, lo_open=True, unit=unit)


def non_negative(hi: float | None = None, *, unit: str = "") -> Callable[[str], float]:
    """A finite float >= 0 (and <= ``hi`` when given)."""
    return real(0.0, hi, unit=unit)


def integer(lo: int | None = None, hi: int | None = None) -> Callable[[str], int]:
    """A base-10 integer in ``[lo, hi]`` (None: unbounded on that side)."""

    def parse_integer(text: str) -> int:
        try:
            x = int(text, 10)
        except (TypeError, ValueError):
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        msg = _range_error(x, lo, hi)
        if msg:
            raise argparse.ArgumentTypeError(msg)
        return x

    return parse_integer


def positive_int(maximum: int | None = None) -> Callable[[str], int]:
    """An integer >= 1 (and <= ``maximum`` when given): counts of runs, workers, samples."""
    return integer(1, maximum)


def seed(maximum: int = MAX_SEED) -> Callable[[str], int]:
    """A random seed: an integer in ``[0, maximum]`` (default: what an int64 holds)."""
    return integer(0, maximum)


def one_of(choices: Sequence[int] | Mapping[int, str]) -> Callable[[str], int]:
    """One integer of a fixed set; a mapping gives each its meaning for the message.

    ``one_of({1: "clamped-free", 2: "hinged"})`` says ``must be 1 (clamped-free) or 2 (hinged)``.
    """
    labels = dict(choices) if isinstance(choices, Mapping) else {c: "" for c in choices}
    words = [f"{c} ({labels[c]})" if labels[c] else str(c) for c in labels]
    listed = words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]

    def parse_choice(text: str) -> int:
        try:
            x = int(text, 10)
        except (TypeError, ValueError):
            x = None
        if x not in labels:
            raise argparse.ArgumentTypeError(f"must be {listed}, got {text!r}")
        return x

    return parse_choice


def numbers(count: int, metavar: str, item: Callable[[str], float] | None = None) -> Callable[[str], tuple[float, ...]]:
    """``count`` comma-separated numbers (``metavar`` names them in the message, e.g. ``X,Y,Z``).

    Each item is parsed by ``item`` (default: any finite float).
    """
    each = item or finite()
    word = {2: "two", 3: "three"}.get(count, str(count))

    def parse_numbers(text: str) -> tuple[float, ...]:
        parts = str(text).split(",")
        if len(parts) != count:
            raise argparse.ArgumentTypeError(f"expected {word} numbers {metavar}, got {text!r}")
        return tuple(each(p) for p in parts)

    return parse_numbers


def pair(lo: float | None = None, hi: float | None = None, **ends: Any) -> Callable[[str], tuple[float, float]]:
    """A range ``A,B`` of finite floats with A < B, each within the bounds (``ends``: as :func:`real`)."""
    two = numbers(2, "A,B", real(lo, hi, **ends))

    def parse_pair(text: str) -> tuple[float, float]:
        a, b = two(text)
        if not a < b:
            raise argparse.ArgumentTypeError(f"need A < B, got {text!r}")
        return a, b

    return parse_pair


_NEGATIVE_LIST = re.compile(r"^-(\d|\.\d)[^,]*(,[^,]+)+$")


def attach_negative_lists(argv: Sequence[str]) -> list[str]:
    """Write ``--opt -1,2`` as ``--opt=-1,2`` so argparse takes a list starting with a minus as the value.

    argparse reads a lone negative number as a value, but a comma list such as ``-0.005,0.01``
    looks like an option to it ("expected one argument"). Only a ``--long`` option without ``=``
    followed by such a list is joined; everything else is passed through unchanged.
    """
    out: list[str] = []
    for tok in argv:
        if out and _NEGATIVE_LIST.match(tok) and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={tok}"
        else:
            out.append(tok)
    return out


def parse(flag: str, text, parser: Callable[[str], object]):
    """``parser(text)`` inside a handler: a bad value is an :class:`InputError` ``"<flag>: <message>"``."""
    try:
        return parser(text)
    except argparse.ArgumentTypeError as exc:
        raise InputError(f"{flag}: {exc}") from None


def within(flag: str, x: float, lo: float | None = None, hi: float | None = None, **ends: Any) -> float:
    """An already-parsed ``x`` checked against bounds only known in a handler (``ends``: as :func:`real`)."""
    msg = _range_error(x, lo, hi, **ends)
    if msg:
        raise InputError(f"{flag}: {msg}")
    return x


# -- registration: the steps every command family repeats ------------------------------------------------
REQUIRED = object()
"""An :func:`add_numbers` default: the option must be given."""


def add_numbers(p: argparse.ArgumentParser, *rows: tuple[str, Callable[[str], object], object, str, str]) -> None:
    """One option per row ``(flag, parse, default, metavar, help)``; ``default`` :data:`REQUIRED`: must be given.

    ``parse`` is one of this module's factories, so every number option of every family reads the same.
    """
    for flag, parse_, default, metavar, help_ in rows:
        if default is REQUIRED:
            p.add_argument(flag, type=parse_, required=True, metavar=metavar, help=help_)
        else:
            p.add_argument(flag, type=parse_, default=default, metavar=metavar, help=help_)


def family(subparsers: argparse._SubParsersAction, name: str, *, help: str, description: str | None = None):
    """Add the command family ``feedsim NAME SUBCOMMAND`` and return its (required) sub-command action.

    The chosen sub-command is stored as ``args.<name>_command``.
    """
    parser = subparsers.add_parser(name, help=help, description=description)
    sub = parser.add_subparsers(dest=f"{name}_command", metavar="SUBCOMMAND", parser_class=type(parser))
    sub.required = True
    return sub


@contextmanager
def command(
    sub: argparse._SubParsersAction,
    name: str,
    func: Callable[[argparse.Namespace], int],
    *,
    help: str,
    description: str | None = None,
    json: bool = True,
    **parser_options: Any,
) -> Iterator[argparse.ArgumentParser]:
    """``with command(sub, "modes", cmd_modes, help=...) as p:`` adds the sub-command, yields its parser for
    the options, then adds ``--json`` (last in the help, with ``json``) and sets ``func`` as its handler.

    ``parser_options`` go to ``add_parser`` (``usage``, ``epilog``...).
    """
    p = sub.add_parser(name, help=help, description=description, **parser_options)
    yield p
    if json:
        from feedsim.cli.output import add_json_flag  # numpy: only when a family registers

        add_json_flag(p)
    p.set_defaults(func=func)
