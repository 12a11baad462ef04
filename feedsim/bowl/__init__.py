"""Vibratory bowl feeder with V-traps (Goemans & van der Stappen): pure design and theory.

Modules:
    poses      track poses of a polyhedral part (section 2.1), floor features, star-hulls (Def. 3)
    traps      V-trap placements, safety (Lemma 4), critical trap functions, the solution set
    hopping    section 4: jump-unsafe sets, elimination of false safety, jump-valid alphas
    conveying  point-mass conveying theory on an inclined vibrating track (Boothroyd, Gaberson)
    track      the track's cross-section (width, wall height, tilt) shared by design and models
    helix      the helical bowl's geometry: track surface, straight wall insert, V-trap zone, ramp pieces
    plots      trap space (Fig. 6), poses over their traps, conveying speed figures
    MuJoCo-facing (import mujoco; not imported here; named in pyproject's import-linter contract):
    plant      the straight track segment: trap crossings, pose motion, hop distances
    convey_sim conveying measured on the straight segment (valid, or saying why not)
    bowl_plant the helical bowl: part placement and zones

Track frame (``docs/cli.md``): the wall lies along the x axis (y = 0), the floor is
0 <= y <= width, parts travel +x, z is up.  Lengths in metres, angles in radians.
"""
