"""Contact and solver settings that make MuJoCo's friction match Coulomb's mean force on the UPM.

The feeding force of a vibrating plate is the time average of ``mu N sgn(v_rel)`` (eq. 7 of
Reznik & Canny).  MuJoCo's defaults distort that average in three ways, each fixed by one
group of settings below (measured numbers: ``docs/upm-theory.md``, produced by
:mod:`feedsim.upm.gauge` and ``tests/upm/test_gauge_*.py``):

1. **Soft normal contact lets the part bounce.**  The default ``solref = (0.02, 1)`` is a
   20 ms, critically damped spring: a 2.5 g penny sinks ~0.1 mm and, when friction flips sign
   at every velocity reversal (4x per 35 Hz cycle), the normal force rings, so ``mu N`` is
   not ``mu m g``.  A stiff, over-damped contact (``SOLREF``: time constant a few timesteps,
   damping ratio > 1) keeps ``N = m g`` to a fraction of a percent between reversals.
2. **Friction is regularised near zero slip.**  MuJoCo's friction is a soft constraint: with
   slip speed ``u`` it is roughly ``min(mu N, m_eff u / tau)``, ``tau`` the friction time
   constant.  The sign function is therefore smeared over ``|u| < mu g tau``; with the default
   20 ms that is ~0.1 m/s, comparable to the plate's velocity amplitude, and the mean force
   collapses.  The stiff ``SOLREF`` shrinks ``tau`` to ~1e-4 s; ``IMPRATIO`` (friction
   impedance / normal impedance, elliptic cones only) makes friction a further factor harder,
   and ``NOSLIP_ITERATIONS`` run MuJoCo's post-solver that removes residual slip in sticking
   contacts (its effect on sliding contacts is nil, so it is cheap insurance).
3. **Time discretisation.**  The friction force at a step is set by the slip at the start of
   the step, so ``sgn(v)`` is sampled every ``TIMESTEP_S``; with a 35 Hz fundamental and
   harmonics up to ~5f the sign changes must be resolved to ~1 % of a period, hence
   ``TIMESTEP_S <= 1e-4`` s.  The refsafe rule of MuJoCo clamps any solref time constant to
   ``>= 2 timestep``, so the two are chosen together.

``CONE = "elliptic"`` because the pyramidal cone couples the normal and frictional impulse
(each pyramid edge carries both), which re-introduces the normal-force ringing of point 1
whenever friction reverses; the elliptic cone keeps the normal row separate and is the
cone for which ``IMPRATIO`` is defined as above.  Multi-point convex collision (several
contacts for a coin lying flat on the plate) is on by default in MuJoCo 4 (the
``mjDSBL_MULTICCD`` flag is clear), so it is not set here.

These are *model-wide* settings: :func:`apply_contact_settings` writes them into a
``dm_control.mjcf`` root, the UPM voice-coil model (``models/upm/``) and the force gauge
(:mod:`feedsim.upm.gauge`) both use it, so a gauge measurement speaks for the full model.
"""

from __future__ import annotations

from typing import Any

TIMESTEP_S = 1e-4  # s; <= 1e-4 resolves the sign changes of a 35 Hz two-harmonic velocity
INTEGRATOR = "implicitfast"  # stable with stiff actuator feedback and flexures; contact is unaffected
CONE = "elliptic"  # keeps normal and friction rows separate (pyramidal couples them)
IMPRATIO = 10.0  # friction impedance 10x the normal one: sharper sgn(), elliptic cone only
NOSLIP_ITERATIONS = 5  # post-solve removal of residual creep in sticking contacts
SOLVER = "Newton"  # exact second-order solve of the (small) contact problem each step
SOLVER_ITERATIONS = 50  # Newton converges in a few; 50 is a ceiling, not a cost
SOLVER_TOLERANCE = 1e-10  # tight: the friction sign must not depend on early termination
SOLREF = (2e-4, 1.5)  # (time constant s, damping ratio): 2 timesteps, over-damped (no bounce)
SOLIMP = (0.99, 0.999, 1e-4, 0.5, 2.0)  # near-hard impedance reached within 0.1 mm of depth
CONDIM = 3  # sliding friction in the contact plane (no torsional/rolling resistance)


def option_attributes() -> dict[str, Any]:
    """The ``<option>`` attributes, for code that writes MJCF text rather than mjcf objects."""
    return {
        "timestep": TIMESTEP_S,
        "integrator": INTEGRATOR,
        "cone": CONE,
        "impratio": IMPRATIO,
        "noslip_iterations": NOSLIP_ITERATIONS,
        "solver": SOLVER,
        "iterations": SOLVER_ITERATIONS,
        "tolerance": SOLVER_TOLERANCE,
    }


def geom_default_attributes() -> dict[str, Any]:
    """The top-level ``<default><geom>`` attributes (solref, solimp, condim)."""
    return {"solref": list(SOLREF), "solimp": list(SOLIMP), "condim": CONDIM}


def apply_contact_settings(mjcf_root: Any, *, override_geoms: bool = False) -> Any:
    """Write the UPM contact/solver settings into a ``dm_control.mjcf`` root element.

    Sets ``<option>`` (timestep, integrator, cone, impratio, noslip, solver) and the
    top-level default geom class (``solref``, ``solimp``,
    ``condim``).  Geoms or child default classes that set their own ``solref``/``solimp``
    keep them unless ``override_geoms`` is true, in which case every geom in the model gets
    the values explicitly.  Friction coefficients are left to the model.  Returns the root.
    """
    opt = mjcf_root.option
    for key, value in option_attributes().items():
        setattr(opt, key, value)
    geom_default = mjcf_root.default.geom
    for key, value in geom_default_attributes().items():
        setattr(geom_default, key, value)
    if override_geoms:
        for geom in mjcf_root.find_all("geom"):
            geom.solref = list(SOLREF)
            geom.solimp = list(SOLIMP)
    return mjcf_root
