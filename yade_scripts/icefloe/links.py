"""The paper's interparticle link law and its mapping onto YADE's CPM law.

The paper (section "Simulation of ice fracture test by random particle system",
Fig. 2): links carry normal force only; in tension a triangle, rising with the
micro-modulus ``E`` to the micro-strength ``ft`` at strain ``εp = ft/E`` and falling
linearly to zero at ``εb = 1.2 εp``; in compression a cap at ``fc = 6 ft`` with a
residual plateau.  Micro values: ``ft = 0.4 MPa``, ``E = 5,000 MPa``.

YADE's ``Law2_ScGeom_CpmPhys_Cpm`` gives exactly that with
``damLaw = 0`` (linear softening: ``σ = E εp (εb − κ)/(εb − εp)`` on the envelope,
secant unloading), ``poisson = 0`` (``G = 0``: no shear force), per-link
``epsCrackOnset = εp`` and ``epsFracture = εb``, and on the law functor
``epsSoft = −fc/E`` with ``relKnSoft = 0`` (perfectly plastic cap).  CPM deletes
the link in the step its damage exceeds 1, i.e. when ``εN > εb`` in tension.

Cross-section rule.  Every link gets the same cross-section ``A = H b``: the
plate thickness ``H`` times a width ``b`` chosen so that the lattice under a
uniform (affine) strain is as stiff as a continuum of modulus ``E``.  For links
of axial stiffness ``E A / l`` the affine plane-stress modulus of an isotropic
random network is ``E_aff = E Σ b l / (3 Area)``, so ``b = 3 Area / Σ l``.  The
sum is taken over the bulk, away from the floe's edges (where a particle has
neighbours on one side only), so that the material, not the specimen, sets
``b``: the same ice has the same links in a 3 m and in an 80 m floe.  The
lattice relaxes below the affine bound; :func:`icefloe.lattice.uniaxial_moduli`
measures what it really gives.
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class LinkSet:
    """Per-link properties, arrays of length M (SI units).

    area      cross-section A, m²
    strength  tensile micro-strength ft of each link, Pa
    eps_peak  strain at peak force εp = ft/E
    eps_break strain at zero force εb (link breaks beyond it)
    young     micro-modulus E, Pa (one value)
    """
    area: np.ndarray
    strength: np.ndarray
    eps_peak: np.ndarray
    eps_break: np.ndarray
    young: float

    def stiffness(self, length):
        """Axial stiffness E A / l of each link, N/m."""
        return self.young * self.area / length

    def fracture_energy(self, length):
        """Energy a link dissipates by breaking completely in tension, J.

        The area under the triangle: ½ · (ft A) · (εb l).  CPM unloads a damaged
        link along the secant, so whatever the path, a broken link has spent the
        whole triangle.  Plastic work on the compression cap, if the link was
        ever crushed before it broke, is not included (it is not a crack jump).
        """
        return 0.5 * self.strength * self.area * self.eps_break * length


def link_width(pos, pairs, size):
    """The width b = 3 / (Σ l per unit area) of the cross-section rule, m.

    ``pos`` (N, 2) particle centres of a square of side ``size`` (m), ``pairs``
    (M, 2) every pair within range (cut by a notch or not: the material's).
    The link length per unit area is counted over the links whose midpoints
    lie at least one link range (the longest pair) from the edges.
    """
    d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    length = np.linalg.norm(d, axis=1)
    margin = min(float(length.max()), size / 4.0)
    mid = 0.5 * (pos[pairs[:, 0]] + pos[pairs[:, 1]])
    bulk = np.all((mid >= margin) & (mid <= size - margin), axis=1)
    return 3.0 * (size - 2.0 * margin)**2 / float(np.sum(length[bulk]))


def lognormal_strengths(n, mean, cov, rng):
    """``n`` positive link strengths with the given mean and coefficient of variation.

    Lognormal, so no link is weaker than zero; ``cov = 0`` gives the mean for all.
    """
    if cov == 0:
        return np.full(n, float(mean))
    s2 = np.log1p(cov * cov)
    return mean * np.exp(rng.normal(-0.5 * s2, np.sqrt(s2), n))


def for_packing(spec, pk, rng):
    """The links of packing ``pk`` (:class:`icefloe.packing.Packing`) as ``spec``
    makes them: the cross-section rule's width over every pair in range, the
    spec's thickness, modulus, strength and ductility, strengths drawn from
    ``rng``."""
    return make_links(len(pk.links), link_width(pk.pos, pk.all_pairs, pk.size), spec.thickness,
                      spec.young, spec.strength, spec.link_ductility, spec.strength_cov, rng)


def make_links(n, width, thickness, young, strength, ductility, cov, rng):
    """Properties of ``n`` links of cross-section ``thickness`` x ``width`` (m).

    ``ductility`` is εb/εp (the paper: 1.2), ``cov`` the coefficient of variation
    of the link strength, drawn from ``rng``.
    """
    area = np.full(n, thickness * width)
    ft = lognormal_strengths(n, strength, cov, rng)
    eps_peak = ft / young
    return LinkSet(area=area, strength=ft, eps_peak=eps_peak,
                   eps_break=ductility * eps_peak, young=float(young))


def triangle_force(strain, strength, young, ductility, area):
    """Normal force of a virgin link loaded monotonically in tension to ``strain``, N.

    The paper's envelope (Fig. 2), for checking the YADE law against.
    """
    eps_p = strength / young
    eps_b = ductility * eps_p
    rising = young * strain
    falling = strength * (eps_b - strain) / (eps_b - eps_p)
    sigma = np.where(strain <= eps_p, rising, np.clip(falling, 0.0, None))
    return sigma * area
