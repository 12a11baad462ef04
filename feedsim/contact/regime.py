"""Contact and solver regimes: frozen values applied to an MJCF root and recorded.

A :class:`Regime` bundles the ``<option>`` settings (:class:`SolverRegime`) and the contact
settings of default classes (:class:`ContactClass`), plus the names of the numerical devices
(:mod:`feedsim.contact.normal_load`) its plant applies.  ``None`` fields leave the model's
own value.  :meth:`Regime.apply` writes it into a ``dm_control.mjcf`` root (before
compiling); :meth:`Regime.as_metadata` is what the runner stores in the recording.

Units: seconds for time constants and the timestep; solref ``(timeconst s, damping ratio)``;
solimp ``(dmin, dmax, width m, midpoint, power)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

_OPTION_KEYS = {
    "timestep_s": "timestep",
    "integrator": "integrator",
    "cone": "cone",
    "impratio": "impratio",
    "noslip_iterations": "noslip_iterations",
    "solver": "solver",
    "iterations": "iterations",
    "tolerance": "tolerance",
}


@dataclass(frozen=True)
class SolverRegime:
    """``<option>`` settings; None keeps the model's value.

    Attributes:
        timestep_s: integration step, s.
        integrator: ``Euler``, ``implicit``, ``implicitfast`` or ``RK4``.
        cone: friction cone, ``pyramidal`` or ``elliptic``.
        impratio: friction-to-normal impedance ratio.
        noslip_iterations: noslip post-solver iterations (0: off).
        solver: ``PGS``, ``CG`` or ``Newton``.
        iterations: main solver iteration cap.
        tolerance: main solver tolerance.
        multiccd: multi-point convex collision (``<flag multiccd>``).
    """

    timestep_s: float | None = None
    integrator: str | None = None
    cone: str | None = None
    impratio: float | None = None
    noslip_iterations: int | None = None
    solver: str | None = None
    iterations: int | None = None
    tolerance: float | None = None
    multiccd: bool | None = None

    def option_attributes(self) -> dict[str, Any]:
        """The set ``<option>`` attributes by MJCF name (no flags)."""
        return {xml: getattr(self, f) for f, xml in _OPTION_KEYS.items() if getattr(self, f) is not None}

    def apply(self, root: Any) -> Any:
        """Write the set fields into ``root.option``; returns ``root``."""
        for key, value in self.option_attributes().items():
            setattr(root.option, key, value)
        if self.multiccd is not None:
            root.option.flag.multiccd = "enable" if self.multiccd else "disable"
        return root


@dataclass(frozen=True)
class ContactClass:
    """Contact settings of one default class' ``<geom>``; None keeps the model's value.

    Attributes:
        dclass: the default class (None: the top-level default).
        solref: ``(timeconst s, damping ratio)``.
        solimp: ``(dmin, dmax, width m, midpoint, power)``.
        condim: 1, 3, 4 or 6.
        friction: ``(sliding, torsional, rolling)`` coefficients (the true ones: numerical
            devices that rescale friction do it on the bodies they apply to).
        priority: contact priority (the higher one's settings govern a pair).
    """

    dclass: str | None = None
    solref: tuple[float, float] | None = None
    solimp: tuple[float, float, float, float, float] | None = None
    condim: int | None = None
    friction: tuple[float, float, float] | None = None
    priority: int | None = None

    def apply(self, root: Any) -> Any:
        """Write the set fields into the class' default ``<geom>``; returns ``root``."""
        if self.dclass is None:
            geom = root.default.geom
        else:
            default = root.find("default", self.dclass)
            if default is None:
                raise ValueError(f"model {root.model} has no default class {self.dclass!r}")
            geom = default.geom
        for key in ("solref", "solimp", "condim", "friction", "priority"):
            value = getattr(self, key)
            if value is not None:
                setattr(geom, key, list(value) if isinstance(value, tuple) else value)
        return root


@dataclass(frozen=True)
class Regime:
    """A device's contact and solver regime.

    Attributes:
        name: short name recorded with a run (``upm-free-parts``).
        solver: the ``<option>`` settings.
        contacts: default-class contact settings, applied in order.
        numerical_devices: the numerical devices the plant applies with this regime (documented
            values in ``feedsim.contact``), for the record: a name, or a value with
            ``as_metadata()`` (e.g. :class:`feedsim.contact.normal_load.NormalLoadScaling`).
        description: one line: what it is for.
    """

    name: str
    solver: SolverRegime = field(default_factory=SolverRegime)
    contacts: tuple[ContactClass, ...] = ()
    numerical_devices: tuple[Any, ...] = ()
    description: str = ""

    def apply(self, root: Any) -> Any:
        """Write the regime into a ``dm_control.mjcf`` root (call after adding parts); returns it."""
        self.solver.apply(root)
        for c in self.contacts:
            c.apply(root)
        return root

    def with_solver(self, **changes: Any) -> Regime:
        """A copy with some solver fields changed (studies, sweeps)."""
        return replace(self, solver=replace(self.solver, **changes))

    def contact(self, dclass: str | None) -> ContactClass:
        """The contact settings of class ``dclass`` (None: top level); KeyError if absent."""
        for c in self.contacts:
            if c.dclass == dclass:
                return c
        raise KeyError(f"regime {self.name} sets no contact class {dclass!r}")

    def as_metadata(self) -> dict[str, Any]:
        """JSON-ready description for a recording's metadata (unset fields omitted)."""

        def clean(d: dict) -> dict:
            return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items() if v is not None}

        return {
            "name": self.name,
            "description": self.description,
            "solver": clean(asdict(self.solver)),
            "contacts": [clean(asdict(c)) for c in self.contacts],
            "numerical_devices": [
                d.as_metadata() if hasattr(d, "as_metadata") else d for d in self.numerical_devices
            ],
        }


AS_MODELLED = Regime(
    name="as-modelled",
    description="the model file's own option and contact settings, unchanged",
)
