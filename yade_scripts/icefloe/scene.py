"""The YADE scene of a floe: particles, links and the jack's springs.

Spheres in the plane z = 0 with z and all rotations blocked, masses
``ρ H × area share``; one cohesive CPM link per packing link, made
explicitly (no collider: the links are the lattice).  A broken link whose
particles later come closer than two radii makes a new, non-cohesive CPM
contact (compression only), as closing crack faces would (docs/floe.md).
"""
import numpy as np

from .model import RADIUS_FRACTION

#: The jack springs' tensile limit strain: their pull stays below 1e-2 Pa.
JACK_TENSILE_STRAIN = 1.0e-12
#: ... and a breaking strain (CPM's epsFracture) no jack spring reaches.
JACK_NEVER_BREAKS = 1.0e3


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
