"""The ``feedsim`` command line (see ``docs/cli.md``).

Every command family lives in its own module that exposes
``register(subparsers) -> None``; it adds its parsers and sets ``func`` (a
callable ``args -> int`` returning the exit status) with ``set_defaults``.

Errors: an :class:`feedsim.errors.InputError` raised anywhere becomes one line
``error: <message>`` on stderr and exit status 2; argparse usage errors are
reported the same way; any other exception is an internal failure (exit 1,
one line, no traceback unless ``FEEDSIM_DEBUG=1``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from feedsim.errors import InputError, SimulationError, Terminated

# Command-family modules, in help order.  Each exposes ``register(subparsers)``.
_COMMAND_MODULES = (
    "feedsim.cli.general",
    "feedsim.cli.devices",
    "feedsim.cli.squeeze",
    "feedsim.cli.chladni",
    "feedsim.cli.grammar",
    "feedsim.cli.upm",
    "feedsim.cli.sweep",
    "feedsim.cli.vtrap",
    "feedsim.cli.throw",
)


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The root parser with every available command family registered."""
    parser = OneLineParser(
        prog="feedsim",
        description="MuJoCo testbed for sensorless, nonprehensile parts feeding.",
    )
    from feedsim import __version__

    parser.add_argument("--version", action="version", version=f"feedsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``feedsim`` console script; returns the exit status."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from feedsim.cli.args import attach_negative_lists
    from feedsim.cli.output import one_line, quiet_libraries
    from feedsim.outputs import cleanup_pending, sigterm_unwinds

    try:
        # SIGTERM unwinds like Ctrl-C (temporary files removed, exit 143); library
        # warnings stay off stderr, which gets exactly one line on failure.
        with sigterm_unwinds(), quiet_libraries():
            parser = build_parser()
            args = parser.parse_args(attach_negative_lists(sys.argv[1:] if argv is None else argv))
            return int(args.func(args) or 0)
    except InputError as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        cleanup_pending()
        print("error: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        cleanup_pending()
        print("error: terminated (SIGTERM)", file=sys.stderr)
        return 143
    except BrokenPipeError:
        return 1
    except Exception as exc:  # noqa: BLE001 - the CLI's last line of defence
        if os.environ.get("FEEDSIM_DEBUG"):
            raise
        print(f"error: internal failure: {type(exc).__name__}: {one_line(exc)}", file=sys.stderr)
        return 1
