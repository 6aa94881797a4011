"""What YADE's energy tracker costs inside its own step, on the default 30 m floe.

    yade -n -x benchmarks/yade_energy_cost.py [STEPS]

The run's energy balance takes the local damping's dissipation from YADE's
tracker (``O.trackEnergy``), which books every interaction's and every
body's energy terms inside the step, beyond the reach of icefrac's own
engine timings.  The un-notched, unloaded floe, its particles set moving
slightly, is stepped in alternating blocks of STEPS (default 1500) with the
tracker off and on, three times each; printed: each block's time and the
ratio of the fastest blocks, on and off, measured in this one run.
"""
import sys
import time

import numpy as np
from yade import O

from icefloe import lattice, links, packing, scene
from icefloe.spec import FloeSpec

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 1500
spec = FloeSpec().check()
rng = np.random.default_rng(spec.seed)
pk = packing.square_floe(spec.size, 0.0, spec.particles, spec.lmin, spec.lmax, rng, spec.lattice)
ls = links.for_packing(spec, pk, rng)
mass = spec.density * spec.thickness * pk.area
omega = lattice.max_angular_frequency(lattice.stiffness_matrix(pk.pos, pk.links,
                                                               ls.stiffness(pk.length)), mass)
scene.build_scene(O, pk.pos, pk.links, mass, ls, spec,
                     spec.dt_safety * lattice.stable_time_step(omega, spec.damping))
for body in O.bodies:
    if body.dynamic:
        body.state.vel = (*(1e-3 * rng.standard_normal(2)), 0.0)
blocks = {False: [], True: []}
for _ in range(3):
    for tracked in (False, True):
        O.trackEnergy = tracked
        t0 = time.perf_counter()
        O.run(steps, True)
        blocks[tracked].append(time.perf_counter() - t0)
print(f"{len(pk.pos)} particles, {len(pk.links)} links, blocks of {steps} steps (s):")
print(f"  energy tracker off: {', '.join(f'{t:.2f}' for t in blocks[False])}")
print(f"  energy tracker on:  {', '.join(f'{t:.2f}' for t in blocks[True])}")
print(f"  on / off, fastest blocks: {min(blocks[True]) / min(blocks[False]):.3f}")
