"""Printing results: exactly one JSON object with ``--json``, readable text without."""

from __future__ import annotations

import contextlib
import json
import logging
import os
import sys
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from feedsim.jsonable import jsonable, one_line  # noqa: F401 - one_line re-exported for the CLI


def to_json(payload: dict[str, Any]) -> str:
    """Serialise a result object; non-finite floats become ``null``."""
    return json.dumps(jsonable(payload), allow_nan=False)


def emit(payload: dict[str, Any], *, as_json: bool, text: Callable[[dict[str, Any]], str] | None = None) -> None:
    """Print ``payload`` as one JSON line (``as_json``) or as human-readable text.

    ``text`` renders the payload for people; without it a ``key: value`` listing is printed.
    """
    if as_json:
        sys.stdout.write(to_json(payload) + "\n")
        return
    if text is not None:
        sys.stdout.write(text(payload).rstrip("\n") + "\n")
        return
    for key, value in jsonable(payload).items():
        sys.stdout.write(f"{key}: {json.dumps(value) if isinstance(value, (dict, list)) else value}\n")


def add_json_flag(parser: Any) -> None:
    """Add the standard ``--json`` flag to a sub-command parser."""
    parser.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")


@contextlib.contextmanager
def quiet_libraries() -> Iterator[None]:
    """Silence library chatter on stderr for the duration of a command.

    numpy's RuntimeWarnings (overflow in a diverging rollout), absl/dm_control warnings and
    Python ``logging`` warnings from libraries would otherwise print before the command's own
    one-line message.  ``FEEDSIM_DEBUG=1`` keeps them.  State is restored on exit, so in-process
    callers (tests) are not affected afterwards.
    """
    if os.environ.get("FEEDSIM_DEBUG"):
        yield
        return
    previous_disable = logging.root.manager.disable
    absl_logging = sys.modules.get("absl.logging")
    if absl_logging is None:
        try:
            import absl.logging as absl_logging
        except ImportError:
            absl_logging = None
    absl_level = absl_logging.get_verbosity() if absl_logging is not None else None
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        logging.disable(logging.WARNING)
        if absl_logging is not None:
            absl_logging.set_verbosity(absl_logging.ERROR)
        try:
            yield
        finally:
            logging.disable(previous_disable)
            if absl_logging is not None:
                absl_logging.set_verbosity(absl_level)
