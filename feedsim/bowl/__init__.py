"""Vibratory bowl feeder with V-traps (Goemans & van der Stappen): pure design and theory.

Modules:
    poses      track poses of a polyhedral part (section 2.1), floor features, star-hulls (Def. 3)
    traps      V-trap placements, safety (Lemma 4), critical trap functions, the solution set
    hopping    section 4: jump-unsafe sets, elimination of false safety, jump-valid alphas
    conveying  point-mass conveying theory on an inclined vibrating track (Boothroyd, Gaberson)
    plant      the only MuJoCo-facing module (imports mujoco; not imported here)

Track frame (``docs/cli.md``): the wall lies along the x axis (y = 0), the floor is
0 <= y <= width, parts travel +x, z is up.  Lengths in metres, angles in radians.
"""
