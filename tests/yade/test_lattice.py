"""Linear lattice: stable step, moduli, isotropy (pure numpy/scipy).

On the paper's 30 m floe at its 0.75 m spacing (a quarter of the model's
particles, and the same random pattern at twice the scale).
"""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from icefloe import lattice, links, packing
from icefloe.spec import FloeSpec


def triangular_lattice(nx, ny, a):
    pos = np.array([[a * (i + 0.5 * (j % 2)), a * np.sqrt(3) / 2 * j]
                    for j in range(ny) for i in range(nx)])
    pairs, _ = packing.find_links(pos, 1.01 * a)
    return pos, pairs


def test_triangular_lattice_moduli_closed_form():
    """Regular triangular truss: E = 2k/(√3 H), ν = 1/3 in plane stress."""
    a, k, H = 1.0, 1.0e9, 2.0
    pos, pairs = triangular_lattice(41, 47, a)
    width = pos[:, 0].max()
    pos = pos - pos.min(axis=0)
    # square-ish block; uniaxial_moduli uses x-extent = size, cross-section size·H
    size = width
    pos = pos[pos[:, 1] <= size]
    pairs, _ = packing.find_links(pos, 1.01 * a)
    E, nu = lattice.uniaxial_moduli(pos, pairs, np.full(len(pairs), k), size, H)
    assert E == pytest.approx(2 * k / (np.sqrt(3) * H), rel=0.03)
    assert nu == pytest.approx(1 / 3, abs=0.02)


@pytest.fixture(scope="module")
def floe():
    spec = FloeSpec(lmin=0.75)
    rng = np.random.default_rng(7)
    pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax, rng)
    ls = links.for_packing(spec, pk, rng)
    return spec, pk, ls


def test_power_iteration_finds_the_highest_frequency(floe):
    spec, pk, ls = floe
    mass = spec.density * spec.thickness * pk.area
    K = lattice.stiffness_matrix(pk.pos, pk.links, ls.stiffness(pk.length))
    s = sp.diags(1 / np.sqrt(np.repeat(mass, 2)))
    lam = spla.eigsh(s @ K @ s, k=1, which="LA")[0][0]
    omega = lattice.max_angular_frequency(K, mass)
    assert omega == pytest.approx(np.sqrt(lam), rel=1e-4)
    # the stable step is near the paper's 0.3 ms, and Gershgorin's bound is cruder
    assert 0.2e-3 < 2 / omega < 0.4e-3
    assert lattice.gershgorin_time_step(K, mass) < 2 / omega


def test_modulus_and_poisson_in_range(floe):
    """Affine cross-section rule: relaxed modulus a little below E, ν near 1/3."""
    spec, pk, ls = floe
    whole = np.vstack([pk.links, pk.cut])
    length = np.linalg.norm(pk.pos[whole[:, 1]] - pk.pos[whole[:, 0]], axis=1)
    E, nu = lattice.uniaxial_moduli(pk.pos, whole, spec.young * ls.area[0] / length,
                                    spec.size, spec.thickness)
    assert 0.8 * spec.young < E < spec.young
    assert 0.25 < nu < 0.45


@pytest.mark.parametrize("angle", [0.41, 1.1])
def test_rotated_packing_has_the_same_modulus(angle):
    """The same random packing turned by an arbitrary angle: E within 5 %.

    (The paper's lattice fails this: its 30 m squares differ from cut to cut by
    13 %, see test_one_packing_is_as_stiff_along_any_direction.)
    """
    spec = FloeSpec(lmin=0.75)

    def modulus(theta):
        pk = packing.rotated_floe(spec.size, spec.particles, spec.lmin, spec.lmax, theta,
                                  np.random.default_rng(11), "rsa")
        k = spec.young * spec.thickness * links.link_width(pk.pos, pk.links, spec.size) / pk.length
        return lattice.uniaxial_moduli(pk.pos, pk.links, k, spec.size, spec.thickness)

    E0, nu0 = modulus(0.0)
    E1, nu1 = modulus(angle)
    assert E1 == pytest.approx(E0, rel=0.05)
    assert nu1 == pytest.approx(nu0, abs=0.05)


@pytest.mark.parametrize("seed", [11, 12])
def test_one_packing_is_as_stiff_along_any_direction(seed):
    """One packing of the 30 m floe, strained along 0-90°: C_nnnn within 5 %.

    Random sequential addition passes (within 3 %).  The paper's lattice,
    relaxed random positions (icefloe.packing), does not: it keeps the density
    fluctuations of fully random positions, whose clusters and holes make a
    30 m square stiffer one way than another (by 27 % for seed 12, 9 % for
    seed 11) — measured, and the reason it is not the default.
    """
    spec = FloeSpec(lmin=0.75)
    pk = packing.square_floe(spec.size, 0.0, spec.particles, spec.lmin, spec.lmax,
                             np.random.default_rng(seed))
    k = spec.young * spec.thickness * links.link_width(pk.pos, pk.links, spec.size) / pk.length
    c = [lattice.directional_stiffness(pk.pos, pk.links, k, spec.size, spec.thickness, a)
         for a in np.radians([0.0, 23.0, 45.0, 63.0, 90.0])]
    assert np.ptp(c) / np.mean(c) < 0.05, c


def test_crack_parallel_tension_ahead_of_the_tip():
    """The floe under the jack has a positive T-stress: ahead of the tip the
    stress along the crack line exceeds the opening stress.

    The static lattice of the 30 m floe under a unit jack load: averaged over
    particles within 1.5 m of the line, σxx > σyy from 3 m ahead of the tip on,
    and σxx stays tensile.  This makes a straight crack directionally unstable
    (Cotterell and Rice); in the lattice it adds to, but does not cause, the
    random drift of the crack (see icefloe/jack.py).
    """
    from icefloe import jack
    spec = FloeSpec(lmin=0.75)
    pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax,
                             np.random.default_rng(spec.seed))
    k = spec.young * spec.thickness * links.link_width(pk.pos, pk.all_pairs, spec.size) / pk.length
    faces = jack.notch_faces(pk, 0.4 * spec.notch, 3)
    K = lattice.stiffness_matrix(pk.pos, pk.links, k)
    u = lattice.static_displacements(K, jack.unit_jack_load(len(pk.pos), faces),
                                     jack.far_edge_pins(pk.pos))
    S = lattice.particle_stresses(pk.pos, pk.links, k, u, pk.area, spec.thickness)
    near_line = np.abs(pk.pos[:, 1] - spec.size / 2) < 1.5
    for ahead in (3.0, 5.0, 8.0):
        sel = near_line & (np.abs(pk.pos[:, 0] - spec.notch - ahead) < 1.5)
        sxx, syy = S[sel, 0, 0].mean(), S[sel, 1, 1].mean()
        assert sxx > 0 and sxx > syy, (ahead, sxx, syy)
    # and right at the tip the opening stress is the larger one
    tip = near_line & (np.abs(pk.pos[:, 0] - spec.notch - 0.75) < 0.75)
    assert S[tip, 1, 1].mean() > S[tip, 0, 0].mean()
