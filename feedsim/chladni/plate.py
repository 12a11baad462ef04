"""The vibrating plate of the source paper's section 3.1, as one value shared by every chladni module.

Source: Böhringer, Bhatt, Donald & Goldberg, "Algorithms for sensorless manipulation using a
vibrating surface", section 3.1 and Figs. 2-3: an aluminium plate of 50 cm x 40 cm, set-up 1
clamped on one edge (the edge attached to the shaker armature) and free on the other three,
set-up 2 hinged about an axis midway between, and parallel to, two of its sides.

Plate frame (``docs/cli.md``): x along the length (0 .. length_m), y along the width
(0 .. width_m), origin at a corner, z up (transverse displacement w is along +z).  Set-up 1 clamps
the edge x = 0; set-up 2 hinges the plate about the line y = width_m / 2.

Parameters and where they come from:

- ``length_m = 0.50``, ``width_m = 0.40``: the paper (Fig. 2 caption).
- ``thickness_m = 0.003``: **assumption** - the paper does not give the thickness.  3 mm is a
  common aluminium sheet gauge that a 500 N shaker drives well; with it the clamped-free plate's
  free modes lie at about 10, 29, 63, 102, 115 ... Hz (``feedsim chladni modes --setup 1``), so the
  drive frequencies of Fig. 4 (60 Hz and 100 Hz) sit just below the third and the fourth mode and
  the forced response's node differs between them, as the paper reports.  Every frequency scales
  linearly with the thickness.
- ``youngs_modulus_pa = 69e9``, ``poisson_ratio = 0.33``, ``density_kg_m3 = 2700``: handbook values
  for aluminium alloys (6061-T6: 68.9 GPa, 0.33, 2700 kg/m^3); the paper says only "aluminum".
- ``damping_ratio = 0.01``: **assumption** - modal (viscous) damping ratio used for the forced
  response of every mode; 1 % is typical of a bolted/clamped aluminium plate.  It only sets how
  sharp the resonances are and how far a node line moves off a pure mode shape.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from feedsim.errors import InputError

SETUPS = (1, 2)


@dataclass(frozen=True)
class Plate:
    """A thin, isotropic, rectangular plate (Kirchhoff theory), SI units.

    Attributes:
        length_m: extent along x (m).
        width_m: extent along y (m).
        thickness_m: thickness h (m).
        youngs_modulus_pa: Young's modulus E (Pa).
        poisson_ratio: Poisson's ratio nu (-), in (-1, 0.5).
        density_kg_m3: mass density rho (kg/m^3).
        damping_ratio: modal viscous damping ratio zeta (-) for forced responses.
    """

    length_m: float = 0.50
    width_m: float = 0.40
    thickness_m: float = 0.003
    youngs_modulus_pa: float = 69e9
    poisson_ratio: float = 0.33
    density_kg_m3: float = 2700.0
    damping_ratio: float = 0.01

    def __post_init__(self) -> None:
        for name in ("length_m", "width_m", "thickness_m", "youngs_modulus_pa", "density_kg_m3"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise InputError(f"plate {name}: must be a finite positive number, got {value!r}")
        nu = self.poisson_ratio
        if not isinstance(nu, (int, float)) or not math.isfinite(nu) or not -1.0 < nu < 0.5:
            raise InputError(f"plate poisson_ratio: must lie in (-1, 0.5), got {nu!r}")
        z = self.damping_ratio
        if not isinstance(z, (int, float)) or not math.isfinite(z) or not 0.0 <= z < 1.0:
            raise InputError(f"plate damping_ratio: must lie in [0, 1), got {z!r}")
        if self.thickness_m > 0.1 * min(self.length_m, self.width_m):
            raise InputError(
                f"plate thickness_m: {self.thickness_m!r} m is more than a tenth of the plate's smaller side; "
                "thin-plate (Kirchhoff) theory does not apply"
            )

    @property
    def flexural_rigidity(self) -> float:
        """D = E h^3 / (12 (1 - nu^2)) in N m."""
        return self.youngs_modulus_pa * self.thickness_m**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    @property
    def mass_per_area(self) -> float:
        """rho h in kg/m^2."""
        return self.density_kg_m3 * self.thickness_m

    @property
    def mass_kg(self) -> float:
        """Total mass in kg."""
        return self.mass_per_area * self.length_m * self.width_m

    def as_contract(self) -> dict[str, float]:
        """The ``plate`` object of ``feedsim chladni modes --json`` (field names per the CLI contract)."""
        d = asdict(self)
        d.pop("damping_ratio")
        return {
            "length_m": d["length_m"],
            "width_m": d["width_m"],
            "thickness_m": d["thickness_m"],
            "youngs_modulus_pa": d["youngs_modulus_pa"],
            "poisson_ratio": d["poisson_ratio"],
            "density_kg_m3": d["density_kg_m3"],
        }


DEFAULT_PLATE = Plate()


def check_setup(setup: object) -> int:
    """Return ``setup`` as 1 or 2, or raise InputError."""
    if isinstance(setup, bool) or setup not in SETUPS:
        raise InputError(
            f"setup: expected 1 (one edge clamped, three free) or 2 (hinged about y = width/2), got {setup!r}"
        )
    return int(setup)  # type: ignore[arg-type]
