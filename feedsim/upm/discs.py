"""The UPM's flat disc parts: pennies and poker chips (pure values, no MuJoCo).

Sources of the dimensions and masses: ``models/upm/README.md``.  One spec per kind, used by
the scene (:mod:`feedsim.upm.parts`), the force gauge and the Coulomb predictions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class DiscSpec:
    """A flat disc part.

    Attributes:
        kind: ``penny``, ``chip_light`` or ``chip_dark``.
        radius_m: disc radius, m.
        thickness_m: disc thickness, m.
        mass_kg: mass, kg.
        rgba: display colour.
    """

    kind: str
    radius_m: float
    thickness_m: float
    mass_kg: float
    rgba: tuple[float, float, float, float]

    @property
    def half_height_m(self) -> float:
        """Half the thickness, m."""
        return self.thickness_m / 2


# US cent since 1982: 19.05 mm x 1.52 mm, 2.5 g (US Mint specification).
PENNY = DiscSpec("penny", 0.01905 / 2, 0.00152, 0.0025, (0.72, 0.45, 0.20, 1.0))
POLYSTYRENE_KG_M3 = 1050.0  # solid polystyrene (assumed chip material)
# Plastic poker chip, 39 mm x 3.3 mm (the paper's chips); 4.1 g = solid polystyrene.
_CHIP_MASS_KG = POLYSTYRENE_KG_M3 * math.pi * (0.039 / 2) ** 2 * 0.0033
CHIP_LIGHT = DiscSpec("chip_light", 0.039 / 2, 0.0033, _CHIP_MASS_KG, (0.90, 0.30, 0.25, 1.0))
CHIP_DARK = DiscSpec("chip_dark", 0.039 / 2, 0.0033, _CHIP_MASS_KG, (0.15, 0.20, 0.60, 1.0))
DISCS = {s.kind: s for s in (PENNY, CHIP_LIGHT, CHIP_DARK)}
