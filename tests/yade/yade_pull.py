"""Un-notched squares of the random material pulled to failure along several directions.

    yade -n -x yade_pull.py OUT_JSON LATTICE SEEDS ANGLES_DEG

Each square is cut from a parent packing turned by the angle
(``icefloe.packing.rotated_floe``), so pulling it along x pulls the material
along that angle.  The particles within a link range of the left edge are held
in x, those of the right edge move in x at a constant speed (a strain rate at
which the peak comes after some forty wave transits), one particle is held in
y; the rest is free.  Recorded per square: the peak of the pulling force over
the cross-section (the tensile strength, Pa) and the broken links' midpoints.
"""
import json
import sys

import numpy as np
from yade import O

from icefloe import lattice, links, packing, scene
from icefloe.spec import FloeSpec

SIDE, LMIN = 15.0, 0.5


def pull(generator, seed, angle):
    spec = FloeSpec(size=SIDE, lmin=LMIN, lmax=2 * LMIN, lattice=generator).check()
    rng = np.random.default_rng(seed)
    pk = packing.rotated_floe(SIDE, spec.particles, LMIN, 2 * LMIN, angle, rng, generator)
    ls = links.for_packing(spec, pk, rng)
    mass = spec.density * spec.thickness * pk.area
    k = ls.stiffness(pk.length)
    omega = lattice.max_angular_frequency(lattice.stiffness_matrix(pk.pos, pk.links, k), mass)
    dt = spec.dt_safety * lattice.stable_time_step(omega, spec.damping)
    scene.build_scene(O, pk.pos, pk.links, mass, ls, spec, dt)
    band = 2 * LMIN
    left = np.flatnonzero(pk.pos[:, 0] < band)
    right = np.flatnonzero(pk.pos[:, 0] > SIDE - band)
    wave = SIDE / lattice.longitudinal_wave_speed(spec.young, 0.3, spec.density)
    speed = 2.0 * spec.strength / spec.young * SIDE / (40 * wave)
    for ids, v in ((left, 0.0), (right, speed)):
        for i in ids:
            s = O.bodies[int(i)].state
            s.blockedDOFs = "xzXYZ"
            s.vel = (v, 0.0, 0.0)
    O.bodies[int(left[np.argmin(np.abs(pk.pos[left, 1] - SIDE / 2))])].state.blockedDOFs = "xyzXYZ"
    peak, force = 0.0, []
    while True:
        for _ in range(20):
            O.step()  # not O.run(20, True), whose wait sleeps: 3/4 of the pulls' time
        f = -sum(O.forces.f(int(i))[0] for i in right)
        force.append(f)
        peak = max(peak, f)
        if f < 0.2 * peak or len(force) * 20 * dt * speed > 4 * spec.strength / spec.young * SIDE:
            break
    broken = [k for k, (i, j) in enumerate(pk.links)
              if not (O.interactions.has(int(i), int(j)) and O.interactions[int(i), int(j)].isReal)]
    mid = 0.5 * (pk.pos[pk.links[broken, 0]] + pk.pos[pk.links[broken, 1]])
    return {"strength_pa": peak / (SIDE * spec.thickness), "broken_mid": mid.tolist(),
            "final_fraction": force[-1] / peak}


out, generator = sys.argv[1], sys.argv[2]
seeds = [int(s) for s in sys.argv[3].split(",")]
angles = [float(a) for a in sys.argv[4].split(",")]
result = {f"{a:g}": [pull(generator, s, np.radians(a)) for s in seeds] for a in angles}
with open(out, "w") as f:
    json.dump({"side_m": SIDE, "lattice": generator, "seeds": seeds, "pulls": result}, f)
