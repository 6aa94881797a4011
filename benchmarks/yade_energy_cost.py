"""What a floe run's step costs against YADE's bare step, on the default 30 m floe.

    yade -n -x benchmarks/yade_energy_cost.py [STEPS]

One scene, the notched floe of the default run with its jack, stepped in
blocks of STEPS (default 1500), three rounds of four blocks each:

- YADE's bare step, ``O.run(STEPS, True)`` with the energy tracker off: the
  floor (CPM's interaction loop and the integrator, in C++);
- the same with the tracker on (``O.trackEnergy``), which the energy
  balance needs for the local damping's share;
- the floe's whole time loop (:func:`icefloe.loop.simulate`: the jack's
  ramp, the servo and the history every ``servo_every`` steps, one
  ``countReal()`` per step and the break scans), as a default run makes it,
  tracker on;
- the same loop with ``--no-energy``.

The loop blocks go on loading the floe where the last one left it, and
include the energy balance at their end (one step and one pass over the
links, about 1 % of a block).  Times are this process's CPU time (YADE runs
on one thread here), which other users of the machine disturb far less than
the wall time.  Printed: each block's time per step and, from the fastest
block of each kind, the ratios to the bare step, measured in this one run.
"""
import sys
import tempfile
import time

from yade import O

from icefloe import breaklog, loop, scene
from icefloe.model import prepare
from icefloe.record import History
from icefloe.spec import FloeSpec

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 1500
folder = tempfile.mkdtemp(prefix="yade_energy_cost_")
spec = FloeSpec(out=folder, acoustics=False).check()
model = prepare(spec)
scene.build_scene(O, model.packing.pos, model.packing.links, model.mass, model.links, spec,
                  model.dt, model.jack_pairs, model.jack_area)
# the loop's blocks of servo updates round its steps up to whole blocks
spec.duration = steps * model.dt
spec.progress_every = 1e9


def bare(tracked):
    O.trackEnergy = tracked
    t0 = time.process_time()
    O.run(steps, True)
    return (time.process_time() - t0) / steps


def whole_loop(energy):
    spec.energy = energy
    log = breaklog.BreakLog(f"{folder}/breaks.csv")
    history = History(f"{folder}/history.csv")
    t0 = time.process_time()
    try:
        counts = loop.simulate(O, model, log, history, progress=lambda line: None)
    finally:
        log.close()
        history.close()
    return (time.process_time() - t0) / counts["steps"]


kinds = {"bare, tracker off": lambda: bare(False), "bare, tracker on": lambda: bare(True),
         "floe loop, tracker on": lambda: whole_loop(True),
         "floe loop, --no-energy": lambda: whole_loop(False)}
times = {name: [] for name in kinds}
for _ in range(3):
    for name, block in kinds.items():
        times[name].append(block())
floor = min(times["bare, tracker off"])
print(f"{len(model.packing.pos)} particles, {len(model.packing.links)} links, blocks of "
      f"{steps} steps; CPU time per step (us), three blocks each, and the fastest against "
      "YADE's bare step:")
for name, values in times.items():
    print(f"  {name:24s} {', '.join(f'{1e6 * t:7.1f}' for t in values)}   "
          f"{min(values) / floor:.3f}x")
