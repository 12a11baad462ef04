"""Printing results: exactly one JSON object with ``--json``, readable text without."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from typing import Any

from feedsim.jsonable import jsonable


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
