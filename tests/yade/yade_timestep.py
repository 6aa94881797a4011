"""YADE's leap-frog on the floe lattice just below and just above its stable step.

    yade -n -x yade_timestep.py OUT.json [DAMPING]

ω_max comes from icefloe.lattice (power iteration on the lattice with the
real masses); the stable step is ``lattice.stable_time_step(ω_max, DAMPING)``,
2/ω_max without damping (the default).  Writes the growth of the largest
particle speed over 300 steps started from tiny random velocities, for
dt = 0.95 and 1.05 x that step, with YADE's local damping DAMPING.
"""
import json
import sys

import numpy as np
from yade import O

from icefloe import lattice, links, packing, scene
from icefloe.spec import FloeSpec

damping = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
spec = FloeSpec(size=15.0, lmin=0.75, damping=damping)
rng = np.random.default_rng(2)
pos = packing.random_sequential(spec.size, spec.size, spec.particles, spec.lmin, rng)
pairs, length = packing.find_links(pos, spec.lmax)
ls = links.make_links(len(pairs), links.link_width(pos, pairs, spec.size), spec.thickness,
                      spec.young, spec.strength, spec.ductility, 0.0, rng)
mass = spec.density * spec.thickness * packing.area_shares(pos, spec.size, spec.size)
omega = lattice.max_angular_frequency(lattice.stiffness_matrix(pos, pairs, ls.stiffness(length)),
                                      mass)
limit = lattice.stable_time_step(omega, damping)
growth = {}
for factor in (0.95, 1.05):
    scene.build_scene(O, pos, pairs, mass, ls, spec, factor * limit)
    v0 = 1e-9
    for b, (vx, vy) in zip(O.bodies, rng.uniform(-v0, v0, (len(pos), 2))):
        b.state.vel = (vx, vy, 0.0)
    O.run(300, True)
    vmax = max(np.hypot(b.state.vel[0], b.state.vel[1]) for b in O.bodies)
    growth[str(factor)] = float(vmax / v0)
with open(sys.argv[1], "w") as f:
    json.dump({"omega_max": float(omega), "damping": damping, "dt_limit": float(limit),
               "growth": growth}, f)
