"""Virtual tests of an un-notched square in YADE, for test_elastic.py.

    yade -n -x yade_elastic.py uniaxial OUT.json     quasi-static tension
    yade -n -x yade_elastic.py wave OUT.json         plane pulse across the floe

Both use the floe's link law and masses (icefloe.scene.build_scene) and write
the YADE result with the static lattice's prediction for the same packing.
"""
import json
import sys

import numpy as np
from yade import O

from icefloe import lattice, links, packing, scene
from icefloe.spec import FloeSpec

mode, out_json = sys.argv[1], sys.argv[2]
size = 15.0 if mode == "uniaxial" else 30.0
spec = FloeSpec(size=size, lmin=0.75, damping=0.8 if mode == "uniaxial" else 0.0)
rng = np.random.default_rng(5)
pos = packing.random_sequential(size, size, spec.particles, spec.lmin, rng)
pairs, length = packing.find_links(pos, spec.lmax)
ls = links.make_links(len(pairs), links.link_width(pos, pairs, size), spec.thickness,
                      spec.young, spec.strength, spec.ductility, 0.0, rng)
mass = spec.density * spec.thickness * packing.area_shares(pos, size, size)
k = ls.stiffness(length)
E, nu = lattice.uniaxial_moduli(pos, pairs, k, size, spec.thickness)
omega = lattice.max_angular_frequency(lattice.stiffness_matrix(pos, pairs, k), mass)
dt = 0.9 * 2 / omega
scene.build_scene(O, pos, pairs, mass, ls, spec, dt)
band = float(length.max())
left = np.flatnonzero(pos[:, 0] < band)
right = np.flatnonzero(pos[:, 0] > size - band)
result = {"young_static": E, "poisson_static": nu, "dt": dt}

if mode == "uniaxial":
    # Left band held in x, right band pulled in x at a slow rate, then held; the
    # rest free.  Heavy local damping brings it to rest (a static test).
    delta = 2e-5 * size          # a quarter of the peak strain: elastic
    ramp_steps, hold_steps = 4000, 4000
    for i in left:
        O.bodies[int(i)].state.blockedDOFs = "xzXYZ"
    pin = left[np.argmin(np.abs(pos[left, 1] - size / 2))]
    O.bodies[int(pin)].state.blockedDOFs = "xyzXYZ"
    for i in right:
        O.bodies[int(i)].state.blockedDOFs = "xzXYZ"
        O.bodies[int(i)].state.vel = (delta / (ramp_steps * dt), 0, 0)
    for n in range(ramp_steps):
        O.step()
    for i in right:
        O.bodies[int(i)].state.vel = (0, 0, 0)
    for n in range(hold_steps):
        O.step()
    force = -sum(O.forces.f(int(i))[0] for i in right)
    u = np.array([[b.state.pos[0] - x, b.state.pos[1] - y]
                  for b, (x, y) in zip(O.bodies, pos)])
    inner = (pos[:, 0] > 2 * band) & (pos[:, 0] < size - 2 * band)
    eps_x = np.polyfit(pos[inner, 0], u[inner, 0], 1)[0]
    eps_y = np.polyfit(pos[inner, 1], u[inner, 1], 1)[0]
    result.update(young_yade=force / (size * spec.thickness) / eps_x,
                  poisson_yade=-eps_y / eps_x, right_disp=float(np.mean(u[right, 0])),
                  delta=delta)
else:
    # A half-sine velocity pulse of the left band launches a plane wave; two
    # stations in the middle third time its peak.
    pulse, v0 = 3.0e-3, 1.0e-3
    for i in left:
        O.bodies[int(i)].state.blockedDOFs = "xzXYZ"
    mid = (pos[:, 1] > size / 3) & (pos[:, 1] < 2 * size / 3)
    stations = [np.flatnonzero(mid & (np.abs(pos[:, 0] - x) < 1.0)) for x in (8.0, 22.0)]
    c_guess = np.sqrt(E / (spec.density * (1 - nu**2)))
    # stop before the wave reflected at the right edge can reach the second station
    n_steps = int((size + (size - 22.0) - 2.0) / c_guess / dt)
    vx = np.zeros((n_steps, 2))
    for n in range(n_steps):
        t = O.time
        v = v0 * np.sin(np.pi * t / pulse) if t < pulse else 0.0
        for i in left:
            O.bodies[int(i)].state.vel = (v, 0, 0)
        O.step()
        for s, ids in enumerate(stations):
            vx[n, s] = np.mean([O.bodies[int(i)].state.vel[0] for i in ids])
    result.update(vx=vx.tolist(), station_x=[float(np.mean(pos[ids, 0])) for ids in stations],
                  density=spec.density)
with open(out_json, "w") as f:
    json.dump(result, f)
