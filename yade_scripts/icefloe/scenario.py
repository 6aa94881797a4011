"""The YADE scene of a notched floe, its time loop, and a run's outputs.

:func:`prepare` turns a :class:`~icefloe.spec.FloeSpec` into a :class:`Model`
(packing, links, masses, jack, stable step) with numpy alone;
:func:`build_scene` puts a model into YADE; :func:`simulate` runs the loop;
:func:`run` does all of it and writes ``breaks.csv``, ``history.csv``,
``run.json``, the figures, and the acoustic record.

The scene (docs/floe.md): spheres in the plane z = 0 with z
and all rotations blocked, masses ``ρ H × area share``; one cohesive CPM link
per packing link, made explicitly (no collider: the links are the lattice).  A
broken link whose particles later come closer than two radii makes a new,
non-cohesive CPM contact (compression only), as closing crack faces would.
"""
from dataclasses import dataclass
import datetime
import json
import os
import platform
import resource
import sys
import time

import numpy as np

from . import __version__, breaklog, crackpath, energy, jack, lattice, links, packing, vtk
from .spec import FloeSpec

#: Sphere radius as a fraction of ``lmin``: less than half, so particles touch
#: (and a broken link can make a contact) only when squeezed below ``0.8 lmin``.
RADIUS_FRACTION = 0.4
#: The jack springs' tensile limit strain: their pull stays below 1e-2 Pa.
JACK_TENSILE_STRAIN = 1.0e-12
#: ... and a breaking strain (CPM's epsFracture) no jack spring reaches.
JACK_NEVER_BREAKS = 1.0e3


@dataclass
class Model:
    """Everything a run needs that numpy can compute before YADE starts."""
    spec: FloeSpec
    packing: packing.Packing
    links: links.LinkSet
    mass: np.ndarray          # kg per particle
    faces: jack.NotchFaces
    jack_pairs: np.ndarray    # (P, 2) particles joined by the jack's springs
    jack_area: float          # m², cross-section of each jack spring
    omega_max: float          # rad/s, largest natural frequency (lattice + jack)
    dt: float                 # s, the step used (dt_safety x the damped stable step)
    dt_gershgorin: float      # s, the cruder bound, for comparison
    young: float              # Pa, lattice modulus from the static virtual test
    poisson: float            # lattice Poisson's ratio

    @property
    def tip(self):
        return (self.spec.notch, self.spec.size / 2)


def prepare(spec):
    """Packing, links, masses, jack and stable step for ``spec`` (checked)."""
    rng = np.random.default_rng(spec.seed)
    pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax, rng,
                             spec.lattice)
    ls = links.for_packing(spec, pk, rng)
    mass = spec.density * spec.thickness * pk.area
    k = ls.stiffness(pk.length)
    faces = jack.notch_faces(pk, spec.jack_length, spec.gauge_particles)
    pairs = jack.jack_pairs(pk.pos, faces)
    # each jack spring as stiff as a lattice link of the same length
    link_area = jack_area = float(ls.area[0])
    jack_len = np.linalg.norm(pk.pos[pairs[:, 1]] - pk.pos[pairs[:, 0]], axis=1)
    K = lattice.stiffness_matrix(pk.pos, np.vstack([pk.links, pairs]),
                                 np.concatenate([k, spec.young * jack_area / jack_len]))
    omega = lattice.max_angular_frequency(K, mass)
    # the material's moduli: the same lattice without the notch cut
    whole = np.vstack([pk.links, pk.cut])
    whole_len = np.linalg.norm(pk.pos[whole[:, 1]] - pk.pos[whole[:, 0]], axis=1)
    young, poisson = lattice.uniaxial_moduli(pk.pos, whole, spec.young * link_area / whole_len,
                                             spec.size, spec.thickness)
    # the stable step with YADE's local damping, which lowers 2/ω by √(1 + damping),
    # and the links' viscosity
    dt = spec.dt_safety * lattice.stable_time_step(omega, spec.damping, spec.viscous_time)
    return Model(spec=spec, packing=pk, links=ls, mass=mass, faces=faces, jack_pairs=pairs,
                 jack_area=jack_area, omega_max=omega, dt=dt,
                 dt_gershgorin=lattice.gershgorin_time_step(K, mass),
                 young=young, poisson=poisson)


def build_scene(O, pos, pairs, mass, ls, spec, dt, jack_pairs=(), jack_area=0.0):
    """Fill YADE's ``O`` with particles ``pos`` (N, 2), links ``pairs`` (M, 2).

    ``ls`` is the :class:`~icefloe.links.LinkSet`, ``mass`` (N,) kg.  The jack's
    springs join ``jack_pairs`` with cross-section ``jack_area``: CPM links that
    never break and carry no tension (their tensile strength is negligible,
    and CPM damages a link in tension only), so they push and never pull.
    Returns the CPM law functor.  Body ids equal particle indices.

    With ``spec.viscous_time`` τ > 0 every link also carries the paper's viscous
    stress σ = η ε̇ (η = E τ) as a linear dashpot of ``c = τ E A / l``.  YADE holds
    one interaction per pair of bodies, so each particle is a clump of two
    coincident spheres: body ``i`` carries the CPM links, body ``N + i`` the
    dashpots (YADE's ``Law2_ScGeom_FrictViscoPhys_CundallStrackVisco`` with no
    spring, ``neverErase``), and the clump ``2N + i`` the mass and the motion.
    :func:`erase_dashpot` takes a link's dashpot away when the link breaks.
    """
    from yade import utils
    from yade.wrapper import (CpmMat, ForceResetter, FrictViscoMat, Ig2_Sphere_Sphere_ScGeom,
                              InteractionLoop, Ip2_CpmMat_CpmMat_CpmPhys,
                              Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys,
                              Law2_ScGeom_CpmPhys_Cpm, Law2_ScGeom_FrictViscoPhys_CundallStrackVisco,
                              NewtonIntegrator)
    O.reset()
    # poisson = 0 makes G = 0: normal force only.  sigmaT/epsCrackOnset here are
    # placeholders overwritten per link below; damLaw 0 is the linear softening.
    mat = O.materials.append(CpmMat(young=ls.young, poisson=0.0, frictionAngle=0.0,
                                    sigmaT=float(np.mean(ls.strength)),
                                    epsCrackOnset=float(np.mean(ls.eps_peak)),
                                    relDuctility=float(spec.link_ductility), damLaw=0,
                                    density=spec.density))
    radius = RADIUS_FRACTION * spec.lmin
    viscous = spec.viscous_time > 0
    spheres = [utils.sphere((float(x), float(y), 0.0), radius, material=mat) for x, y in pos]
    O.bodies.append(spheres)
    if viscous:
        # the placeholder modulus and Poisson's ratio only keep the functor's
        # first-step stiffnesses finite; they are set to zero below
        dash = O.materials.append(FrictViscoMat(young=1.0, poisson=1.0, frictionAngle=0.0,
                                                density=spec.density, betan=0.0))
        O.bodies.append([utils.sphere((float(x), float(y), 0.0), radius, material=dash)
                         for x, y in pos])
        n = len(pos)
        carriers = [O.bodies.clump([i, n + i]) for i in range(n)]
    else:
        carriers = range(len(pos))
    for cid, m in zip(carriers, mass):
        st = O.bodies[cid].state
        st.mass = float(m)
        st.blockedDOFs = "zXYZ"
    # The compression cap fc = compression·ft with a perfectly plastic plateau.
    law = Law2_ScGeom_CpmPhys_Cpm(epsSoft=-spec.compression * spec.strength / spec.young,
                                  relKnSoft=0.0)
    ip2 = [Ip2_CpmMat_CpmMat_CpmPhys(cohesiveThresholdIter=1)]
    law2 = [law]
    if viscous:
        ip2.append(Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys())
        law2.append(Law2_ScGeom_FrictViscoPhys_CundallStrackVisco(neverErase=True))
    O.engines = [ForceResetter(),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], ip2, law2),
                 NewtonIntegrator(damping=spec.damping)]
    for i, j in list(pairs) + list(jack_pairs):
        utils.createInteraction(int(i), int(j))
    if viscous:
        for i, j in pairs:
            utils.createInteraction(n + int(i), n + int(j))
    # CPM sets refLength, crossSection, kn and epsFracture in a link's first step
    # (at rest, so that step moves nothing); the per-link values go in after it.
    O.dt = dt
    O.step()
    for k, (i, j) in enumerate(pairs):
        ph = O.interactions[int(i), int(j)].phys
        ph.crossSection = float(ls.area[k])
        ph.epsCrackOnset = float(ls.eps_peak[k])
        ph.epsFracture = float(ls.eps_break[k])
        ph.undamagedCohesion = float(ls.strength[k])
        ph.kn = ph.crossSection * ph.E / ph.refLength
        if viscous:
            dp = O.interactions[n + int(i), n + int(j)].phys
            dp.kn = dp.ks = 0.0
            # the law takes the normal velocity scaled by (r1 + r2)/distance
            # (its contact-point velocity); the link's own length undoes it
            dp.cn = spec.viscous_time * ph.kn * ph.refLength / (2.0 * radius)
    for i, j in jack_pairs:
        ph = O.interactions[int(i), int(j)].phys
        ph.crossSection = float(jack_area)
        ph.epsCrackOnset = JACK_TENSILE_STRAIN
        ph.epsFracture = JACK_NEVER_BREAKS
        ph.undamagedCohesion = spec.young * JACK_TENSILE_STRAIN
        ph.kn = ph.crossSection * ph.E / ph.refLength
    return law


def erase_dashpot(O, n, i, j):
    """Take the dashpot of the broken link between particles ``i`` and ``j`` away
    (``n`` particles; see :func:`build_scene`)."""
    O.interactions.erase(n + int(i), n + int(j))


class JackDriver:
    """Sets the jack's stroke from the servo, reads gauges and jack force, and
    accounts the jack's work (:class:`icefloe.energy.JackWork`).

    The servo sets, at each update, the stroke the jack reaches by the next
    one; :meth:`ramp` moves it there in equal parts before each step, as an
    oil column moves, not in one jump (a jump every few steps rings the
    lattice: on a 12 m floe the local damping then took a third of the
    jack's work before the peak, ten times what it takes with the ramp).
    ``contact_sum`` is the sum of two particles' radii (the springs'
    geometry), ``dt`` the time step, ``every`` the steps between updates.
    """

    def __init__(self, O, faces, jack_pairs, servo, contact_sum, dt, every):
        self.O, self.faces, self.servo = O, faces, servo
        self.contact_sum, self.dt, self.every = contact_sum, dt, every
        # plain ints and dicts: this runs in the time loop, numpy scalars are slow there
        self.gauges = {name: [int(i) for i in getattr(faces, name)] for name in
                       ("upper_gauge", "lower_gauge", "upper_mouth", "lower_mouth")}
        self.pairs = [(int(i), int(j)) for i, j in jack_pairs]
        self.jack_ids = sorted({i for p in self.pairs for i in p})
        self.gauge_ids = sorted(set(sum(self.gauges.values(), [])) - set(self.jack_ids))
        self.x, self.y, self.vx, self.vy = {}, {}, {}, {}
        self._read()
        g = self.gauges
        self.cod0 = jack.opening(self.y, g["upper_gauge"], g["lower_gauge"])
        self.cmod0 = jack.opening(self.y, g["upper_mouth"], g["lower_mouth"])
        self.cod = self.cmod = self.force = 0.0
        # the springs' phys objects stay valid: jack springs never break
        self.springs = [O.interactions[i, j].phys for i, j in self.pairs]
        self.refpd0 = [ph.refPD for ph in self.springs]
        pos = np.array([[(self.x[i], self.y[i]) for i in p] for p in self.pairs])
        d = pos[:, 1] - pos[:, 0]                     # upper -> lower
        n = d / np.linalg.norm(d, axis=1)[:, None]
        self.ny = [abs(float(v)) for v in n[:, 1]]
        self.nx = [float(v) for v in n[:, 0]]
        self.fx = dict.fromkeys(self.jack_ids, 0.0)
        self.delta = [0.0] * len(self.pairs)
        self.pushing = [False] * len(self.pairs)
        self.lagged = self._lagged_gaps()
        self.work = energy.JackWork([ph.kn for ph in self.springs], dt)

    def _read(self):
        """Gauge positions; jack particles' positions and velocities."""
        bodies = self.O.bodies
        for i in self.gauge_ids:
            self.y[i] = bodies[i].state.pos[1]
        for i in self.jack_ids:
            st = bodies[i].state
            p, v = st.pos, st.vel
            self.x[i], self.y[i], self.vx[i], self.vy[i] = p[0], p[1], v[0], v[1]

    def _gaps(self):
        x, y = self.x, self.y
        return [((x[j] - x[i])**2 + (y[j] - y[i])**2)**0.5 for i, j in self.pairs]

    def _lagged_gaps(self):
        """Each spring's length one step ago: now less the last half step's opening (m)."""
        x, y, vx, vy, h = self.x, self.y, self.vx, self.vy, self.dt
        lagged = []
        for (i, j), d in zip(self.pairs, self._gaps()):
            dx, dy = x[j] - x[i], y[j] - y[i]
            lagged.append(d - h * ((vx[j] - vx[i]) * dx + (vy[j] - vy[i]) * dy) / d)
        return lagged

    def compression(self):
        """Each spring's compression now (m): how far the faces are closer than its rest length."""
        return [self.contact_sum - d - ph.refPD for d, ph in zip(self._gaps(), self.springs)]

    def _advance(self):
        """Read the particles; account the x-forces' work and the springs'
        opening over the block just ended."""
        x_before = [self.x[i] for i in self.jack_ids]
        self._read()
        self.work.block([self.fx[i] for i in self.jack_ids],
                        [self.x[i] - x0 for i, x0 in zip(self.jack_ids, x_before)])
        lagged = self._lagged_gaps()
        self.work.travel(self.pushing, self.delta, [a - b for a, b in zip(lagged, self.lagged)])
        self.lagged = lagged

    def update(self, t):
        """At servo time ``t`` (s): read COD, CMOD (m) and force (N); aim the stroke."""
        self._advance()
        g = self.gauges
        self.cod = jack.opening(self.y, g["upper_gauge"], g["lower_gauge"]) - self.cod0
        self.cmod = jack.opening(self.y, g["upper_mouth"], g["lower_mouth"]) - self.cmod0
        # force of the last step: compressive spring forces' components across the notch
        push = [max(-ph.Fn, 0.0) for ph in self.springs]
        self.force = sum(c * ny for c, ny in zip(push, self.ny))
        # A flat jack pushes normal to the faces; a spring pushes along its own,
        # slightly tilted line.  Permanent forces cancel the springs' x-parts
        # (as of this update), so the jack loads in pure mode I.
        old, fx = self.fx, dict.fromkeys(self.jack_ids, 0.0)
        for (up, lo), c, nx in zip(self.pairs, push, self.nx):
            fx[up] += c * nx
            fx[lo] -= c * nx
        forces = self.O.forces
        for i, f in fx.items():
            forces.setPermF(i, (f, 0.0, 0.0))
        self.work.force_change([fx[i] - old[i] for i in self.jack_ids],
                               [self.vx[i] for i in self.jack_ids])
        self.fx = fx
        stroke = self.servo.update(t, self.cod)
        # CPM's strain is (refPD − penetrationDepth)/refLength: lowering refPD by
        # the stroke's share along the spring lengthens its free length by it
        self.delta = [(ph.refPD - (pd0 - stroke * ny)) / self.every
                      for ph, pd0, ny in zip(self.springs, self.refpd0, self.ny)]
        self.pushing = [p > 0.0 for p in push]
        return self.force

    def ramp(self):
        """Before a step: move the stroke one part of the way to the servo's aim."""
        self.work.shift([-ph.Fn for ph in self.springs], self.delta)
        for ph, d in zip(self.springs, self.delta):
            ph.refPD -= d

    def work_on_floe(self):
        """The jack's work on the floe up to now, J (the last block included)."""
        self._advance()
        return self.work.on_floe(self.compression())


def energy_balance(O, model, driver, detector):
    """``run.json``'s ``energy`` at the end of the loop (see :mod:`icefloe.energy`).

    The balance is taken at a whole step ``n``: positions ``x_n`` for the
    elastic energy and the jack, and for the kinetic energy leap-frog's own
    measure ``½ m v(n−½)·v(n+½)``, which it conserves with ``½ xᵀKx``
    (``½ m v²`` at a half step overstates the lattice's fastest modes, up to
    fivefold near the stable step).  So one more step is made here, and the
    ``detector`` logs what breaks in it; what the broken links dissipated is
    its log's (breaks.csv).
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
    damping = O.energy["nonviscDamp"] if "nonviscDamp" in O.energy.keys() else 0.0
    record = energy.balance(work, elastic, kinetic, dissipated, damping)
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


def simulate(O, model, log, history_path, progress=print):
    """Run the time loop for ``model.spec.duration``; return timings and counts.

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
                        2.0 * RADIUS_FRACTION * spec.lmin, model.dt, every)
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
    O.trackEnergy = True
    t_origin = O.time
    step, ramp, count_real = O.step, driver.ramp, O.interactions.countReal
    step_time = 0.0
    clock = time.perf_counter
    start = last = clock()
    with open(history_path, "w") as hist:
        hist.write("t_s,jack_force_n,cod_m,cmod_m,broken_links,cod_target_m,stroke_m\n")
        for block in range(n_blocks):
            t = O.time - t_origin
            driver.update(t)
            if frames is not None and frames.due(t):
                frames.write(t, *particle_motion(O, len(model.packing.pos)), detector.break_time)
            hist.write(f"{t!r},{driver.force!r},{driver.cod!r},{driver.cmod!r},"
                       f"{log.count},{servo.target(t)!r},{servo.stroke!r}\n")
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
                hist.flush()
    wall = clock() - start
    energy = energy_balance(O, model, driver, detector)
    return {"steps": n_blocks * every, "wall_s": wall, "yade_step_s": step_time,
            "engines_s": wall - step_time, "broken_links": log.count,
            "break_scans": detector.scans, "energy": energy}


def _utc_now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _peak_memory_mib():
    """The process's largest resident set so far, MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def versions():
    """Versions of the software a run used."""
    import matplotlib
    import scipy
    out = {"icefloe": __version__, "python": sys.version.split()[0], "numpy": np.__version__,
           "scipy": scipy.__version__, "matplotlib": matplotlib.__version__,
           "platform": platform.platform()}
    try:
        import yade.config
        out["yade"] = yade.config.version
    except ImportError:
        out["yade"] = None
    return out


def model_summary(model):
    """The numbers of a model that go into ``run.json``."""
    pk = model.packing
    ls = model.links
    return {"lattice": model.spec.lattice, "particles": len(pk.pos), "links": len(pk.links),
            "links_cut_by_notch": len(pk.cut), "mean_coordination": pk.coordination,
            "mean_link_length_m": float(pk.length.mean()),
            "mean_spacing_m": model.spec.mean_spacing,
            "softening": model.spec.softening, "link_ductility": model.spec.link_ductility,
            "micro_fracture_energy_j_m2": float(np.mean(ls.fracture_energy(pk.length) / ls.area)),
            "link_cross_section_m2": float(model.links.area[0]),
            "link_width_m": float(model.links.area[0] / model.spec.thickness),
            "total_mass_kg": float(model.mass.sum()),
            "omega_max_rad_s": model.omega_max, "dt_s": model.dt,
            "dt_stable_s": lattice.stable_time_step(model.omega_max, model.spec.damping,
                                                    model.spec.viscous_time),
            "dt_stable_undamped_s": 2.0 / model.omega_max,
            "dt_gershgorin_s": model.dt_gershgorin,
            "dt_paper_s": 3.0e-4,
            "lattice_young_pa": model.young, "lattice_poisson": model.poisson,
            "p_wave_speed_m_s": float(lattice.longitudinal_wave_speed(
                model.young, model.poisson, model.spec.density)),
            "jack_particles": [len(model.faces.upper_jack), len(model.faces.lower_jack)],
            "jack_springs": len(model.jack_pairs), "jack_spring_area_m2": model.jack_area,
            "gauge_particles": [len(model.faces.upper_gauge), len(model.faces.lower_gauge)]}


def load_results(history):
    """Peak load, its time, and the time the load fell to half of it after the peak."""
    t, force = history["t_s"], history["jack_force_n"]
    ipk = int(np.argmax(force))
    after = np.flatnonzero(force[ipk:] <= 0.5 * force[ipk])
    t50 = float(t[ipk + after[0]]) if after.size else None
    return {"peak_load_n": float(force[ipk]), "peak_time_s": float(t[ipk]),
            "half_post_peak_time_s": t50}


def servo_error(history, t_end):
    """Largest |COD − ramp| over (0.1 t_end, t_end], relative to the ramp there."""
    t, cod, goal = history["t_s"], history["cod_m"], history["cod_target_m"]
    window = (t > 0.1 * t_end) & (t <= t_end)
    return float(np.max(np.abs(cod[window] - goal[window]) / goal[window]))


def read_history(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def write_json(path, record):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(record, f, indent=2, default=_jsonable)
    os.replace(tmp, path)


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")


def synthesize_acoustics(breaks_path, out_dir, progress=print):
    """Make the hydrophone record with ``icefrac_acoustics``; report what happened.

    The acoustics package is optional at run time: when it cannot be imported the
    run still finishes, and the returned status says the step was skipped and why.
    """
    try:
        from icefrac_acoustics import cli
    except ImportError as exc:
        reason = f"icefrac_acoustics is not available ({exc})"
        progress(f"acoustics step SKIPPED: {reason}; breaks.csv and run.json are ready "
                 f"for `icefrac-acoustics synth {breaks_path} --out {out_dir}`")
        return {"status": "skipped", "reason": reason}
    cli.main(["synth", str(breaks_path), "--out", str(out_dir)])
    return {"status": "done"}


def run(spec, model=None, model_s=None, progress=print):
    """A whole run for ``spec``: check, model, YADE loop, outputs.  Returns run.json's dict.

    ``model`` is :func:`prepare`'s result when the caller already has it (made
    in ``model_s`` seconds).  Nothing is written before the spec and the model
    are known to be good.
    """
    spec.check()
    from yade import O
    clock = time.perf_counter
    t0 = clock()
    if model is None:
        model = prepare(spec)
        model_s = clock() - t0
    start = clock() - model_s              # the run's own clock, the model included
    stages = {"model_s": model_s}
    os.makedirs(spec.out, exist_ok=True)
    paths = {name: os.path.join(spec.out, name) for name in
             ("breaks.csv", "history.csv", "run.json")}
    record = {"parameters": spec.as_dict(), "seed": spec.seed,
              "hydrophone_xyz_m": list(spec.hydrophone), "ice_thickness_m": spec.thickness,
              "ice_density_kg_m3": spec.density,
              "floe_size_m": spec.size, "notch_m": spec.notch,
              "notch_tip_m": list(model.tip), "versions": versions(),
              "model": model_summary(model), "stages_s": stages,
              "damping": {"local": spec.damping, "viscous_time_s": spec.viscous_time,
                          "viscous_ratio_highest_mode": 0.5 * model.omega_max * spec.viscous_time},
              "host": platform.node(), "started_utc": _utc_now(), "status": "running"}
    write_json(paths["run.json"], record)
    s = record["model"]
    progress(f"icefloe: {s['particles']} particles, {s['links']} links "
             f"(coordination {s['mean_coordination']:.2f}), lattice E = "
             f"{model.young / 1e6:.0f} MPa, nu = {model.poisson:.3f}, "
             f"dt = {model.dt * 1e3:.4f} ms (stable {s['dt_stable_s'] * 1e3:.4f} ms; "
             f"paper 0.3 ms)")
    t0 = clock()
    build_scene(O, model.packing.pos, model.packing.links, model.mass, model.links, spec,
                model.dt, model.jack_pairs, model.jack_area)
    stages["scene_s"] = clock() - t0
    log = breaklog.BreakLog(paths["breaks.csv"])
    try:
        loop = simulate(O, model, log, paths["history.csv"], progress)
    finally:
        log.close()
    stages["simulate_s"] = loop["wall_s"]
    history = read_history(paths["history.csv"])
    results = load_results(history)
    results.update({"breaks": loop["broken_links"], "steps": loop["steps"],
                    "steps_per_s": loop["steps"] / loop["wall_s"],
                    "yade_step_s": loop["yade_step_s"], "engines_s": loop["engines_s"],
                    "engines_percent_of_yade": 100.0 * loop["engines_s"] / loop["yade_step_s"],
                    "break_scans": loop["break_scans"],
                    "servo_max_rel_error_before_peak": servo_error(history, results["peak_time_s"])})
    record["results"] = results
    record["energy"] = loop["energy"]
    record["crack_path"] = crackpath.run_measures(breaklog.read_breaks(paths["breaks.csv"]),
                                                  spec.size, results["half_post_peak_time_s"])
    write_json(paths["run.json"], record)
    t0 = clock()
    from . import plots
    plots.all_figures(model, paths["breaks.csv"], history, results,
                      os.path.join(spec.out, "figures"))
    stages["figures_s"] = clock() - t0
    if spec.acoustics:
        t0 = clock()
        record["acoustics"] = synthesize_acoustics(paths["breaks.csv"], spec.out, progress)
        stages["acoustics_s"] = clock() - t0
    else:
        record["acoustics"] = {"status": "skipped", "reason": "acoustics disabled (--no-acoustics)"}
    stages["run_s"] = clock() - start
    record.update(finished_utc=_utc_now(), peak_memory_mib=_peak_memory_mib(), status="complete")
    write_json(paths["run.json"], record)
    progress(f"icefloe: {results['breaks']} breaks; peak load {results['peak_load_n'] / 1e6:.3f} MN "
             f"at {results['peak_time_s']:.3f} s; {loop['steps']} steps at "
             f"{results['steps_per_s']:.0f} steps/s; engines "
             f"{results['engines_percent_of_yade']:.1f} % of YADE's step; outputs in {spec.out}")
    return record
