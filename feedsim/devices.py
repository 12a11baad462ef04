"""The registry of devices: model folder, plant class, contact regime, CLI family.

A scenario names its device (``Scenario.device``); :func:`get_device` resolves the name to its
:class:`Device`.  Adding a device is one package ``feedsim/<device>/``, one model folder
``models/<device>/`` and one entry in :data:`DEVICES`.

The plant class and the contact regime are given as ``"module:attribute"`` paths and imported
on first use, so listing devices imports neither MuJoCo nor any device package.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

from feedsim.errors import InputError


def _resolve(path: str) -> Any:
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class Device:
    """One device.

    Attributes:
        name: the name scenarios use (``Scenario.device``), e.g. ``upm``.
        model: its folder under ``models/`` (``models/<model>/scene.xml``).
        plant: ``"module:Class"`` of its :class:`feedsim.sim.plant.Plant` subclass.
        contact: ``"module:NAME"`` of its :class:`feedsim.contact.regime.Regime`.
        commands: the top-level ``feedsim`` commands for it (``feedsim <command> ...``), empty if none.
        description: one line for ``feedsim devices``.
    """

    name: str
    model: str
    plant: str
    contact: str
    commands: tuple[str, ...]
    description: str

    def plant_class(self) -> type:
        """The plant class (imported now)."""
        return _resolve(self.plant)

    def contact_regime(self) -> Any:
        """The device's contact regime (imported now)."""
        return _resolve(self.contact)


DEVICES: dict[str, Device] = {
    d.name: d
    for d in (
        Device(
            name="chladni",
            model="chladni",
            plant="feedsim.chladni.plant:ChladniPlant",
            contact="feedsim.contact.chladni:CHLADNI_AVERAGED",
            commands=("chladni", "grammar", "squeeze"),
            description="programmable vibrating plate: planar parts posed by sequences of averaged squeeze fields",
        ),
        Device(
            name="testbed",
            model="testbed",
            plant="feedsim.sim.plant:Plant",
            contact="feedsim.contact.regime:AS_MODELLED",
            commands=(),
            description="a flat plate to drop parts onto (rest poses, contact checks)",
        ),
        Device(
            name="upm",
            model="upm",
            plant="feedsim.upm.plant:UpmPlant",
            contact="feedsim.contact.upm:UPM_FREE_PARTS",
            commands=("upm",),
            description="Universal Planar Manipulator: a voice-coil-driven plate that feeds parts by friction jets",
        ),
        Device(
            name="bowl",
            model="bowl",
            plant="feedsim.bowl.plant:BowlPlant",
            contact="feedsim.contact.bowl:BOWL_TRACK",
            commands=("vtrap", "bowl"),
            description=(
                "vibratory bowl feeder track with V-traps: a straight vibrating segment conveys 3-D parts across a trap"
            ),
        ),
        Device(
            name="1jag",
            model="1jag",
            plant="feedsim.throw.plant:ThrowPlant",
            contact="feedsim.contact.throw:STICKING_CATCH",
            commands=("throw",),
            description="1JAG one-joint arm that throws and catches a planar part (limit cycles of the throw map)",
        ),
    )
}


def get_device(name: str) -> Device:
    """The device called ``name``; a one-line InputError naming the known ones otherwise."""
    try:
        return DEVICES[name]
    except KeyError:
        raise InputError(f"unknown device {name!r} (known: {', '.join(sorted(DEVICES))})") from None


def all_devices() -> list[Device]:
    """Every device, sorted by name."""
    return [DEVICES[k] for k in sorted(DEVICES)]
