"""The time loop of a run: the jack's servo, YADE's steps, the break log and the history.

:func:`simulate` runs the loop and, at its end, :func:`energy_balance` takes
the energy balance of ``run.json`` (see :mod:`icefloe.energy`).
"""
import os
import time

import numpy as np

from . import breaklog, energy, jack, vtk
from .driver import JackDriver
from .scene import erase_dashpot


def energy_balance(O, model, driver, detector):
    """``run.json``'s ``energy`` at the end of the loop (see :mod:`icefloe.energy`).

    The balance is taken at a whole step ``n``: positions ``x_n`` for the
    elastic energy and the jack, and for the kinetic energy leap-frog's own
    measure ``½ m v(n−½)·v(n+½)``, which it conserves with ``½ xᵀKx``
    (``½ m v²`` at a half step overstates the lattice's fastest modes, up to
    fivefold near the stable step).  So one more step is made here, and the
    ``detector`` logs what breaks in it; what the broken links dissipated is
    its log's (breaks.csv).  The local damping's share is YADE's energy
    tracker's; with the tracker off (``spec.energy`` false) it is not known,
    and neither are the sum of the terms and the imbalance.
    """
    pk, ls, spec = model.packing, model.links, model.spec
    work = driver.work_on_floe()
    movers = [b for b in O.bodies if b.dynamic and not b.isClumpMember]
    before = [tuple(b.state.vel) for b in movers]   # copies: state.vel is a live view
    O.step()
    detector.check()
    kinetic = sum(0.5 * b.state.mass * (b.state.vel[0] * v[0] + b.state.vel[1] * v[1])
                  for b, v in zip(movers, before))
    elastic = 0.0
    intact = []
    for k, inter in enumerate(detector.interactions):
        if not inter.isReal:
            continue
        ph = inter.phys
        elastic += 0.5 * ph.Fn * (ph.epsN - ph.epsNPl) * ph.refLength
        if ph.isCohesive:
            intact.append((k, ph.kappaD, ph.epsNPl))
    idx = np.array([k for k, _, _ in intact], dtype=int)
    kappa = np.array([kd for _, kd, _ in intact])
    crushed = np.array([-pl for _, _, pl in intact])
    volume = ls.area[idx] * pk.length[idx]
    damaged = energy.damage_dissipation(kappa, ls.eps_peak[idx], ls.eps_break[idx],
                                        ls.strength[idx], ls.area[idx], pk.length[idx])
    cap = spec.compression * spec.strength
    dissipated = {"broken": float(detector.log.energy_j), "damaged": damaged,
                  "crushed": float(np.sum(cap * crushed * volume))}
    if spec.energy:
        damping = O.energy["nonviscDamp"] if "nonviscDamp" in O.energy.keys() else 0.0
    else:
        damping = None
    record = energy.balance(work, elastic, kinetic, dissipated, damping)
    if not spec.energy:
        record["not_computed"] = ("the local damping's share, so the balance: YADE's energy "
                                  "tracker was off (--no-energy)")
    if spec.viscous_time > 0:
        # YADE's viscous law adds its dissipation to no energy tracker, and
        # summing it here would take a Python pass over every link every step
        record["not_counted"] = "the viscous link dashpots' dissipation (untracked)"
    return record


def particle_motion(O, n):
    """Positions (m) and velocities (m/s) of the ``n`` particles, (n, 2) each."""
    states = [O.bodies[i].state for i in range(n)]
    return (np.array([tuple(s.pos)[:2] for s in states]),
            np.array([tuple(s.vel)[:2] for s in states]))


def simulate(O, model, log, history, progress=print):
    """Run the time loop for ``model.spec.duration``; return timings and counts.

    ``log`` is the :class:`~icefloe.breaklog.BreakLog`, ``history`` the
    :class:`~icefloe.record.History`; YADE's ``O`` holds the scene of ``model``.

    In blocks of ``servo_every`` steps: the servo and a history row, then per
    step one ``O.step()`` and the break check.  The wall time inside
    ``O.step()`` is YADE's own; the rest of the loop is icefrac's engines.
    Times in the outputs count from the first loaded step (``t_origin``: the
    scene's set-up step comes before it).
    """
    spec = model.spec
    every = spec.servo_every
    servo = jack.CodServo(spec.cod_rate, every * model.dt, spec.servo_filter,
                          spec.servo_kp, spec.servo_ki)
    driver = JackDriver(O, model.faces, model.jack_pairs, servo,
                        2.0 * model.radius, model.dt, every)
    on_break = None
    if spec.viscous_time > 0:
        n = len(model.packing.pos)

        def on_break(ids):
            for i, j in ids:
                erase_dashpot(O, n, i, j)
    detector = breaklog.BreakDetector(O, model.packing.links, model.packing.length,
                                      model.links.fracture_energy(model.packing.length),
                                      model.tip, log, t_origin=O.time, on_break=on_break)
    n_blocks = int(np.ceil(spec.duration / (model.dt * every)))
    frames = (vtk.Recorder(os.path.join(spec.out, "vtk"), spec.vtk, model.packing.pos,
                           model.packing.links) if spec.vtk > 0 else None)
    O.trackEnergy = bool(spec.energy)
    t_origin = O.time
    step, ramp, count_real = O.step, driver.ramp, O.interactions.countReal
    step_time = 0.0
    clock = time.perf_counter
    start = last = clock()
    for block in range(n_blocks):
        t = O.time - t_origin
        driver.update(t)
        if frames is not None and frames.due(t):
            frames.write(t, *particle_motion(O, len(model.packing.pos)), detector.break_time)
        history.row(t, driver.force, driver.cod, driver.cmod, log.count, servo.target(t),
                    servo.stroke)
        for _ in range(every):
            ramp()
            t0 = clock()
            step()
            step_time += clock() - t0
            if count_real() != detector.n_real:
                detector.check()
        now = clock()
        if now - last >= spec.progress_every:
            last = now
            done = (block + 1) / n_blocks
            progress(f"t = {O.time - t_origin:7.3f} s of {spec.duration:g} s, "
                     f"{log.count} breaks, jack {driver.force / 1e6:6.3f} MN, "
                     f"ETA {(now - start) * (1 - done) / done:5.1f} s")
            history.flush()
    wall = clock() - start
    energy = energy_balance(O, model, driver, detector)
    return {"steps": n_blocks * every, "wall_s": wall, "yade_step_s": step_time,
            "engines_s": wall - step_time, "broken_links": log.count,
            "break_scans": detector.scans, "energy": energy}


