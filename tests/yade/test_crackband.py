"""Crack-band softening: a straight cut dissipates the same energy per area at any spacing.

The energy of a cut is that of every link crossing it, each the area of its
triangle (Fig. 2), per unit of cut area (length x ice thickness).  With the
paper's micro values at every spacing ("strain" softening) it falls in
proportion to the spacing; with the crack-band rule it stays put.
"""
import functools

import numpy as np
import pytest

from icefloe import links, packing
from icefloe.spec import FloeSpec

SIDE = 15.0
SPACINGS = (0.75, 0.53, 0.375)


@functools.lru_cache(maxsize=None)
def square(lmin, seed):
    """The packing of a seed and its generator, the same for both softening rules."""
    spec = FloeSpec(size=SIDE, lmin=lmin, lmax=2 * lmin)
    rng = np.random.default_rng(seed)
    return packing.square_floe(SIDE, 0.0, spec.particles, lmin, 2 * lmin, rng), rng.bit_generator.state


def cut_energy(lmin, softening, seed):
    """Mean energy per area (J/m²) of horizontal and vertical cuts across the middle half."""
    spec = FloeSpec(size=SIDE, lmin=lmin, lmax=2 * lmin, softening=softening).check()
    pk, state = square(lmin, seed)
    rng = np.random.default_rng()
    rng.bit_generator.state = state
    ls = links.for_packing(spec, pk, rng)
    work = ls.fracture_energy(pk.length)
    per_area = []
    for pos in (pk.pos, pk.pos[:, ::-1]):            # a horizontal and a vertical cut
        for y in np.linspace(0.25 * SIDE, 0.75 * SIDE, 11):
            crossing = packing.crosses_notch(pos, pk.links, SIDE, y)
            per_area.append(work[crossing].sum() / (SIDE * spec.thickness))
    return np.mean(per_area)


@pytest.fixture(scope="module")
def energies():
    return {(s, rule): np.mean([cut_energy(s, rule, seed) for seed in (1, 2, 3, 4)])
            for s in SPACINGS for rule in ("crack-band", "strain")}


def test_crack_band_holds_the_energy_of_a_cut(energies):
    ref = energies[(0.75, "crack-band")]
    for s in SPACINGS[1:]:
        assert energies[(s, "crack-band")] == pytest.approx(ref, rel=0.05), s


def test_the_papers_micro_values_lose_energy_with_the_spacing(energies):
    for s in SPACINGS[1:]:
        ratio = energies[(s, "strain")] / energies[(0.75, "strain")]
        assert ratio == pytest.approx(s / 0.75, rel=0.05), s
    # at the paper's own spacing both rules are the paper's
    assert energies[(0.75, "strain")] == pytest.approx(energies[(0.75, "crack-band")])
