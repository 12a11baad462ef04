"""The UPM plate: its geometry, element names and rigid-body parameters (pure, no MuJoCo).

Frames and units: world z up, metres, seconds, radians.  The plate's generalised coordinates
are the joints :data:`PLATE_JOINTS` (slides x, y in m; hinge yaw about z through the plate
centre in rad), zero at the ``home`` keyframe.  The plate's centre of mass lies on the yaw
axis, so its mass matrix is the constant ``diag(m, m, I_zz)``.  Values: ``models/upm/upm.xml``
and its README; :func:`feedsim.upm.plant.plate_params` reads :class:`PlateParams` from a
compiled model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PLATE_TOP_Z_M = 0.25  # world height of the plate's top surface at home (models/upm/upm.xml)
PLATE_HALF_SIZE_M = 0.203  # half of the 16" (0.406 m) plate side (models/upm/upm.xml plate_top)
PLATE_JOINTS = ("plate_x", "plate_y", "plate_yaw")
COILS = ("X1", "X2", "Y1", "Y2")
ACCELEROMETERS = ("acc1", "acc2")


@dataclass(frozen=True)
class PlateParams:
    """Nominal rigid-body and actuator parameters of the plate, read from a compiled model.

    Attributes:
      mass_kg: moving mass (panel plus coil armatures), kg.
      inertia_zz: moment of inertia about the yaw axis, kg m^2.
      stiffness: ``(3,)`` flexure stiffness of (x, y, yaw): N/m, N/m, N m/rad.
      damping: ``(3,)`` flexure damping of (x, y, yaw): N s/m, N s/m, N m s/rad.
      coil_pos_m: ``(4, 2)`` coil attachment points in the plate frame, m.
      coil_dir: ``(4, 2)`` unit push directions in the plate frame.
      coil_limit_n: ``(4,)`` command limit of each coil, N.
      coil_tau_s: ``(4,)`` coil current time constant (L/R) in the model, s.
      coil_gain: ``(4,)`` coil force per unit command in the model.
      timestep_s: the model's integration step, s.
    """

    mass_kg: float
    inertia_zz: float
    stiffness: np.ndarray
    damping: np.ndarray
    coil_pos_m: np.ndarray
    coil_dir: np.ndarray
    coil_limit_n: np.ndarray
    coil_tau_s: np.ndarray
    coil_gain: np.ndarray
    timestep_s: float

    @property
    def mass_matrix(self) -> np.ndarray:
        """``diag(m, m, I_zz)``, (3, 3)."""
        return np.diag([self.mass_kg, self.mass_kg, self.inertia_zz])

    @property
    def allocation(self) -> np.ndarray:
        """``(3, 4)`` map from coil forces (N) to the plate-frame wrench (Fx, Fy, tau_z)."""
        p, d = self.coil_pos_m, self.coil_dir
        torque = p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]
        return np.vstack([d[:, 0], d[:, 1], torque])
