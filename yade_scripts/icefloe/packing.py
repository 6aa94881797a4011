"""Random particle system of a square floe with a notch (the paper's Fig. 3).

Two generators place the particles, both statistically isotropic and uniform,
both with no two centres closer than ``lmin``:

- ``"rsa"``, random sequential addition: candidate centres are drawn uniformly
  over the floe and kept when no particle already placed is closer than
  ``lmin``.  Neighbours are rejected, so pairs are depleted over the whole
  range ``lmin``-``lmax``: 1,024 particles on the 30 m floe at 0.75/1.5 m have
  about 3,270 links (mean coordination 6.4);
- ``"paper"``, relaxed random positions: all centres are drawn uniformly at
  once, then every pair closer than ``lmin`` is pushed apart along its line,
  a fraction of its overlap at a time, until none is.  A neighbour is moved
  just out of the hard core instead of being rejected, so beyond ``lmin`` the
  pairs keep the uniform density of a fully random pattern: the same floe gets
  about 3,880 links after the notch cut (coordination 7.6; 3,900 before the
  cut), which is the paper's 3,980 within 3 %.  No isotropic uniform pattern
  with this hard core can hold many more: a fully random one at this density
  has 8.0 neighbours within ``lmax`` away from the edges, and the edges take 4 %.

Every pair closer than ``lmax`` is a link.  The notch is the cut along
``y = L/2`` from the left edge to ``x = a0``; links crossing it are removed.

Particles left with fewer than two links are dropped (a normal-only link lets a
particle on one link swing freely).

Coordinates follow docs/formats.md: origin at the floe's lower-left corner, x right, y up.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

#: The paper's particle density: 1,024 particles on the 30 m x 30 m floe.
PAPER_DENSITY_PER_M2 = 1024 / 30.0**2
#: The paper's minimum particle distance, m.
PAPER_LMIN = 0.75
#: Disk coverage at which random sequential addition jams (Feder 1980: 0.547).
RSA_JAMMING_COVERAGE = 0.547
#: How far above that :func:`max_particles` puts its bound for ``"rsa"``: the
#: generator reached 0.52-0.54 on squares of 3 m at 0.375 and 0.1875 m
#: (five seeds each, 3,000 tries per particle), 1 % below the jamming
#: coverage, so that a bound 5 % above it refuses nothing that could fit.
RSA_BOUND_MARGIN = 1.05
#: The densest packing of disks, hexagonal: π/(2√3).
CLOSE_PACKED_COVERAGE = np.pi / (2.0 * np.sqrt(3.0))


@dataclass
class Packing:
    """A particle system in the floe plane.

    pos     (N, 2) particle centres, m
    links   (M, 2) particle index pairs, i < j
    length  (M,) initial link lengths, m
    area    (N,) each particle's share of the floe's area (its Voronoi cell), m²
    size    floe side L, m
    notch   notch length a0, m (0: no notch)
    cut     (K, 2) the pairs closer than ``lmax`` that the notch separates
    """
    pos: np.ndarray
    links: np.ndarray
    length: np.ndarray
    area: np.ndarray
    size: float
    notch: float
    cut: np.ndarray

    @property
    def direction(self):
        """(M, 2) unit vectors from the first to the second particle of each link."""
        d = self.pos[self.links[:, 1]] - self.pos[self.links[:, 0]]
        return d / self.length[:, None]

    @property
    def all_pairs(self):
        """(M + K, 2) every pair within range, the links and those the notch cut."""
        return np.vstack([self.links, self.cut])

    @property
    def coordination(self):
        """Mean number of links per particle."""
        return 2.0 * len(self.links) / len(self.pos)


def random_sequential(width, height, n, lmin, rng, max_attempts=200):
    """Place ``n`` centres in ``[0, width] x [0, height]`` no closer than ``lmin``.

    A hash grid of cell ``lmin/√2`` holds at most one centre per cell, so each
    candidate is checked against the 5 x 5 cells around it only.  Raises
    ``ValueError`` when ``max_attempts * n`` candidates did not suffice (the
    requested density is near or above the jamming limit of random addition,
    about 0.547 disk coverage).
    """
    cell = lmin / np.sqrt(2.0)
    nx, ny = int(np.ceil(width / cell)) + 1, int(np.ceil(height / cell)) + 1
    grid = -np.ones((nx + 4, ny + 4), dtype=np.int64)   # 2-cell margin: no bounds checks
    pos = np.empty((n, 2))
    lmin2 = lmin * lmin
    placed = 0
    budget = max_attempts * n
    # Candidates are drawn in batches: one call to the generator per batch keeps
    # the sequence (and so the packing) a function of the seed alone.
    while placed < n:
        if budget <= 0:
            raise ValueError(f"particles: cannot place {n} particles {lmin} m apart "
                             f"in {width} m x {height} m (only {placed} fitted)")
        batch = rng.random((4096, 2)) * (width, height)
        budget -= len(batch)
        for x, y in batch:
            i, j = int(x / cell) + 2, int(y / cell) + 2
            near = grid[i - 2:i + 3, j - 2:j + 3]
            near = near[near >= 0]
            if near.size:
                d = pos[near] - (x, y)
                if np.min(np.einsum("ij,ij->i", d, d)) < lmin2:
                    continue
            grid[i, j] = placed
            pos[placed] = x, y
            placed += 1
            if placed == n:
                break
    return pos


def relaxed_random(width, height, n, lmin, rng, step=0.5, max_sweeps=20000):
    """``n`` centres drawn uniformly in ``[0, width] x [0, height]``, then relaxed
    until no two are closer than ``lmin``.

    Each sweep pushes every pair closer than ``lmin`` apart symmetrically along
    its line by ``step`` times half its overlap (a gentle step: a full one
    throws neighbours out past ``lmax`` and thins the links by 1 %), keeping
    centres inside the rectangle.  Raises ``ValueError`` when ``max_sweeps``
    did not suffice (the density is too close to a jammed packing of disks
    of diameter ``lmin``).
    """
    return relax(rng.random((n, 2)) * (width, height), width, height, lmin, step, max_sweeps)


def relax(pos, width, height, lmin, step=0.5, max_sweeps=20000):
    """The centres ``pos`` pushed apart until no two are closer than ``lmin``
    (see :func:`relaxed_random`)."""
    n = len(pos)
    # a hair beyond the overlap, so a pair pushed apart is not found again from round-off
    margin = 1e-7 * lmin
    for _ in range(max_sweeps):
        pairs = cKDTree(pos).query_pairs(lmin, output_type="ndarray")
        if len(pairs) == 0:
            return pos
        d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
        r = np.linalg.norm(d, axis=1)
        shift = d * ((0.5 * step * (lmin - r) + margin) / r)[:, None]
        delta = np.zeros_like(pos)
        np.add.at(delta, pairs[:, 0], -shift)
        np.add.at(delta, pairs[:, 1], shift)
        pos = np.clip(pos + delta, 0.0, (width, height))
    raise ValueError(f"particles: cannot relax {n} particles to {lmin} m apart in "
                     f"{width} m x {height} m")


#: The particle generators by name (see the module docstring).
GENERATORS = {"rsa": random_sequential, "paper": relaxed_random}


def max_particles(width, height, lmin, generator):
    """About the most particles ``generator`` can place ``lmin`` apart on
    ``width`` x ``height``: disks of diameter ``lmin`` on the rectangle grown
    by ``lmin/2`` all round, at the coverage where random sequential addition
    jams (``"rsa"``) or disks pack closest (``"paper"``, whose relaxation
    never ends above it).  A count above it cannot be placed (refused at
    once); one just below it may still fail, after the generator's tries.
    """
    coverage = (RSA_BOUND_MARGIN * RSA_JAMMING_COVERAGE if generator == "rsa"
                else CLOSE_PACKED_COVERAGE)
    return int(coverage * (width + lmin) * (height + lmin) / (0.25 * np.pi * lmin**2))


def find_links(pos, lmax):
    """All index pairs (i < j) closer than ``lmax``, sorted, and their lengths."""
    pairs = cKDTree(pos).query_pairs(lmax, output_type="ndarray")
    pairs = np.sort(pairs, axis=1)
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    length = np.linalg.norm(pos[pairs[:, 1]] - pos[pairs[:, 0]], axis=1)
    keep = length < lmax
    return pairs[keep], length[keep]


def crosses_notch(pos, links, notch, y_notch):
    """True for links whose segment crosses the cut ``y = y_notch, 0 <= x <= notch``."""
    p, q = pos[links[:, 0]], pos[links[:, 1]]
    below_p, below_q = p[:, 1] < y_notch, q[:, 1] < y_notch
    straddles = below_p != below_q
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (y_notch - p[:, 1]) / (q[:, 1] - p[:, 1])
    x_cross = p[:, 0] + s * (q[:, 0] - p[:, 0])
    return straddles & (x_cross <= notch)


def area_shares(pos, width, height, resolution=0.05):
    """Each particle's share of the rectangle ``[0, width] x [0, height]``, m².

    The Voronoi cells clipped to the floe, measured on a sample grid of spacing
    ``resolution`` (each sample belongs to its nearest centre) and scaled so the
    shares add up to the floe's area exactly.  With the default 5 cm grid a cell
    of about 0.9 m² is resolved to about 1 %.
    """
    xs = np.arange(resolution / 2, width, resolution)
    ys = np.arange(resolution / 2, height, resolution)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    _, owner = cKDTree(pos).query(np.column_stack([gx.ravel(), gy.ravel()]))
    counts = np.bincount(owner, minlength=len(pos)).astype(float)
    return counts * (width * height / counts.sum())


def square_floe(size, notch, n, lmin, lmax, rng, generator="rsa"):
    """The paper's specimen: a square floe of side ``size`` with a notch ``notch``.

    ``generator`` names the particle generator (:data:`GENERATORS`).  Returns a
    :class:`Packing` with the links across the notch removed.  The paper's
    lattice keeps all ``n`` particles: one that would be left on fewer than
    two links (in a corner, or at the notch) is drawn again elsewhere and the
    pattern relaxed again, until none is; random sequential addition drops it.
    """
    pos = GENERATORS[generator](size, size, n, lmin, rng)
    if generator == "paper":
        pos = _redraw_loose(pos, size, notch, lmin, lmax, rng)
    return _finish(pos, size, notch, lmax)


def _redraw_loose(pos, size, notch, lmin, lmax, rng, max_rounds=100):
    """``pos`` with every particle :func:`_finish` would drop drawn again
    uniformly and the whole pattern relaxed, until none would be."""
    for _ in range(max_rounds):
        links, _ = find_links(pos, lmax)
        cut = _notch_cut(pos, links, size, notch)
        loose = ~_held(len(pos), links, cut)
        if not loose.any():
            return pos
        pos = pos.copy()
        pos[loose] = rng.random((int(loose.sum()), 2)) * size
        pos = relax(pos, size, size, lmin)
    raise ValueError(f"particles: {len(pos)} particles {lmin} m apart leave some on fewer "
                     f"than two links on {size} m x {size} m")


def rotated_floe(size, n, lmin, lmax, angle, rng, generator="rsa"):
    """An un-notched square cut from a larger random packing turned by ``angle``.

    The same seed gives the same parent packing for every angle, so comparing
    angles compares one random material in different orientations (the paper's
    argument for a random lattice: its response does not depend on rotation).
    ``n`` is the number of particles wanted on the square; the parent, a square
    of side ``size·√2`` around it, holds the same density.
    """
    big = size * np.sqrt(2.0)
    parent = GENERATORS[generator](big, big, int(round(n * 2.0)), lmin, rng)
    c, s = np.cos(angle), np.sin(angle)
    centred = parent - big / 2
    turned = centred @ np.array([[c, s], [-s, c]]) + size / 2
    inside = np.all((turned >= 0) & (turned <= size), axis=1)
    return _finish(turned[inside], size, 0.0, lmax)


def z_order(pos, size, bits=16):
    """Indices that sort ``pos`` (N, 2) along a Morton (Z-order) curve over the square.

    Neighbours in space become neighbours in memory: YADE then walks the
    links, made in this order, through bodies it has just touched, and the
    30 m floe at 0.375 m spacing steps 1.45 times faster than in the
    generator's random order.
    """
    q = np.clip((np.asarray(pos) / size * (2**bits - 1)).astype(np.int64), 0, 2**bits - 1)
    code = np.zeros(len(q), dtype=np.int64)
    for b in range(bits):
        code |= ((q[:, 0] >> b) & 1) << (2 * b) | ((q[:, 1] >> b) & 1) << (2 * b + 1)
    return np.argsort(code, kind="stable")


def _notch_cut(pos, links, size, notch):
    return crosses_notch(pos, links, notch, size / 2) if notch > 0 else np.zeros(len(links), bool)


def _held(n, links, cut):
    """Which of ``n`` particles stay when those on fewer than two of the
    ``links`` not ``cut`` are dropped, again and again until none is."""
    keep = np.ones(n, bool)
    while True:
        standing = keep[links].all(axis=1) & ~cut
        weak = keep & (np.bincount(links[standing].ravel(), minlength=n) < 2)
        if not weak.any():
            return keep
        keep &= ~weak


def _finish(pos, size, notch, lmax):
    pos = pos[z_order(pos, size)]
    links, length = find_links(pos, lmax)
    cut = _notch_cut(pos, links, size, notch)
    # A particle held by a single normal-only link is a mechanism (it swings
    # freely about it) and one held by none floats off: drop them, until every
    # particle left has at least two links.
    keep = _held(len(pos), links, cut)
    index = -np.ones(len(pos), dtype=np.int64)
    index[keep] = np.arange(int(keep.sum()))
    both = keep[links].all(axis=1)
    pos, links, length, cut = pos[keep], index[links[both]], length[both], cut[both]
    return Packing(pos=pos, links=links[~cut], length=length[~cut],
                   area=area_shares(pos, size, size), size=size, notch=notch,
                   cut=links[cut])
