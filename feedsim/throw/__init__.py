"""1JAG throwing arm (Lynch, Northrop, Pan): pure analysis, no MuJoCo (see ``docs/throw.md``).

Modules, one job each:

- :mod:`feedsim.throw.part` - hull, edges E^i, centre of mass, radius of gyration, d^i, u_l^i, u_r^i.
- :mod:`feedsim.throw.grasp` - dynamic-grasp test (contact wrench cone), constraints (1)-(4),
  R_grasp, minimum friction.
- :mod:`feedsim.throw.flight` - free flight (eqs. 5-6), sticking impacts (eqs. 7-9), rolling until
  the part settles (§5's full rolling simulation), vectorised over states.
- :mod:`feedsim.throw.throwmap` - the throw map f(i, R), jog/flip, iteration, limit sets, basins.
- :mod:`feedsim.throw.design` - choosing (theta_dot, h) for a wanted final edge (§6).
- :mod:`feedsim.throw.plant` - the MuJoCo arm (the package's only MuJoCo-facing module).
"""
