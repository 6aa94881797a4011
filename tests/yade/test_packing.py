"""The random particle system: distances, links, notch, counts (pure numpy).

On the paper's 30 m floe at its 0.75 m spacing: the generators are free of scale,
so the model's 0.375 m floe is the same pattern at half the size.
"""
import numpy as np
import pytest

from icefloe import packing
from icefloe.spec import FloeSpec


@pytest.fixture(scope="module")
def floe30():
    spec = FloeSpec(lmin=0.75)
    return spec, packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin,
                                     spec.lmax, np.random.default_rng(spec.seed))


def test_min_distance_and_link_range(floe30):
    spec, pk = floe30
    d = np.linalg.norm(pk.pos[:, None, :] - pk.pos[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    assert d.min() >= spec.lmin
    assert np.all(pk.length < spec.lmax)
    assert np.allclose(pk.length, d[pk.links[:, 0], pk.links[:, 1]])
    # every pair within range is either a link or cut by the notch
    close = np.argwhere(np.triu(d < spec.lmax, 1))
    assert len(close) == len(pk.links) + len(pk.cut)
    assert np.all((pk.pos >= 0) & (pk.pos <= spec.size))


def _segments_intersect(p, q, a, b):
    """Strict 2-D segment intersection by orientation signs."""
    def orient(u, v, w):
        return np.sign((v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1])
                       - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0]))
    return (orient(p, q, a) != orient(p, q, b)) & (orient(a, b, p) != orient(a, b, q))


def test_no_link_crosses_the_notch(floe30):
    spec, pk = floe30
    a = np.array([0.0, spec.size / 2])
    b = np.array([spec.notch, spec.size / 2])
    p, q = pk.pos[pk.links[:, 0]], pk.pos[pk.links[:, 1]]
    assert not np.any(_segments_intersect(p, q, a, b))
    # the removed ones did cross, and are all near the notch
    c0, c1 = pk.pos[pk.cut[:, 0]], pk.pos[pk.cut[:, 1]]
    assert len(pk.cut) > 0 and np.all(_segments_intersect(c0, c1, a, b))


def test_counts_against_the_paper(floe30):
    """1,024 particles as in the paper; links: see the coordination note below.

    The paper's 3,980 links (mean coordination 7.8) are more than random
    sequential addition at this density can give: with 1,024 centres 0.75 m
    apart on 900 m², pairs within 1.5 m number about 3,300 (coordination
    6.3-6.6, whatever the seed).  The test pins that value, not the paper's.
    """
    spec, pk = floe30
    assert abs(len(pk.pos) - 1024) <= 0.05 * 1024
    assert 6.0 < pk.coordination < 7.0


def test_area_shares_add_up(floe30):
    spec, pk = floe30
    assert pk.area.sum() == pytest.approx(spec.size**2)
    # a Voronoi cell of a centre at least lmin from all others exceeds the
    # inscribed disk of radius lmin/2 when it lies inside the floe
    inner = np.all((pk.pos > 2) & (pk.pos < spec.size - 2), axis=1)
    assert np.all(pk.area[inner] > 0.9 * np.pi * (spec.lmin / 2) ** 2)


def test_seed_decides_the_packing():
    a = packing.random_sequential(10, 10, 100, 0.75, np.random.default_rng(3))
    b = packing.random_sequential(10, 10, 100, 0.75, np.random.default_rng(3))
    c = packing.random_sequential(10, 10, 100, 0.75, np.random.default_rng(4))
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_too_dense_is_refused():
    with pytest.raises(ValueError, match="particles"):
        packing.random_sequential(5, 5, 200, 0.75, np.random.default_rng(0), max_attempts=20)


def test_the_papers_lattice_has_the_papers_links():
    """Relaxed random positions: the paper's 1,024 particles for every seed
    (4711 lost six in corners when loose particles were dropped, not drawn
    again), and 3,980 links (after the notch cut) within 3 % on the mean of
    five 30 m floes; all centres at least lmin apart, and no particle on
    fewer than two links."""
    spec = FloeSpec(lattice="paper")
    counts = []
    for seed in (1, 2, 3, 4, 5, 4711):
        pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax,
                                 np.random.default_rng(seed), "paper")
        d = np.linalg.norm(pk.pos[:, None, :] - pk.pos[None, :, :], axis=2)
        np.fill_diagonal(d, np.inf)
        assert d.min() >= spec.lmin * (1 - 1e-9)
        assert np.bincount(pk.links.ravel(), minlength=len(pk.pos)).min() >= 2
        assert len(pk.pos) == 1024
        counts.append(len(pk.links))
    assert np.mean(counts[:5]) == pytest.approx(3980, rel=0.03)
    # random sequential addition, for comparison: 18 % fewer
    assert np.mean(counts) > 1.12 * 3300
