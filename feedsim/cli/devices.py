"""``feedsim devices``: the registered devices, their model folders and scenarios."""

from __future__ import annotations

import argparse
from typing import Any

from feedsim.cli.output import add_json_flag, emit


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``feedsim devices``."""
    p = sub.add_parser("devices", help="list the devices: model folder and scenarios of each")
    add_json_flag(p)
    p.set_defaults(func=cmd_devices)


def device_rows() -> list[dict[str, Any]]:
    """One ``{"name", "description", "model", "scenarios", "commands"}`` row per device, sorted by name."""
    from feedsim.devices import all_devices
    from feedsim.registry import all_scenarios

    scenarios = all_scenarios().values()
    return [
        {
            "name": d.name,
            "description": d.description,
            "model": d.model,
            "scenarios": sorted(s.name for s in scenarios if s.device == d.name),
            "commands": list(d.commands),
        }
        for d in all_devices()
    ]


def cmd_devices(args: argparse.Namespace) -> int:
    """Print the devices (``--json``: ``{"devices": [...]}``)."""

    def text(p: dict[str, Any]) -> str:
        lines = []
        for d in p["devices"]:
            lines.append(f"{d['name']:<10} models/{d['model']:<10} {d['description']}")
            lines.append(f"{'':<10} scenarios: {', '.join(d['scenarios']) or 'none'}")
            lines.append(f"{'':<10} commands:  {', '.join('feedsim ' + c for c in d['commands']) or 'none'}")
        return "\n".join(lines)

    emit({"devices": device_rows()}, as_json=args.json, text=text)
    return 0
